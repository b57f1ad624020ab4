#pragma once
// The replicated part of a partitioned scene on disk (DIR/replicated.vsm), so that every
// process of `vitrail render DIR` gets it without ever holding the full geometry (issue #5):
// written at partition time from replicated_scene(full) and the loader's record of the full
// load, read at render time: the scene loader loads the source again without its geometry
// (scene::LoadOptions::reload, from the recorded load) and the replicated meshes are attached
// in place of the mesh files, while the description (camera, settings, materials, sun) is read
// from the source as usual.
//
// Format (version 1, little-endian, no padding): a 64-byte header (magic "VTRLREP1", version,
// section count, the directory's scene hash and K, payload size, payload hash), then sections,
// each a 16-byte header (kind, 0, byte count) and its bytes:
//   kind 1, info (JSON text): "bounds", "triangles", "non_specular_area_m2" (the full
//            scene's), "materials" (name and emissive / passes_shadow_rays of each of the full
//            scene's materials), "mesh_files" (scene::LoadRecord::mesh_files), "description"
//            (scene::LoadRecord::description);
//   kind 2, meshes: a u32 count, then per mesh a header (vertex count, triangle count, flags
//            1 normals 2 uvs, name bytes), the name, positions (3 per vertex + 1 of padding),
//            normals, uvs, indices, per-triangle material;
//   kind 3, primitive ids: ReplicatedFigures::full_prim, a u32 per triangle of the meshes.
// Readers skip sections (and info keys) they do not know: new figures are added as new keys or
// section kinds; a change an older reader must not ignore bumps the version.
#include <cstdint>
#include <filesystem>
#include <functional>

#include "vitrail/ddm/partition.h"
#include "vitrail/scene/scene.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail::ddm {

inline constexpr const char* kReplicatedFile = "replicated.vsm";

// The replicated part of `full` (loaded with LoadOptions::record = &record): replicated_scene's
// meshes, bounds and triangle count, the record, and the materials to check a reload against.
ReplicatedPart make_replicated_part(scene::Scene&& full, scene::LoadRecord record);

// Writes the file (atomically); returns its size in bytes.
int64_t write_replicated_file(const ReplicatedPart& part, const Directory& d, const std::filesystem::path& file);
// Reads dir/<d.replicated_file>. InputError naming the file for a missing, truncated, corrupt
// or foreign file (scene hash or K differ from the directory's), a bad magic or version.
ReplicatedPart read_replicated_file(const std::filesystem::path& dir, const Directory& d);

// The replicated scene of the partition in `dir`, the same as replicated_scene(full) but
// without loading the full geometry: reads the replicated file and calls load_source with
// options that load the scene again without its geometry (scene::LoadOptions::reload: the
// replicated meshes are attached instead; load_source loads the scene of d.source with them).
// InputError if the source's materials differ from the partition's.
ReplicatedScene load_replicated_scene(const std::filesystem::path& dir, const Directory& d,
                                      const std::function<scene::Scene(const scene::LoadOptions&)>& load_source);

}  // namespace vitrail::ddm
