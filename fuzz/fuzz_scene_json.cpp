// scene/scene_loader: scene JSON v1 (docs/scene-format.md), parsed and loaded with examples/
// as the base folder, so the examples' meshes, textures and spectra are found.
#include "common.h"
#include "vitrail/core/params.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 64 * 1024) return 0;
    static const std::string base = fuzz::source_path("examples").string();
    const std::string text(reinterpret_cast<const char*>(data), size);
    fuzz::run([&] {
        const Json j = parse_json_text(text, "fuzz.json");
        const scene::Scene s = scene::load_scene_json(j, "fuzz.json", base);
        (void)s;
    });
    return 0;
}
