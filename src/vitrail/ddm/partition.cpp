#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include "vitrail/ddm/partition.h"

#include <algorithm>
#include <cmath>
#include <fcntl.h>
#include <stdio.h>

#include <cstring>
#include <fstream>
#include <numeric>

#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/paths.h"
#include "vitrail/core/rng.h"
#include "vitrail/ddm/binary_file.h"
#include "vitrail/ddm/replicated_file.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::ddm {
namespace fs = std::filesystem;

static_assert(sizeof(Vec3f) == 12 && sizeof(Vec2f) == 8, "sub-model files store raw vectors");

namespace {

constexpr uint32_t kVersion = 1;  // of the directory file and of the sub-model files
constexpr BinaryKind kSubModelFile{"VTRLSUB1", kVersion, "sub-model"};
constexpr const char* kDirectoryFile = "partition.json";

struct MeshHeader {
    uint32_t source_mesh, vertex_count, triangle_count, flags;  // flags: 1 normals, 2 uvs
};

// A fast order-dependent hash of a byte range (8 bytes per mixing step).
uint64_t hash_bytes(uint64_t h, const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, p + i, 8);
        h = hash_combine(h, w);
    }
    uint64_t tail = 0;
    std::memcpy(&tail, p + i, n - i);
    return hash_combine(h, tail ^ (uint64_t(n) << 56));
}

template <typename T>
uint64_t hash_vec(uint64_t h, const std::vector<T>& v) {
    h = hash_combine(h, v.size());
    return v.empty() ? h : hash_bytes(h, v.data(), v.size() * sizeof(T));
}

nlohmann::json box_json(const Bounds3f& b) { return {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}}; }

// A number of partition.json read into the type it is used as: a value of another kind or out
// of the type's range is an error (nlohmann's get<> would convert it unchecked).
template <typename T>
T json_number(const nlohmann::json& v) {
    if constexpr (std::is_floating_point_v<T>) {
        if (!v.is_number() || !std::isfinite(static_cast<float>(v.get<double>())))
            throw std::out_of_range("a number finite as a float was expected");
        return static_cast<T>(v.get<double>());
    } else {
        if (!v.is_number_integer()) throw std::out_of_range("an integer was expected");
        if (v.is_number_unsigned()) {
            const uint64_t u = v.get<uint64_t>();
            if (u > static_cast<uint64_t>(std::numeric_limits<T>::max())) throw std::out_of_range("integer too large");
            return static_cast<T>(u);
        }
        const int64_t x = v.get<int64_t>();
        if (x < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
            (x > 0 && static_cast<uint64_t>(x) > static_cast<uint64_t>(std::numeric_limits<T>::max())))
            throw std::out_of_range("integer out of range");
        return static_cast<T>(x);
    }
}

Bounds3f box_from(const nlohmann::json& j) {
    Bounds3f b;
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = json_number<float>(j.at(0).at(a));
        b.hi[a] = json_number<float>(j.at(1).at(a));
    }
    return b;
}

struct TriRef {
    Vec3f centroid;
    float cost;
};

// Recursive kd build: splits the longest axis of `box` at the byte-weighted quantile
// k_left / k of the centroids (docs/ddm.md "Partition"); leaves are numbered depth-first, left first.
int build_kd(Directory& d, const Bounds3f& box, std::vector<uint32_t>& ids, const std::vector<TriRef>& tris, int k,
             std::vector<Bounds3f>& leaf_boxes) {
    const int index = static_cast<int>(d.nodes.size());
    d.nodes.push_back({});
    if (k == 1) {
        d.nodes[index].leaf = static_cast<int>(leaf_boxes.size());
        leaf_boxes.push_back(box);
        return index;
    }
    const Vec3f ext = box.diagonal();
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const int k_left = k / 2;
    std::sort(ids.begin(), ids.end(), [&](uint32_t a, uint32_t b) {
        const float ca = tris[a].centroid[axis], cb = tris[b].centroid[axis];
        return ca < cb || (ca == cb && a < b);
    });
    double total = 0;
    for (uint32_t i : ids) total += tris[i].cost;
    const double target = total * k_left / k;
    float plane = box.center()[axis];
    double acc = 0;
    for (uint32_t i : ids) {
        acc += tris[i].cost;
        if (acc >= target) {
            plane = tris[i].centroid[axis];
            break;
        }
    }
    if (!(plane > box.lo[axis] && plane < box.hi[axis])) plane = box.center()[axis];
    std::vector<uint32_t> left, right;
    for (uint32_t i : ids) (tris[i].centroid[axis] < plane ? left : right).push_back(i);
    ids.clear();
    ids.shrink_to_fit();
    Bounds3f lb = box, rb = box;
    lb.hi[axis] = plane;
    rb.lo[axis] = plane;
    d.nodes[index].axis = axis;
    d.nodes[index].plane = plane;
    const int l = build_kd(d, lb, left, tris, k_left, leaf_boxes);
    const int r = build_kd(d, rb, right, tris, k - k_left, leaf_boxes);
    d.nodes[index].left = l;
    d.nodes[index].right = r;
    return index;
}

