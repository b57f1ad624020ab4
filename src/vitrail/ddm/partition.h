#pragma once
// The scene cut into K sub-domains (docs/ddm.md "Partition"): a spatial kd split of the scene box into K
// disjoint leaf boxes balanced by bytes, each triangle stored in every sub-model whose box,
// slightly enlarged, its bounding box overlaps (straddlers are duplicated), and the directory
// (the kd tree, the boxes, the files) that every process holds. Sub-models are flat binary
// files read with a few large reads; their BVH is rebuilt at load.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vitrail/geometry/accel.h"
#include "vitrail/scene/scene.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail::ddm {

// A node of the directory's kd tree: an inner node (leaf < 0) splits `axis` at `plane`
// (points with coordinate < plane go left); a leaf names its sub-domain.
struct KdNode {
    int axis = 0;
    float plane = 0;
    int left = -1, right = -1;
    int leaf = -1;
};

struct SubModelInfo {
    std::string file;         // relative to the partition folder ("" when in memory)
    Bounds3f box;             // the leaf box (not enlarged)
    uint64_t triangles = 0;   // stored, duplicates included
    uint64_t duplicated = 0;  // triangles also stored in another sub-model (counted once per extra copy)
    uint64_t vertices = 0;
    int64_t file_bytes = 0;      // arrays on disk
    int64_t resident_bytes = 0;  // arrays + BVH once loaded
};

// Replicated on every process: the top-level kd tree and what each sub-model holds.
struct Directory {
    int domains = 1;
    Bounds3f root;              // the scene box with a margin: every triangle lies strictly inside
    std::vector<KdNode> nodes;  // nodes[0] is the root
    std::vector<SubModelInfo> sub_models;
    uint64_t scene_hash = 0;
    uint64_t scene_triangles = 0;
    float eps_assign = 0;  // enlargement of the leaf boxes for the assignment (m)
    // Where the replicated part's description (camera, settings, materials, lights) comes from.
    nlohmann::json source = nlohmann::json::object();
    // The replicated part's geometry file (replicated_file.h), relative to the folder ("": none).
    std::string replicated_file;
    int64_t replicated_file_bytes = 0;
    // The scene's materials' visibility (scene::Scene::material_visibility), which the sub-models'
    // acceleration structures read; not in partition.json: set by the renderer from the scene it
    // renders (a material's visibility may change without repartitioning). Empty: all visible.
    std::vector<geometry::Visibility> material_visibility;

    int64_t largest_resident_bytes() const;
    int64_t total_resident_bytes() const;
    uint64_t duplicated_triangles() const;
};

// One source mesh's triangles inside a sub-model: vertices copied bit for bit, in the
// source's order (only those used), indices remapped, per-triangle material and global id.
struct SubMesh {
    uint32_t source_mesh = 0;
    std::vector<float> positions;  // 3 per vertex + 1 float of Embree padding
    std::vector<Vec3f> normals;
    std::vector<Vec2f> uvs;
    std::vector<uint32_t> indices;
    std::vector<uint32_t> material;
    std::vector<uint32_t> global_prim;
    size_t vertex_count() const { return positions.empty() ? 0 : (positions.size() - 1) / 3; }
    size_t triangle_count() const { return indices.size() / 3; }
};

// A sub-domain's geometry, resident in memory, with its own acceleration structure.
class SubModel {
public:
    int sd = 0;
    std::vector<SubMesh> meshes;

    // Builds the BVH (call once after filling meshes).
    // visibility: by material index (null: every triangle seen by every ray).
    void build_accel(geometry::BuildQuality quality = geometry::BuildQuality::High,
                     const geometry::Visibility* visibility = nullptr);
    const geometry::Accel& accel() const { return *m_accel; }
    // Scene::surface for a hit in this sub-model, bit for bit (same vertices, same formulas).
    scene::SurfacePoint surface(const geometry::Hit& hit) const;
    uint64_t triangle_count() const;
    uint64_t vertex_count() const;
    int64_t array_bytes() const;
    int64_t resident_bytes() const;  // arrays + BVH

private:
    std::unique_ptr<geometry::Accel> m_accel;
};

// What the replicated part keeps of the full scene for photon mapping, which its own triangles
// (the emitters and portals) cannot tell: DomainBackend's render::Backend::non_specular_area_m2
// and traced_prims (docs/ddm.md "Photon mapping").
struct ReplicatedFigures {
    std::vector<uint32_t> full_prim;  // full_prim[g]: the full scene's global id of the part's primitive g
    double non_specular_area_m2 = 0;  // of the full scene (render::photon::non_specular_area_m2)
};

