#pragma once
// Mesh files become one TriangleMesh per file (node transforms applied), with the file's own
// material names and the few material properties vitrail uses to guess defaults. PLY is read
// by vitrail's strict reader (io/ply_reader.h); OBJ, glTF 2.0 (.gltf/.glb) and the other
// formats by Assimp, chosen by the file's extension, with Assimp's data-structure validation
// on and every index and value checked again here (a .glb's chunk lengths are checked against
// the file size before Assimp opens it). Errors: InputError, one line naming the file.
#include <string>
#include <vector>

#include "vitrail/geometry/mesh.h"

namespace vitrail::io {

struct ImportedMaterial {
    std::string name;
    bool has_diffuse = false;
    float diffuse_rgb[3] = {0.5f, 0.5f, 0.5f};
    float opacity = 1.0f;                   // MTL d / glTF alpha
    float transmission_rgb[3] = {0, 0, 0};  // MTL Tf
    std::string diffuse_texture;            // path as written in the file ("" if none)
};

struct ImportedModel {
    geometry::TriangleMesh mesh;  // material_names[i] == materials[i].name
    std::vector<ImportedMaterial> materials;
    size_t degenerate_triangles = 0;  // skipped (zero area or non-finite)
};

ImportedModel import_model(const std::string& path);

}  // namespace vitrail::io
