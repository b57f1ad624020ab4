#include "scene_arg.h"

#include <filesystem>

#include "vitrail/core/error.h"
#include "virtuelium_scene.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail::app {

scene::Scene load_scene_arg(const std::string& arg, const SceneArgOptions& options) {
    if (arg.empty()) return scene::load_builtin_nave(options.bays, options.load);
    std::error_code ec;
    if (std::filesystem::is_directory(arg, ec)) {
        const auto json = std::filesystem::path(arg) / "nave.json";
        if (std::filesystem::is_regular_file(json, ec)) return scene::load_scene_file(json.string(), options.load);
        input_error("{}: a folder, but not a scene (no nave.json or partition directory file)", arg);
    }
    if (io::virtuelium::is_virtuelium_scene(arg)) return load_virtuelium_scene(arg, options.load);
    if (scene::is_model_file(arg)) {
        scene::BareModelOptions bm;
        bm.up_axis = options.up_axis;
        bm.load = options.load;
        return scene::load_bare_model(arg, bm);
    }
    return scene::load_scene_file(arg, options.load);
}

}  // namespace vitrail::app
