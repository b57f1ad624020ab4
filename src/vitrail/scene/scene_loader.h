#pragma once
// Building a Scene: from scene JSON v1 (docs/scene-format.md), from a bare model file (an
// automatic camera, default materials and a default sun), or from JSON plus meshes already in
// memory (the built-in nave). Every problem with the input is an InputError naming the file and
// the field. A scene can also be loaded again from the record of an earlier load without reading
// or generating its geometry, the caller adding the meshes (LoadOptions::reload).
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vitrail/core/params.h"
#include "vitrail/geometry/mesh.h"
#include "vitrail/io/mesh_import.h"
#include "vitrail/scene/scene.h"

namespace vitrail::scene {

// Meshes given in memory, by the file name a scene's "meshes" entry would use.
using MeshMap = std::map<std::string, geometry::TriangleMesh>;

// What a "meshes" entry took from its mesh file besides the geometry: the file's material
// names, which of them its triangles use, and the properties default materials are guessed
// from (empty for meshes given in memory).
struct MeshFileMaterials {
    std::vector<std::string> names;
    std::vector<uint8_t> used;  // per name: 1 if some triangle uses it
    std::vector<io::ImportedMaterial> imported;
};

// Recorded by a full load (LoadOptions::record): what a later load without geometry needs.
struct LoadRecord {
    Json description;  // the scene JSON the loader read (for the built-in nave: the generated one)
    std::vector<MeshFileMaterials> mesh_files;  // one per "meshes" entry, in order
};

// Loading a scene again from the record of an earlier load, without its geometry
// (LoadOptions::reload): no mesh file is read or generated, and the caller adds the meshes.
struct Reload {
    // The earlier load's record: each "meshes" entry binds the materials recorded for it (an entry
    // count that differs is an InputError); the built-in nave's description is the recorded one.
    const LoadRecord* record = nullptr;
    // Called once, after the "meshes" entries (every material is then bound) and before the
    // lights and Scene::finalize(): adds the meshes (Scene::add_mesh), and may set the figures of
    // the geometry they represent (bounds, stats) or reject the scene (InputError).
    std::function<void(Scene&)> attach_geometry;
    std::string stale_hint;  // ends the loader's errors when the description no longer fits the record
};

struct LoadOptions {
    // Out, when not null: filled by the load.
    LoadRecord* record = nullptr;
    // When not null: load again without geometry (see Reload).
    const Reload* reload = nullptr;
};

Scene load_scene_file(const std::string& path, const LoadOptions& options = {});
Scene load_scene_json(const Json& json, const std::string& file_label, const std::string& base_dir,
                      const MeshMap& in_memory = {}, const LoadOptions& options = {});

struct BareModelOptions {
    char up_axis = 'y';  // the model's up axis: 'y' (OBJ/glTF habit) or 'z'
    LoadOptions load;
};
Scene load_bare_model(const std::string& path, const BareModelOptions& options = {});

// True for extensions vitrail hands to Assimp (.obj .ply .gltf .glb .fbx .dae .stl ...).
bool is_model_file(const std::string& path);

// The built-in scene: the procedural nave with default parameters.
// With options.reload, the nave is not generated: its description is the recorded one.
Scene load_builtin_nave(int bays = 6, const LoadOptions& options = {});

// Places a camera outside `b` looking at its centre from the south-west, above, so that the
// bounding sphere fills the vertical field of view.
void frame_bounds(Camera& camera, const Bounds3f& b);

}  // namespace vitrail::scene
