// vitrail convert SCENE.xml -o DIR: a Virtuelium scene written as vitrail scene JSON plus its
// meshes and spectra (docs/virtuelium.md).
#include "commands.h"
#include "virtuelium_scene.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"

namespace vitrail::app {

void add_convert_command(CLI::App& app) {
    struct Opts {
        std::string scene, dir;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand("convert", "Convert a Virtuelium scene (.xml) to vitrail scene JSON + files");
    cmd->add_option("scene", o->scene, "Virtuelium scene (version 2 XML)")->required();
    cmd->add_option("-o,--output", o->dir, "Output folder (scene.json, meshes/, spectra/)")->required();
    cmd->callback([o] {
        if (!io::virtuelium::is_virtuelium_scene(o->scene))
            input_error("{}: not a Virtuelium scene (expected a .xml file)", o->scene);
        const auto imp = io::virtuelium::import_scene(o->scene);
        write_converted_scene(imp, o->dir);
        for (const auto& n : imp.notes) log::note(n);
        log::note(
            fmt::format("wrote {}/scene.json ({} meshes, {} spectra)", o->dir, imp.meshes.size(), imp.files.size()));
    });
}

}  // namespace vitrail::app
