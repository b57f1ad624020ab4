#pragma once
// A strict reader of PLY meshes (Turk 1994, "The PLY polygon file format"): ascii,
// binary_little_endian and binary_big_endian. Used instead of Assimp's PLY reader, which
// crashes or loops on malformed files (issue 17). What is read:
//   element vertex: x y z (required), nx ny nz (optional, all three), u v | s t |
//                   texture_u texture_v | texture_s texture_t (optional);
//   element face:   a list vertex_indices (or vertex_index); polygons are fan-triangulated.
// Other elements and properties are skipped by their declared types. Every count is checked
// against the file size before anything is allocated, every index against the vertex count,
// and every value must be finite as a float. Any error is an InputError of one line naming
// the file and the header line or the element.
#include <string>
#include <string_view>

#include "vitrail/geometry/mesh.h"

namespace vitrail::io {

struct PlyMesh {
    geometry::TriangleMesh mesh;  // positions, optional normals and uvs, indices (no materials)
    size_t skipped_faces = 0;     // faces with fewer than 3 vertices
};

// `label` names the data in messages (the file's path).
PlyMesh parse_ply(std::string_view data, const std::string& label);
// Reads a regular file (see core/input_file.h) and parses it.
PlyMesh read_ply(const std::string& path);

}  // namespace vitrail::io