// Every leaf whose box enlarged by eps the triangle's bounding box overlaps (conservative).
void assign(const Directory& d, int n, const Bounds3f& tb, float eps, std::vector<int>& out) {
    const KdNode& node = d.nodes[n];
    if (node.leaf >= 0) {
        out.push_back(node.leaf);
        return;
    }
    if (tb.lo[node.axis] <= node.plane + eps) assign(d, node.left, tb, eps, out);
    if (tb.hi[node.axis] >= node.plane - eps) assign(d, node.right, tb, eps, out);
}

[[noreturn]] void bad_file(const fs::path& file, const std::string& why) { input_error("{}: {}", file.string(), why); }

}  // namespace

int64_t Directory::largest_resident_bytes() const {
    int64_t m = 0;
    for (const auto& s : sub_models) m = std::max(m, s.resident_bytes);
    return m;
}
int64_t Directory::total_resident_bytes() const {
    int64_t t = 0;
    for (const auto& s : sub_models) t += s.resident_bytes;
    return t;
}
uint64_t Directory::duplicated_triangles() const {
    uint64_t t = 0;
    for (const auto& s : sub_models) t += s.duplicated;
    return t;
}

void SubModel::build_accel(geometry::BuildQuality quality, const geometry::Visibility* visibility) {
    m_accel = geometry::build_accel(meshes, quality, visibility);
}

scene::SurfacePoint SubModel::surface(const geometry::Hit& hit) const {
    // The same function as scene::Scene::surface, on the same vertex values.
    const SubMesh& m = meshes[hit.mesh];
    scene::SurfacePoint sp = scene::interpolate_surface(
        m.positions.data(), m.normals.empty() ? nullptr : m.normals.data(), m.uvs.empty() ? nullptr : m.uvs.data(),
        m.indices[3 * hit.prim], m.indices[3 * hit.prim + 1], m.indices[3 * hit.prim + 2], hit.u, hit.v);
    sp.material = m.material[hit.prim];
    sp.global_prim = m.global_prim[hit.prim];
    return sp;
}

uint64_t SubModel::triangle_count() const {
    uint64_t n = 0;
    for (const auto& m : meshes) n += m.triangle_count();
    return n;
}
uint64_t SubModel::vertex_count() const {
    uint64_t n = 0;
    for (const auto& m : meshes) n += m.vertex_count();
    return n;
}
int64_t SubModel::array_bytes() const {
    int64_t b = 0;
    for (const auto& m : meshes)
        b += static_cast<int64_t>(m.positions.size() * 4 + m.normals.size() * 12 + m.uvs.size() * 8 +
                                  m.indices.size() * 4 + m.material.size() * 4 + m.global_prim.size() * 4);
    return b;
}
int64_t SubModel::resident_bytes() const { return array_bytes() + (m_accel ? m_accel->memory_bytes() : 0); }

uint64_t payload_hash(const void* data, size_t bytes) { return hash_bytes(0, data, bytes); }

uint64_t scene_geometry_hash(const scene::Scene& s) {
    uint64_t h = hash_combine(0x7669747261696cull, s.meshes.size());
    for (const auto& m : s.meshes) {
        h = hash_vec(h, m.positions);
        h = hash_vec(h, m.normals);
        h = hash_vec(h, m.uvs);
        h = hash_vec(h, m.indices);
        h = hash_vec(h, m.material);
    }
    return hash_combine(h, s.materials.size());
}

