// vitrail generate nave --bays N -o DIR: writes the built-in scene as scene JSON + mesh files.
#include "commands.h"
#include "vitrail/core/log.h"
#include "vitrail/scene/nave.h"

namespace vitrail::app {

void add_generate_command(CLI::App& app) {
    auto* gen = app.add_subcommand("generate", "Write a procedural scene to files");
    gen->require_subcommand(1);
    auto* nave = gen->add_subcommand("nave", "A Cistercian Gothic nave (the built-in scene) as nave.json + nave.obj");
    struct Opts {
        scene::NaveParams params;
        std::string dir = "nave";
    };
    auto opts = std::make_shared<Opts>();
    nave->add_option("--bays", opts->params.bays, "Number of bays (size knob: ~1M triangles at a few hundred)")
        ->capture_default_str();
    nave->add_option("--span", opts->params.span_m, "Nave width between pier axes, m")->capture_default_str();
    nave->add_option("--height", opts->params.height_m, "Vault crown height, m")->capture_default_str();
    nave->add_option("--segments", opts->params.segments, "Curve tessellation (segments per arch)")
        ->capture_default_str();
    nave->add_flag("--stained-glass", opts->params.stained_glass,
                   "Coloured bands in the chevet triplet and alternate south aisle windows (default: clear glass)");
    nave->add_option("-o,--output", opts->dir, "Output folder")->capture_default_str();
    nave->callback([opts] {
        scene::validate(opts->params);
        scene::write_nave(opts->dir, opts->params);
        log::note(fmt::format("wrote {}/nave.json and {}/nave.obj", opts->dir, opts->dir));
    });
}

}  // namespace vitrail::app
