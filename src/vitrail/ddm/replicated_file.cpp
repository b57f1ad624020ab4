#include "vitrail/ddm/replicated_file.h"

#include <string>

#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/ddm/binary_file.h"

namespace vitrail::ddm {
namespace fs = std::filesystem;

namespace {

constexpr BinaryKind kReplicatedKind{"VTRLREP1", 1, "replicated-part"};
constexpr uint32_t kInfoSection = 1;
constexpr uint32_t kMeshSection = 2;
constexpr uint32_t kFullPrimSection = 3;  // ReplicatedFigures::full_prim (uint32 per triangle)

struct SectionHeader {
    uint32_t kind, reserved;
    uint64_t bytes;
};
static_assert(sizeof(SectionHeader) == 16);

struct MeshHeader {
    uint32_t vertex_count, triangle_count, flags, name_bytes;  // flags: 1 normals, 2 uvs
};

void put_section(std::string& payload, uint32_t kind, const std::string& bytes) {
    const SectionHeader sh{kind, 0, bytes.size()};
    put_raw(payload, &sh, 1);
    payload += bytes;
}

nlohmann::json rgb(const float* c) { return {c[0], c[1], c[2]}; }

// The flags ReplicatedPart::material_flags records of a material.
uint8_t material_flags(const scene::Material& m) {
    return static_cast<uint8_t>((m.emissive ? 1 : 0) | (m.passes_shadow_rays() ? 2 : 0));
}

nlohmann::json info_json(const ReplicatedPart& g) {
    nlohmann::json j;
    j["bounds"] = {{g.bounds.lo.x, g.bounds.lo.y, g.bounds.lo.z}, {g.bounds.hi.x, g.bounds.hi.y, g.bounds.hi.z}};
    j["triangles"] = g.triangles;
    j["non_specular_area_m2"] = g.figures.non_specular_area_m2;
    nlohmann::json mats = nlohmann::json::array();
    for (size_t i = 0; i < g.material_names.size(); ++i)
        mats.push_back({{"name", g.material_names[i]},
                        {"emissive", (g.material_flags[i] & 1) != 0},
                        {"passes_shadow_rays", (g.material_flags[i] & 2) != 0}});
    j["materials"] = mats;
    nlohmann::json files = nlohmann::json::array();
    for (const auto& mf : g.record.mesh_files) {
        nlohmann::json imported = nlohmann::json::array();
        for (const auto& im : mf.imported)
            imported.push_back({{"name", im.name},
                                {"has_diffuse", im.has_diffuse},
                                {"diffuse_rgb", rgb(im.diffuse_rgb)},
                                {"opacity", im.opacity},
                                {"transmission_rgb", rgb(im.transmission_rgb)},
                                {"diffuse_texture", im.diffuse_texture}});
        files.push_back({{"names", mf.names}, {"used", mf.used}, {"imported", imported}});
    }
    j["mesh_files"] = files;
    j["description"] = g.record.description;
    return j;
}

void read_info(const nlohmann::json& j, ReplicatedPart& g) {
    const auto& b = j.at("bounds");
    for (int a = 0; a < 3; ++a) {
        g.bounds.lo[a] = b.at(0).at(a).get<float>();
        g.bounds.hi[a] = b.at(1).at(a).get<float>();
    }
    g.triangles = j.at("triangles").get<size_t>();
    g.figures.non_specular_area_m2 = j.at("non_specular_area_m2").get<double>();
    for (const auto& m : j.at("materials")) {
        g.material_names.push_back(m.at("name").get<std::string>());
        g.material_flags.push_back(static_cast<uint8_t>((m.at("emissive").get<bool>() ? 1 : 0) |
                                                        (m.at("passes_shadow_rays").get<bool>() ? 2 : 0)));
    }
    for (const auto& f : j.at("mesh_files")) {
        scene::MeshFileMaterials mf;
        mf.names = f.at("names").get<std::vector<std::string>>();
        mf.used = f.at("used").get<std::vector<uint8_t>>();
        for (const auto& im : f.at("imported")) {
            io::ImportedMaterial m;
            m.name = im.at("name").get<std::string>();
            m.has_diffuse = im.at("has_diffuse").get<bool>();
            m.opacity = im.at("opacity").get<float>();
            for (int c = 0; c < 3; ++c) {
                m.diffuse_rgb[c] = im.at("diffuse_rgb").at(c).get<float>();
                m.transmission_rgb[c] = im.at("transmission_rgb").at(c).get<float>();
            }
            m.diffuse_texture = im.at("diffuse_texture").get<std::string>();
            mf.imported.push_back(std::move(m));
        }
        g.record.mesh_files.push_back(std::move(mf));
    }
    g.record.description = j.at("description");
}

[[noreturn]] void bad_file(const fs::path& file, const std::string& why) { input_error("{}: {}", file.string(), why); }

// scene::Reload::attach_geometry of the replicated part: its meshes' material indices refer to
// the full scene's materials, which the description must still give (the same names and light
// roles, in the same order; else it changed since the partition). `s.source` is the loader's
// file label.
void attach_part(scene::Scene& s, ReplicatedPart& part) {
    const auto& mats = s.materials;
    const std::string& hint = part.stale_hint;
    if (part.material_flags.size() != part.material_names.size())
        input_error("{}: malformed replicated material list; {}", s.source, hint);
    if (mats.size() != part.material_names.size())
        input_error("{}: /materials: {} materials, the partition was made with {}; {}", s.source, mats.size(),
                    part.material_names.size(), hint);
    for (size_t i = 0; i < mats.size(); ++i) {
        if (mats[i].name != part.material_names[i])
            input_error("{}: /materials: material {} is '{}', the partition was made with '{}'; {}", s.source, i,
                        mats[i].name, part.material_names[i], hint);
        if (material_flags(mats[i]) != part.material_flags[i])
            input_error("{}: /materials: material '{}' became or stopped being an emitter or pass-through glass; {}",
                        s.source, mats[i].name, hint);
    }
    for (auto& m : part.meshes) s.add_mesh(std::move(m));
    // The full scene's figures, as replicated_scene keeps them.
    s.bounds = part.bounds;
    s.stats.triangles = part.triangles;
}

}  // namespace

ReplicatedPart make_replicated_part(scene::Scene&& full, scene::LoadRecord record) {
    ReplicatedScene rep = replicated_scene(std::move(full));
    ReplicatedPart part;
    part.record = std::move(record);
    part.meshes = rep.meshes;  // copies: `rep`'s acceleration structure refers to its arrays
    part.bounds = rep.bounds;
    part.triangles = rep.stats.triangles;
    part.figures = std::move(static_cast<ReplicatedFigures&>(rep));
    for (const auto& m : rep.materials) {
        part.material_names.push_back(m.name);
        part.material_flags.push_back(material_flags(m));
    }
    return part;
}

int64_t write_replicated_file(const ReplicatedPart& part, const Directory& d, const fs::path& file) {
    const ReplicatedPart& g = part;
    std::string meshes;
    const auto count = static_cast<uint32_t>(g.meshes.size());
    put_raw(meshes, &count, 1);
    for (const auto& m : g.meshes) {
        const MeshHeader mh{static_cast<uint32_t>(m.vertex_count()), static_cast<uint32_t>(m.triangle_count()),
                            mesh_array_flags(!m.normals.empty(), !m.uvs.empty()), static_cast<uint32_t>(m.name.size())};
        put_raw(meshes, &mh, 1);
        put_raw(meshes, m.name.data(), m.name.size());
        put_mesh_arrays(meshes, m);
    }
    std::string prims;
    put_raw(prims, g.figures.full_prim.data(), g.figures.full_prim.size());
    std::string payload;
    put_section(payload, kInfoSection, info_json(g).dump());
    put_section(payload, kMeshSection, meshes);
    put_section(payload, kFullPrimSection, prims);

    return write_binary_file(file, kReplicatedKind, d, 3, 0, payload);
}

ReplicatedPart read_replicated_file(const fs::path& dir, const Directory& d) {
    if (d.replicated_file.empty())
        input_error(
            "{}: the partition has no replicated-part file (made by an older vitrail); "
            "run 'vitrail partition' again",
            (dir / "partition.json").string());
    const fs::path file = dir / d.replicated_file;
    BinaryHeader h{};
    const std::string payload = read_binary_file(file, kReplicatedKind, d, &h);

    ReplicatedPart part;
    ReplicatedPart& g = part;
    bool have_info = false, have_meshes = false, have_prims = false;
    PayloadReader r(payload, file, kReplicatedKind);
    for (uint32_t i = 0; i < h.word0; ++i) {  // sections
        SectionHeader sh{};
        r.take(&sh, sizeof sh);
        if (sh.bytes > r.remaining()) r.fail("section size");
        const size_t off = r.offset(), end = off + sh.bytes;
        if (sh.kind == kInfoSection) {
            try {
                read_info(nlohmann::json::parse(payload.begin() + static_cast<std::ptrdiff_t>(off),
                                                payload.begin() + static_cast<std::ptrdiff_t>(end)),
                          g);
            } catch (const nlohmann::json::exception& e) {
                bad_file(file, fmt::format("malformed replicated-part info: {}", e.what()));
            }
            have_info = true;
            r.seek(end);
        } else if (sh.kind == kMeshSection) {
            uint32_t count = 0;
            r.take(&count, 4);
            for (uint32_t m = 0; m < count; ++m) {
                MeshHeader mh{};
                r.take(&mh, sizeof mh);
                scene::SceneMesh sm;
                if (mh.name_bytes > r.remaining()) r.fail("mesh name size");
                sm.name.resize(mh.name_bytes);
                r.take(sm.name.data(), sm.name.size());
                take_mesh_arrays(r, sm, mh.vertex_count, mh.triangle_count, mh.flags);
                g.meshes.push_back(std::move(sm));
            }
            if (r.offset() != end) r.fail("mesh section size");
            have_meshes = true;
        } else if (sh.kind == kFullPrimSection) {
            if (sh.bytes % 4 != 0) r.fail("primitive ids");
            g.figures.full_prim.resize(sh.bytes / 4);
            r.take(g.figures.full_prim.data(), sh.bytes);
            have_prims = true;
        } else {
            r.seek(end);  // a section of a later writer this reader does not need
        }
    }
    if (r.remaining() != 0) r.fail("trailing bytes");
    if (!have_info || !have_meshes || !have_prims)
        bad_file(file, "corrupt replicated-part file (a section is missing)");
    size_t tris = 0;
    for (const auto& m : g.meshes) tris += m.triangle_count();
    if (g.figures.full_prim.size() != tris)
        bad_file(file, "corrupt replicated-part file (one primitive id per triangle)");
    for (const auto& m : g.meshes)
        for (uint32_t mi : m.material)
            if (mi >= g.material_names.size()) bad_file(file, "corrupt replicated-part file (material out of range)");
    g.stale_hint =
        fmt::format("the scene changed since the partition {} was made; run 'vitrail partition' again", dir.string());
    return part;
}

ReplicatedScene load_replicated_scene(const fs::path& dir, const Directory& d,
                                      const std::function<scene::Scene(const scene::LoadOptions&)>& load_source) {
    ReplicatedPart part = read_replicated_file(dir, d);
    scene::Reload reload;
    reload.record = &part.record;
    reload.stale_hint = part.stale_hint;
    reload.attach_geometry = [&part](scene::Scene& s) { attach_part(s, part); };
    scene::LoadOptions options;
    options.reload = &reload;
    scene::Scene s = load_source(options);
    s.source = dir.string();
    return ReplicatedScene(std::move(s), std::move(part.figures));
}

}  // namespace vitrail::ddm