Partition partition_scene(const scene::Scene& scene, int domains) {
    if (domains < 1 || domains > 4096) input_error("--domains: {} is outside [1, 4096]", domains);
    Partition p;
    Directory& d = p.directory;
    d.domains = domains;
    d.scene_hash = scene_geometry_hash(scene);
    d.scene_triangles = scene.stats.triangles;
    Bounds3f b = scene.bounds;
    if (b.empty()) b = {{-1, -1, -1}, {1, 1, 1}};
    const float diag = length(b.diagonal());
    const float margin = std::max(1e-4f * diag, 1e-4f);
    for (int a = 0; a < 3; ++a) {
        b.lo[a] -= margin;
        b.hi[a] += margin;
    }
    d.root = b;
    d.eps_assign = 1e-5f * diag + 1e-6f;

    // Per triangle: centroid and byte cost (its share of the mesh's vertex arrays).
    std::vector<TriRef> tris;
    tris.reserve(scene.stats.triangles);
    for (const auto& m : scene.meshes) {
        if (m.normal_map)  // sub-models do not carry normal maps (docs/scene-format.md, "Normal maps")
            throw InputError(fmt::format("{}: normal maps are not supported with domain decomposition yet", m.name));
        if (m.alpha)  // nor alpha cut-outs (docs/scene-format.md, "Alpha cut-outs")
            throw InputError(fmt::format("{}: alpha cut-outs are not supported with domain decomposition yet", m.name));
        const size_t tc = m.triangle_count();
        if (tc == 0) continue;
        const double vbytes = 12.0 + (m.normals.empty() ? 0 : 12) + (m.uvs.empty() ? 0 : 8);
        const float cost = static_cast<float>(20.0 + vbytes * m.vertex_count() / tc);
        for (size_t t = 0; t < tc; ++t) {
            const Vec3f v0 = m.vertex(m.indices[3 * t]), v1 = m.vertex(m.indices[3 * t + 1]),
                        v2 = m.vertex(m.indices[3 * t + 2]);
            tris.push_back({(v0 + v1 + v2) * (1.0f / 3.0f), cost});
        }
    }
    std::vector<uint32_t> ids(tris.size());
    std::iota(ids.begin(), ids.end(), 0u);
    std::vector<Bounds3f> leaf_boxes;
    build_kd(d, d.root, ids, tris, domains, leaf_boxes);
    tris.clear();
    tris.shrink_to_fit();

    // Assignment with duplicates; then one sub-mesh per (sub-domain, source mesh).
    p.sub_models.resize(domains);
    d.sub_models.resize(domains);
    for (int k = 0; k < domains; ++k) {
        p.sub_models[k] = std::make_unique<SubModel>();
        p.sub_models[k]->sd = k;
        d.sub_models[k].box = leaf_boxes[k];
    }
    std::vector<std::vector<uint32_t>> lists(domains);
    std::vector<int> hits;
    for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const auto& m = scene.meshes[mi];
        for (auto& l : lists) l.clear();
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            Bounds3f tb;
            for (int j = 0; j < 3; ++j) tb.extend(m.vertex(m.indices[3 * t + j]));
            hits.clear();
            assign(d, 0, tb, d.eps_assign, hits);
            for (int k : hits) lists[k].push_back(t);
            for (size_t j = 1; j < hits.size(); ++j) ++d.sub_models[hits[j]].duplicated;
        }
        std::vector<uint32_t> remap(m.vertex_count());
        for (int k = 0; k < domains; ++k) {
            if (lists[k].empty()) continue;
            SubMesh sm;
            sm.source_mesh = mi;
            std::fill(remap.begin(), remap.end(), geometry::kInvalidId);
            // Vertices in the source's order (only those used).
            std::vector<uint32_t> used;
            for (uint32_t t : lists[k])
                for (int j = 0; j < 3; ++j) {
                    const uint32_t v = m.indices[3 * t + j];
                    if (remap[v] == geometry::kInvalidId) {
                        remap[v] = 0;
                        used.push_back(v);
                    }
                }
            std::sort(used.begin(), used.end());
            sm.positions.reserve(3 * used.size() + 1);
            for (uint32_t i = 0; i < used.size(); ++i) {
                const uint32_t v = used[i];
                remap[v] = i;
                sm.positions.insert(sm.positions.end(),
                                    {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]});
                if (!m.normals.empty()) sm.normals.push_back(m.normals[v]);
                if (!m.uvs.empty()) sm.uvs.push_back(m.uvs[v]);
            }
            sm.positions.push_back(0.0f);  // Embree padding
            for (uint32_t t : lists[k]) {
                for (int j = 0; j < 3; ++j) sm.indices.push_back(remap[m.indices[3 * t + j]]);
                sm.material.push_back(m.material[t]);
                sm.global_prim.push_back(m.prim_offset + t);
            }
            p.sub_models[k]->meshes.push_back(std::move(sm));
        }
    }
    for (int k = 0; k < domains; ++k) {
        SubModel& s = *p.sub_models[k];
        s.build_accel(geometry::BuildQuality::High, scene.material_visibility.data());
        auto& info = d.sub_models[k];
        info.triangles = s.triangle_count();
        info.vertices = s.vertex_count();
        info.file_bytes = static_cast<int64_t>(sizeof(BinaryHeader)) + s.array_bytes() +
                          static_cast<int64_t>(s.meshes.size() * sizeof(MeshHeader));
        info.resident_bytes = s.resident_bytes();
    }
    return p;
}

