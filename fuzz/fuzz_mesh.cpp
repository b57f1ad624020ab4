// io/mesh_import: the Assimp path of every mesh file, one target per extension
// (VITRAIL_FUZZ_MESH_EXT, set by fuzz/CMakeLists.txt): the bytes become scratch/fuzz<ext>
// and io::import_model reads it. An accepted mesh must be usable: indices in range, one
// material per triangle, finite positions.
#include <cmath>

#include "common.h"
#include "vitrail/io/mesh_import.h"

using namespace vitrail;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_file(std::string("fuzz") + VITRAIL_FUZZ_MESH_EXT, data, size);
    fuzz::run([&] {
        const io::ImportedModel m = io::import_model(path);
        const auto& mesh = m.mesh;
        fuzz::check(mesh.indices.size() % 3 == 0 && mesh.material.size() == mesh.triangle_count(),
                    "three indices and one material per triangle");
        for (uint32_t i : mesh.indices) fuzz::check(i < mesh.positions.size(), "vertex index in range");
        for (uint32_t k : mesh.material) fuzz::check(k < mesh.material_names.size(), "material index in range");
        fuzz::check(mesh.normals.empty() || mesh.normals.size() == mesh.positions.size(), "one normal per vertex");
        fuzz::check(mesh.uvs.empty() || mesh.uvs.size() == mesh.positions.size(), "one uv per vertex");
        for (uint32_t i : mesh.indices) {
            const Vec3f p = mesh.positions[i];
            fuzz::check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "used positions are finite");
        }
    });
    return 0;
}