// The replicated part of a scene, as every process of a decomposed render holds it
// (replicated_scene, load_replicated_scene): a scene with the full scene's camera, settings,
// materials and lights but only the triangles the light tables refer to, and its figures of the
// full scene. render_domains and DomainBackend take it whole; a scene::Scene sliced out of it
// has lost the figures.
struct ReplicatedScene : scene::Scene, ReplicatedFigures {
    ReplicatedScene() = default;
    ReplicatedScene(scene::Scene&& part, ReplicatedFigures figures)
        : scene::Scene(std::move(part)), ReplicatedFigures(std::move(figures)) {}
};

// What every process needs of the full scene besides its description, stored at partition
// time so that the replicated part is loaded without the full geometry (replicated_file.h):
// the record of the full load (the description, what the materials took from the mesh files),
// replicated_scene's triangles (emitters and portals, compacted) with the figures it keeps of
// the full scene, and the full scene's materials to check a reload against.
struct ReplicatedPart {
    scene::LoadRecord record;
    std::vector<scene::SceneMesh> meshes;  // added (in order) when the part is loaded again
    Bounds3f bounds;                       // the full scene's bounds and triangle count, which
    size_t triangles = 0;                  // replace those of `meshes` (as in replicated_scene)
    ReplicatedFigures figures;
    // The full scene's materials (names; flags 1 emissive, 2 passes shadow rays), which the
    // meshes' material indices refer to: a load whose materials differ is an InputError.
    std::vector<std::string> material_names;
    std::vector<uint8_t> material_flags;
    std::string stale_hint;  // ends those errors ("the scene changed since ...; make ... again")
};

// A partition in memory: the directory plus every sub-model (BVHs built), and the replicated
// part when it is to be written with the partition (make_replicated_part).
struct Partition {
    Directory directory;
    std::vector<std::unique_ptr<SubModel>> sub_models;
    std::optional<ReplicatedPart> replicated;
};

// The order-dependent 64-bit hash the partition files use for their payloads.
uint64_t payload_hash(const void* data, size_t bytes);

// A hash of the scene's geometry (positions, normals, uvs, indices, materials): a partition
// belongs to exactly one scene.
uint64_t scene_geometry_hash(const scene::Scene& scene);

// Cuts `scene` into `domains` sub-domains (1 <= domains <= 4096).
Partition partition_scene(const scene::Scene& scene, int domains);

// Writes dir/partition.json, dir/sd_<k>.vsm and (when p.replicated is set) dir/replicated.vsm
// into a sibling temporary folder, then swaps it in place of dir whole (an older partition in
// dir is replaced only once the new one is complete; on any error nothing is left behind). directory.source describes
// how to load the replicated part's description again (see cmd_partition.cpp).
void write_partition(const Partition& p, const std::filesystem::path& dir);
// True if dir holds a partition directory file.
bool is_partition_dir(const std::filesystem::path& dir);
// Reads dir/partition.json (InputError naming the file and field on problems).
Directory read_directory(const std::filesystem::path& dir);
// Reads one sub-model file and builds its BVH. InputError for a truncated file, a foreign one
// (scene hash or sub-domain differs from the directory's), or a bad magic/version; `checksum`
// false: a reload, the payload's checksum not recomputed (binary_file.h read_binary_file).
std::unique_ptr<SubModel> read_sub_model(const std::filesystem::path& dir, const Directory& d, int sd,
                                         geometry::BuildQuality quality = geometry::BuildQuality::High,
                                         bool checksum = true);
// Reads every file of the partition as a render would (sizes, checksums, counts against the
// directory, vertices inside the root box), without building BVHs. InputError on the first bad one.
void check_partition_files(const std::filesystem::path& dir, const Directory& d);
// Writes one sub-model file (used by write_partition and by out-of-core renders of a scene).
int64_t write_sub_model(const SubModel& m, const Directory& d, const std::filesystem::path& file);

// The replicated part of a scene: camera, settings, materials, lights and only the triangles
// the light tables refer to (emitters and pass-through portals, compacted, in the same order,
// so light and portal sampling are unchanged); no other geometry. Its bounds and
// stats.triangles are the full scene's.
ReplicatedScene replicated_scene(scene::Scene&& full);

// `vitrail info DIR`: a text summary (sub-models, bytes, duplicated triangles) and its JSON form.
std::string describe_partition(const std::filesystem::path& dir);
nlohmann::json partition_summary(const Directory& d);

}  // namespace vitrail::ddm