int64_t write_sub_model(const SubModel& s, const Directory& d, const fs::path& file) {
    std::string payload;
    payload.reserve(static_cast<size_t>(s.array_bytes()) + s.meshes.size() * sizeof(MeshHeader));
    for (const auto& m : s.meshes) {
        MeshHeader mh{m.source_mesh, static_cast<uint32_t>(m.vertex_count()), static_cast<uint32_t>(m.triangle_count()),
                      mesh_array_flags(!m.normals.empty(), !m.uvs.empty())};
        put_raw(payload, &mh, 1);
        put_mesh_arrays(payload, m);
        put_raw(payload, m.global_prim.data(), m.global_prim.size());
    }
    return write_binary_file(file, kSubModelFile, d, static_cast<uint32_t>(s.sd),
                             static_cast<uint32_t>(s.meshes.size()), payload);
}

namespace {

// A sub-model file's arrays (no BVH), checked against what the directory says of it: the
// triangle and vertex counts, and every vertex inside the directory's root box.
std::unique_ptr<SubModel> read_sub_model_arrays(const fs::path& dir, const Directory& d, int sd, bool checksum = true) {
    const fs::path file = dir / d.sub_models.at(sd).file;
    BinaryHeader h{};
    std::string payload = read_binary_file(file, kSubModelFile, d, &h, checksum);
    if (h.word0 != static_cast<uint32_t>(sd))
        bad_file(file, fmt::format("holds sub-domain {}, expected {}", h.word0, sd));

    auto s = std::make_unique<SubModel>();
    s->sd = sd;
    PayloadReader r(payload, file, kSubModelFile);
    for (uint32_t i = 0; i < h.word1; ++i) {
        MeshHeader mh{};
        r.take(&mh, sizeof mh);
        SubMesh m;
        m.source_mesh = mh.source_mesh;
        take_mesh_arrays(r, m, mh.vertex_count, mh.triangle_count, mh.flags);
        m.global_prim.resize(mh.triangle_count);
        r.take(m.global_prim.data(), m.global_prim.size() * sizeof(uint32_t));
        s->meshes.push_back(std::move(m));
    }
    if (r.remaining() != 0) r.fail("trailing bytes");
    const SubModelInfo& info = d.sub_models[static_cast<size_t>(sd)];
    const fs::path dir_file = dir / kDirectoryFile;
    if (s->triangle_count() != info.triangles)
        bad_file(dir_file,
                 fmt::format("sub-model {} holds {} triangles, the directory says {} (edited or foreign file?)",
                             file.filename().string(), s->triangle_count(), info.triangles));
    if (s->vertex_count() != info.vertices)
        bad_file(dir_file,
                 fmt::format("sub-model {} holds {} vertices, the directory says {} (edited or foreign file?)",
                             file.filename().string(), s->vertex_count(), info.vertices));
    for (const auto& m : s->meshes) {
        for (size_t v = 0; v < m.vertex_count(); ++v) {
            const Vec3f p{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
            for (int a = 0; a < 3; ++a)
                if (!(p[a] >= d.root.lo[a] && p[a] <= d.root.hi[a]))
                    bad_file(dir_file, fmt::format("sub-model {} has a vertex outside the root box (edited root?)",
                                                   file.filename().string()));
        }
        for (uint32_t idx : m.indices)
            if (idx >= m.vertex_count()) bad_file(file, "corrupt sub-model file (vertex index out of range)");
    }
    return s;
}

}  // namespace

std::unique_ptr<SubModel> read_sub_model(const fs::path& dir, const Directory& d, int sd,
                                         geometry::BuildQuality quality, bool checksum) {
    auto s = read_sub_model_arrays(dir, d, sd, checksum);
    s->build_accel(quality, d.material_visibility.empty() ? nullptr : d.material_visibility.data());
    return s;
}

void check_partition_files(const fs::path& dir, const Directory& d) {
    for (int k = 0; k < d.domains; ++k) (void)read_sub_model_arrays(dir, d, k);
    if (!d.replicated_file.empty()) (void)read_replicated_file(dir, d);
}

nlohmann::json partition_summary(const Directory& d) {
    nlohmann::json j;
    j["format"] = "vitrail-partition";
    j["version"] = kVersion;
    j["domains"] = d.domains;
    j["scene_hash"] = d.scene_hash;
    j["scene_triangles"] = d.scene_triangles;
    j["root"] = box_json(d.root);
    j["eps_assign"] = d.eps_assign;
    nlohmann::json nodes = nlohmann::json::array();
    for (const auto& n : d.nodes) nodes.push_back({n.axis, n.plane, n.left, n.right, n.leaf});
    j["nodes"] = nodes;
    nlohmann::json subs = nlohmann::json::array();
    for (const auto& s : d.sub_models)
        subs.push_back({{"file", s.file},
                        {"box", box_json(s.box)},
                        {"triangles", s.triangles},
                        {"duplicated", s.duplicated},
                        {"vertices", s.vertices},
                        {"file_bytes", s.file_bytes},
                        {"resident_bytes", s.resident_bytes}});
    j["sub_models"] = subs;
    j["duplicated_triangles"] = d.duplicated_triangles();
    j["source"] = d.source;
    if (!d.replicated_file.empty())
        j["replicated"] = {{"file", d.replicated_file}, {"file_bytes", d.replicated_file_bytes}};
    return j;
}

namespace {

// Writes the partition's files into `dir` (a new, empty folder).
void write_partition_files(const Partition& p, const fs::path& dir) {
    Directory d = p.directory;
    for (int k = 0; k < d.domains; ++k) {
        d.sub_models[k].file = fmt::format("sd_{:04d}.vsm", k);
        d.sub_models[k].file_bytes = write_sub_model(*p.sub_models[k], d, dir / d.sub_models[k].file);
    }
    d.replicated_file.clear();
    d.replicated_file_bytes = 0;
    if (p.replicated) {
        d.replicated_file = kReplicatedFile;
        d.replicated_file_bytes = write_replicated_file(*p.replicated, d, dir / d.replicated_file);
    }
    const std::string text = partition_summary(d).dump(1);
    write_file_atomically(dir / kDirectoryFile, text + "\n");
}

// Puts the complete folder `fresh` in place of `dir` (which may hold an older partition, or
// be an empty folder, or not exist): swapped in one step where the kernel can
// (renameat2 RENAME_EXCHANGE), else moved aside, replaced and removed.
void swap_in(const fs::path& fresh, const fs::path& dir) {
    std::error_code ec;
    if (!fs::exists(dir, ec)) {
        fs::rename(fresh, dir, ec);
        if (ec) input_error("-o {}: cannot create the folder: {}", dir.string(), ec.message());
        return;
    }
    if (::renameat2(AT_FDCWD, fresh.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
        fs::remove_all(fresh, ec);  // now the old partition
        return;
    }
    const fs::path old = temp_path_for(dir);
    fs::rename(dir, old, ec);
    if (ec) input_error("-o {}: cannot replace the old partition: {}", dir.string(), ec.message());
    fs::rename(fresh, dir, ec);
    if (ec) {
        std::error_code back;
        fs::rename(old, dir, back);
        input_error("-o {}: cannot replace the old partition: {}", dir.string(), ec.message());
    }
    fs::remove_all(old, ec);
}

}  // namespace

void write_partition(const Partition& p, const fs::path& dir) {
    // A sibling temporary folder, swapped in whole once complete: an error (a full disk) or a
    // kill leaves the old partition as it was and no partial one.
    std::error_code ec;
    const fs::path target = dir.filename().empty() ? dir.parent_path() : dir;
    const fs::path fresh = temp_path_for(target);
    if (!fs::create_directory(fresh, ec) || ec)
        input_error("-o {}: cannot create a folder beside it: {}", dir.string(), ec ? ec.message() : "exists");
    try {
        write_partition_files(p, fresh);
        swap_in(fresh, target);
    } catch (...) {
        fs::remove_all(fresh, ec);
        throw;
    }
}

bool is_partition_dir(const fs::path& dir) {
    std::error_code ec;
    return fs::is_regular_file(dir / kDirectoryFile, ec);
}

Directory read_directory(const fs::path& dir) {
    const fs::path file = dir / kDirectoryFile;
    const std::string text = read_input_file(file.string(), "partition directory file");
    Directory d;
    try {
        const nlohmann::json j = nlohmann::json::parse(text);
        if (j.value("format", "") != "vitrail-partition") bad_file(file, "not a vitrail partition directory");
        if (json_number<uint32_t>(j.at("version")) != kVersion) bad_file(file, "unsupported partition version");
        d.domains = json_number<int>(j.at("domains"));
        d.scene_hash = json_number<uint64_t>(j.at("scene_hash"));
        d.scene_triangles = json_number<uint64_t>(j.at("scene_triangles"));
        d.root = box_from(j.at("root"));
        d.eps_assign = json_number<float>(j.at("eps_assign"));
        for (const auto& n : j.at("nodes"))
            d.nodes.push_back({json_number<int>(n.at(0)), json_number<float>(n.at(1)), json_number<int>(n.at(2)),
                               json_number<int>(n.at(3)), json_number<int>(n.at(4))});
        for (const auto& s : j.at("sub_models")) {
            SubModelInfo info;
            info.file = s.at("file").get<std::string>();
            info.box = box_from(s.at("box"));
            info.triangles = json_number<uint64_t>(s.at("triangles"));
            info.duplicated = json_number<uint64_t>(s.at("duplicated"));
            info.vertices = json_number<uint64_t>(s.at("vertices"));
            info.file_bytes = json_number<int64_t>(s.at("file_bytes"));
            info.resident_bytes = json_number<int64_t>(s.at("resident_bytes"));
            d.sub_models.push_back(info);
        }
        d.source = j.value("source", nlohmann::json::object());
        if (const auto r = j.find("replicated"); r != j.end()) {
            d.replicated_file = r->at("file").get<std::string>();
            d.replicated_file_bytes = json_number<int64_t>(r->at("file_bytes"));
            if (d.replicated_file.empty() || fs::path(d.replicated_file).has_parent_path())
                bad_file(file, "replicated: expected a file name in the partition folder");
        }
    } catch (const nlohmann::json::exception& e) {
        bad_file(file, fmt::format("malformed partition directory: {}", e.what()));
    } catch (const std::out_of_range& e) {  // json_number
        bad_file(file, fmt::format("malformed partition directory: {}", e.what()));
    }
    // Structure: every node index in range, leaves exactly 0..K-1.
    if (d.domains < 1 || static_cast<int>(d.sub_models.size()) != d.domains || d.nodes.empty())
        bad_file(file, "domains and sub_models disagree");
    std::vector<int> seen(d.domains, 0);
    const int nn = static_cast<int>(d.nodes.size());
    for (const auto& n : d.nodes) {
        if (n.leaf >= 0) {
            if (n.leaf >= d.domains) bad_file(file, "leaf names a sub-domain out of range");
            ++seen[n.leaf];
        } else if (n.left <= 0 || n.left >= nn || n.right <= 0 || n.right >= nn || n.axis < 0 || n.axis > 2) {
            bad_file(file, "malformed kd tree");
        }
    }
    for (int c : seen)
        if (c != 1) bad_file(file, "malformed kd tree (leaves)");
    // Figures: finite, consistent boxes and counts (the sub-model files are checked against
    // them when read).
    auto finite_box = [](const Bounds3f& b) {
        for (int a = 0; a < 3; ++a)
            if (!std::isfinite(b.lo[a]) || !std::isfinite(b.hi[a]) || !(b.lo[a] <= b.hi[a])) return false;
        return true;
    };
    if (!finite_box(d.root)) bad_file(file, "root: not a finite box");
    if (!std::isfinite(d.eps_assign) || d.eps_assign < 0) bad_file(file, "eps_assign: must be finite and >= 0");
    uint64_t stored = 0, duplicated = 0;
    for (const auto& s : d.sub_models) {
        if (s.file.empty() || fs::path(s.file).has_parent_path() || s.file == "." || s.file == "..")
            bad_file(file, fmt::format("sub_models: '{}' is not a file name in the partition folder", s.file));
        if (!finite_box(s.box)) bad_file(file, fmt::format("sub_models: {}: box is not a finite box", s.file));
        if (s.duplicated > s.triangles)
            bad_file(file, fmt::format("sub_models: {}: more duplicated triangles than triangles", s.file));
        stored += s.triangles;
        duplicated += s.duplicated;
    }
    if (stored - duplicated != d.scene_triangles)
        bad_file(file, fmt::format("scene_triangles {} disagrees with the sub-models ({} stored, {} duplicated)",
                                   d.scene_triangles, stored, duplicated));
    return d;
}

ReplicatedScene replicated_scene(scene::Scene&& full) {
    ReplicatedFigures figures;
    figures.non_specular_area_m2 = render::photon::non_specular_area_m2(full);
    scene::Scene s;
    s.source = full.source;
    s.camera = full.camera;
    s.settings = full.settings;
    s.materials = std::move(full.materials);
    s.environment = full.environment;
    s.sun_input = full.sun_input;
    s.sun_sky = full.sun_sky;
    for (auto& m : full.meshes) {
        // The triangles the light tables refer to: emitters and pass-through sheets (portals).
        std::vector<uint32_t> tris;
        const uint32_t offset = m.prim_offset;
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            const scene::Material& mat = s.materials[m.material[t]];
            if (mat.emissive || mat.passes_shadow_rays()) tris.push_back(t);
        }
        if (tris.empty()) continue;
        scene::SceneMesh e;
        e.name = m.name;
        std::vector<uint32_t> remap(m.vertex_count(), geometry::kInvalidId);
        for (uint32_t t : tris) {
            for (int j = 0; j < 3; ++j) {
                const uint32_t v = m.indices[3 * t + j];
                if (remap[v] == geometry::kInvalidId) {
                    remap[v] = static_cast<uint32_t>(e.positions.size() / 3);
                    e.positions.insert(e.positions.end(),
                                       {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]});
                    if (!m.normals.empty()) e.normals.push_back(m.normals[v]);
                    if (!m.uvs.empty()) e.uvs.push_back(m.uvs[v]);
                }
                e.indices.push_back(remap[v]);
            }
            e.material.push_back(m.material[t]);
            figures.full_prim.push_back(offset + t);
        }
        s.add_mesh(std::move(e));
    }
    s.finalize();
    // Exactly the full scene's derived lights (finalize() must not prepare the suns twice).
    s.suns = full.suns;
    s.environment = full.environment;
    s.local_lights = full.local_lights;
    s.sun_state = full.sun_state;
    s.stats.triangles = full.stats.triangles;
    s.bounds = full.bounds;
    full.meshes.clear();
    return ReplicatedScene(std::move(s), std::move(figures));
}

