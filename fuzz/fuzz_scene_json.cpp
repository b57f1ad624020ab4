// scene/scene_loader: scene JSON v1 (docs/scene-format.md), parsed and loaded with examples/
// as the base folder, so the examples' textures and spectra are found. Their mesh,
// meshes/stage.obj, is read once and given in memory (Assimp is fuzzed by the mesh targets;
// it would be most of the time here); any other mesh file named is read from disk.
#include "common.h"
#include "vitrail/core/params.h"
#include "vitrail/io/mesh_import.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

namespace {
std::string base;
scene::MeshMap meshes;
}  // namespace

// Before the first input, so that the time it takes is not counted against -timeout.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
    base = fuzz::source_path("examples").string();
    meshes["meshes/stage.obj"] = io::import_model(fuzz::source_path("examples/meshes/stage.obj").string()).mesh;
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 64 * 1024) return 0;
    const std::string text(reinterpret_cast<const char*>(data), size);
    fuzz::run([&] {
        const Json j = parse_json_text(text, "fuzz.json");
        const scene::Scene s = scene::load_scene_json(j, "fuzz.json", base, meshes);
        (void)s;
    });
    return 0;
}
