#pragma once
// Building a Scene: from scene JSON v1 (docs/scene-format.md), from a bare model file (an
// automatic camera, default materials and a default sun), or from JSON plus meshes already in
// memory (the built-in nave). Every problem with the input is an InputError naming the file and
// the field. A scene can also be loaded again without its geometry (LoadOptions::stand_in): the
// replicated part of a partitioned scene (ddm/replicated_file.h) never holds the full geometry.
#include <cstdint>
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

// Geometry that replaces the mesh files of a scene (LoadOptions::stand_in).
struct GeometryStandIn {
    std::vector<MeshFileMaterials> mesh_files;  // LoadRecord::mesh_files of the full load
    std::vector<SceneMesh> meshes;              // added (in order) instead of the meshes of the files
    Bounds3f bounds;                            // the full scene's bounds and triangle count replace those
    size_t triangles = 0;                       // of `meshes` (after finalize(), as ddm::replicated_scene)
    std::vector<uint32_t> full_prim;            // Scene::full_prim and Scene::non_specular_area_m2 of the
    double non_specular_area_m2 = 0;            // replicated scene, set likewise
    // The full scene's materials (names; flags 1 emissive, 2 passes shadow rays), which the
    // meshes' material indices refer to: a load whose materials differ is an InputError.
    std::vector<std::string> material_names;
    std::vector<uint8_t> material_flags;
    std::string stale_hint;  // ends those errors ("the scene changed since ...; make ... again")
    Json description;        // LoadRecord::description (used by load_builtin_nave, which cannot
                             // describe the nave without generating it)
};

// The flags GeometryStandIn::material_flags records of a material.
uint8_t stand_in_flags(const Material& m);

struct LoadOptions {
    // Out, when not null: filled by the load.
    LoadRecord* record = nullptr;
    // When not null: the mesh files are neither read nor generated; the materials they bring
    // come from stand_in->mesh_files (an entry count that differs is an InputError), the meshes
    // from stand_in->meshes (moved out). Everything else is read from the description as usual.
    GeometryStandIn* stand_in = nullptr;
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
// With options.stand_in, the nave is not generated: its description is stand_in->description.
Scene load_builtin_nave(int bays = 6, const LoadOptions& options = {});

// Places a camera outside `b` looking at its centre from the south-west, above, so that the
// bounding sphere fills the vertical field of view.
void frame_bounds(Camera& camera, const Bounds3f& b);

}  // namespace vitrail::scene