std::string describe_partition(const fs::path& dir) {
    const Directory d = read_directory(dir);
    check_partition_files(dir, d);  // as a render reads them: a truncated or edited file is an error
    std::string out = fmt::format("partition {}: {} sub-domains of a scene of {} triangles (hash {:016x})\n",
                                  dir.string(), d.domains, d.scene_triangles, d.scene_hash);
    int64_t total_file = 0;
    uint64_t total_tris = 0;
    for (int k = 0; k < d.domains; ++k) {
        const auto& s = d.sub_models[k];
        total_file += s.file_bytes;
        total_tris += s.triangles;
        out +=
            fmt::format("  sd {:4d}  {:>10} triangles ({} duplicated)  {:8.2f} MiB on disk  {:8.2f} MiB resident  {}\n",
                        k, s.triangles, s.duplicated, s.file_bytes / 1048576.0, s.resident_bytes / 1048576.0, s.file);
    }
    const uint64_t dup = d.duplicated_triangles();
    out += fmt::format(
        "  total {} triangles stored, {} duplicated ({:.2f} % of the scene), {:.2f} MiB on disk, "
        "largest sub-model {:.2f} MiB resident\n",
        total_tris, dup, d.scene_triangles ? 100.0 * dup / d.scene_triangles : 0.0, total_file / 1048576.0,
        d.largest_resident_bytes() / 1048576.0);
    if (!d.replicated_file.empty())
        out += fmt::format("  replicated part (emitters, portals, on every process): {:.2f} MiB on disk  {}\n",
                           d.replicated_file_bytes / 1048576.0, d.replicated_file);
    return out;
}

}  // namespace vitrail::ddm
