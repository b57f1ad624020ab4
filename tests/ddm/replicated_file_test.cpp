// The replicated part of a partition on disk (ddm/replicated_file.h): a scene loaded from a
// partition folder without its mesh files equals replicated_scene(full) and renders the same
// bits as the full scene; a missing, truncated, foreign or corrupt replicated file, or a
// description whose materials changed since the partition, is an InputError naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "support/paths.h"
#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "ddm/ddm_helpers.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/domain_backend.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/ddm/replicated_file.h"
#include "vitrail/render/photon/photon_tracer.h"
#include "vitrail/render/renderer.h"
#include "vitrail/render/scene_backend.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using test::merge;
using test::quad_mesh;

// A closed 1 m room lit by the sun through a glazed opening in the ceiling (portal triangles)
// and by a small lamp (emitter triangles) in a mesh of its own.
Json room_json(bool lamp_emits = true) {
    const Vec3f sd = normalize(Vec3f{0.3f, 0.2f, 0.9f});
    return {{"vitrail", 1},
            {"camera",
             {{"eye", {0.85, 0.15, 0.6}},
              {"look_at", {0.2, 0.8, 0.3}},
              {"up", {0, 0, 1}},
              {"fov_deg", 70},
              {"width", 24},
              {"height", 20}}},
            {"render", {{"spp", 4}, {"integrator", "path"}, {"max_depth", 8}}},
            {"materials",
             {{"wall", {{"type", "diffuse"}, {"reflectance", 0.5}}},
              {"pane", {{"type", "thin_glass"}, {"transmittance", 0.9}, {"reflectance", 0.05}}},
              {"lamp", lamp_emits ? Json{{"type", "diffuse"}, {"reflectance", 0.0}, {"emission", 5.0}}
                                  : Json{{"type", "diffuse"}, {"reflectance", 0.0}}}}},
            {"meshes", Json::array({{{"file", "room"}}, {{"file", "lamp"}}})},
            {"lights", Json::array({{{"type", "sun"}, {"direction", {sd.x, sd.y, sd.z}}, {"irradiance", 1.0}}})}};
}

scene::MeshMap room_meshes() {
    geometry::TriangleMesh m = test::glazed_room(true);
    scene::MeshMap mm;
    mm["room"] = m;
    mm["lamp"] = merge(quad_mesh({0.35f, 0.35f, 0.95f}, {0, 0.3f, 0}, {0.3f, 0, 0}, "lamp"),
                       quad_mesh({0.1f, 0.6f, 0.2f}, {0.1f, 0, 0}, {0, 0, 0.1f}, "wall"));
    return mm;
}

// Partitions the room (loaded with a record, as `vitrail partition` does) into K sub-domains
// written to a fresh folder.
fs::path write_room_partition(const std::string& name, int K) {
    scene::LoadRecord record;
    scene::LoadOptions lo;
    lo.record = &record;
    scene::Scene full = scene::load_scene_json(room_json(), "room", ".", room_meshes(), lo);
    ddm::Partition p = ddm::partition_scene(full, K);
    p.replicated = ddm::make_replicated_part(std::move(full), std::move(record));
    const fs::path dir = fs::path(test::temp_dir()) / name;
    fs::remove_all(dir);
    ddm::write_partition(p, dir);
    return dir;
}

// The replicated scene of a room partition, loaded with no mesh given (an empty mesh map: a
// read of the geometry would fail).
ddm::ReplicatedScene load_room_replicated(const fs::path& dir, bool lamp_emits = true) {
    const ddm::Directory d = ddm::read_directory(dir);
    return ddm::load_replicated_scene(dir, d, [&](const scene::LoadOptions& lo) {
        return scene::load_scene_json(room_json(lamp_emits), "room", ".", {}, lo);
    });
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(DdmReplicatedFile, LoadedWithoutGeometryEqualsReplicatedSceneAndRendersTheSameBits) {
    const fs::path dir = write_room_partition("rep_room", 3);
    const ddm::Directory d = ddm::read_directory(dir);
    EXPECT_EQ(d.replicated_file, ddm::kReplicatedFile);
    EXPECT_EQ(static_cast<int64_t>(fs::file_size(dir / d.replicated_file)), d.replicated_file_bytes);

    scene::Scene full = scene::load_scene_json(room_json(), "room", ".", room_meshes());
    const ddm::ReplicatedScene mem =
        ddm::replicated_scene(scene::load_scene_json(room_json(), "room", ".", room_meshes()));
    ddm::ReplicatedScene rep = load_room_replicated(dir);
    EXPECT_EQ(rep.source, dir.string());
    // Geometry: the emitter and portal triangles only, bit for bit, in the same meshes.
    ASSERT_EQ(rep.meshes.size(), mem.meshes.size());
    ASSERT_EQ(rep.meshes.size(), 2u);
    for (size_t i = 0; i < rep.meshes.size(); ++i) {
        EXPECT_EQ(rep.meshes[i].name, mem.meshes[i].name);
        EXPECT_EQ(rep.meshes[i].positions, mem.meshes[i].positions);
        EXPECT_EQ(rep.meshes[i].indices, mem.meshes[i].indices);
        EXPECT_EQ(rep.meshes[i].material, mem.meshes[i].material);
        EXPECT_EQ(rep.meshes[i].prim_offset, mem.meshes[i].prim_offset);
    }
    EXPECT_EQ(rep.meshes[0].triangle_count(), 2u);  // the pane
    EXPECT_EQ(rep.meshes[1].triangle_count(), 2u);  // the lamp, not the box beside it
    // The full scene's figures.
    EXPECT_EQ(rep.stats.triangles, full.stats.triangles);
    EXPECT_EQ(rep.bounds.lo, full.bounds.lo);
    EXPECT_EQ(rep.bounds.hi, full.bounds.hi);
    // Photon mapping's figures: the full scene's ids of the kept triangles, the stored area.
    EXPECT_EQ(rep.full_prim, mem.full_prim);
    ASSERT_EQ(rep.full_prim.size(), 4u);
    EXPECT_NE(rep.full_prim[0], 0u);  // the pane is not the full scene's first triangle
    EXPECT_EQ(rep.non_specular_area_m2, render::photon::non_specular_area_m2(full));
    EXPECT_GT(rep.non_specular_area_m2, 5.0);  // the room's six walls, less the opening
    // Lights sampled exactly as in the full scene.
    EXPECT_EQ(rep.area_lights.cdf, full.area_lights.cdf);
    EXPECT_EQ(rep.area_lights.pick_pdf, full.area_lights.pick_pdf);
    EXPECT_EQ(rep.area_lights.total_power, full.area_lights.total_power);
    ASSERT_EQ(rep.portals.triangles.size(), full.portals.triangles.size());
    EXPECT_EQ(rep.portals.total_area, full.portals.total_area);
    ASSERT_EQ(rep.suns.size(), 1u);
    EXPECT_EQ(rep.suns[0].to_sun, full.suns[0].to_sun);
    ASSERT_EQ(rep.materials.size(), full.materials.size());

    // The image: the decomposed render over the folder's sub-models with the replicated part
    // from the file, against the one-domain render of the full scene and the in-memory
    // replicated part.
    render::RenderOptions ro;
    ro.threads = 2;
    render::RenderStats st;
    const auto ref_film = render::render_image(full, ro, st);
    EXPECT_GT(test::channel_mean(ref_film->xyz(full.settings.spp), 1), 0.0);  // lit through the pane and by the lamp
    const uint64_t ref = ref_film->checksum();
    ddm::SubModelSource src;
    src.directory = &d;
    src.folder = dir;
    ddm::DdmOptions o;
    o.chunk_rays = 256;
    render::RenderStats s1, s2;
    EXPECT_EQ(ddm::render_domains(rep, src, ro, o, s1)->checksum(), ref);
    EXPECT_EQ(ddm::render_domains(mem, src, ro, o, s2)->checksum(), ref);

    // sppm: photons aimed at the pane (its full-scene id), the automatic radius from the area.
    for (scene::Scene* s : {&full, static_cast<scene::Scene*>(&rep)}) {
        s->settings.integrator = scene::IntegratorKind::Sppm;
        s->settings.photon.photons = 5000;
        s->settings.photon.passes = 2;
    }
    render::RenderStats s3, s4;
    const uint64_t ref_sppm = render::render_image(full, ro, s3)->checksum();
    EXPECT_EQ(ddm::render_domains(rep, src, ro, o, s4)->checksum(), ref_sppm);
    EXPECT_EQ(s4.extra["photons_rejected"], s3.extra["photons_rejected"]);
    EXPECT_EQ(s4.extra["initial_radius_m"], s3.extra["initial_radius_m"]);
}

TEST(DdmReplicatedFile, BackendsGivePhotonMappingTheFullScenesFiguresAndASlicedPartIsALogicError) {
    const fs::path dir = write_room_partition("rep_figures", 2);
    const ddm::Directory d = ddm::read_directory(dir);
    ddm::SubModelSource src;
    src.directory = &d;
    src.folder = dir;
    render::RenderOptions ro;
    ro.threads = 1;
    const scene::Scene full = scene::load_scene_json(room_json(), "room", ".", room_meshes());
    const render::SceneBackend whole(full, ro);
    EXPECT_TRUE(whole.traced_prims().empty());  // the whole scene's ids are the traced ones
    EXPECT_GT(whole.non_specular_area_m2(), 5.0);

    // The replicated part: its area is the full scene's, its ids the full scene's ids of its
    // four triangles (the pane and the lamp).
    const ddm::ReplicatedScene rep = load_room_replicated(dir);
    const ddm::DomainBackend part(rep, src, ro, ddm::DdmOptions{});
    EXPECT_EQ(part.non_specular_area_m2(), whole.non_specular_area_m2());
    const auto ids = part.traced_prims();
    EXPECT_EQ(std::vector<uint32_t>(ids.begin(), ids.end()), rep.full_prim);
    EXPECT_EQ(ids.size(), 4u);

    // The full scene over the same partition: its own figures.
    const ddm::DomainBackend over_full(full, src, ro, ddm::DdmOptions{});
    EXPECT_EQ(over_full.non_specular_area_m2(), whole.non_specular_area_m2());
    EXPECT_TRUE(over_full.traced_prims().empty());

    // A replicated part sliced to a scene::Scene has lost its figures: refused, not rendered
    // with the wrong primitive ids.
    const scene::Scene sliced = load_room_replicated(dir);
    render::RenderStats st;
    EXPECT_THROW(ddm::render_domains(sliced, src, ro, ddm::DdmOptions{}, st), std::logic_error);
}

TEST(DdmReplicatedFile, MaterialsFromTheMeshFileAndTheFramedCameraWithoutTheFile) {
    // A bare OBJ model: every material is a default guessed from the file (glass by name), and
    // the camera is framed on the full scene's bounds. The file is deleted before the reload.
    const fs::path d = fs::path(test::temp_dir()) / "rep_obj";
    fs::remove_all(d);
    fs::create_directories(d);
    {
        std::ofstream mtl(d / "m.mtl");
        mtl << "newmtl stone\nKd 0.6 0.5 0.4\nnewmtl window_glass\nKd 0.2 0.2 0.2\nd 0.3\nTf 0.8 0.2 0.1\n";
        std::ofstream obj(d / "m.obj");
        obj << "mtllib m.mtl\nv 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nv 0 0 2\nv 4 0 2\nv 4 3 2\n"
               "usemtl stone\nf 1 2 3\nf 1 3 4\nf 1 2 6\nusemtl window_glass\nf 1 6 5\nf 2 3 7\n";
    }
    const std::string model = (d / "m.obj").string();
    scene::LoadRecord record;
    scene::BareModelOptions bm;
    bm.up_axis = 'z';
    bm.load.record = &record;
    scene::Scene full = scene::load_bare_model(model, bm);
    ASSERT_EQ(full.materials.size(), 2u);
    ASSERT_EQ(record.mesh_files.size(), 1u);
    const scene::Camera cam = full.camera;
    const auto full_names = std::vector<std::string>{full.materials[0].name, full.materials[1].name};
    const std::string type1 = full.materials[1].type_name();
    const size_t tris = full.stats.triangles;
    ddm::Partition p = ddm::partition_scene(full, 2);
    p.replicated = ddm::make_replicated_part(std::move(full), std::move(record));
    const fs::path dir = d / "part";
    ddm::write_partition(p, dir);
    fs::remove(d / "m.obj");
    fs::remove(d / "m.mtl");

    const ddm::Directory dd = ddm::read_directory(dir);
    const scene::Scene rep = ddm::load_replicated_scene(dir, dd, [&](const scene::LoadOptions& lo) {
        scene::BareModelOptions o;
        o.up_axis = 'z';
        o.load = lo;
        return scene::load_bare_model(model, o);
    });
    ASSERT_EQ(rep.materials.size(), 2u);
    EXPECT_EQ(rep.materials[0].name, full_names[0]);
    EXPECT_EQ(rep.materials[1].name, full_names[1]);
    EXPECT_STREQ(rep.materials[1].type_name(), type1.c_str());
    EXPECT_TRUE(rep.materials[1].passes_shadow_rays());
    EXPECT_EQ(rep.stats.triangles, tris);
    ASSERT_EQ(rep.meshes.size(), 1u);
    EXPECT_EQ(rep.meshes[0].triangle_count(), 2u);  // the two glass triangles
    EXPECT_EQ(rep.camera.eye, cam.eye);
    EXPECT_EQ(rep.camera.look_at, cam.look_at);
}

TEST(DdmReplicatedFile, BuiltInNaveIsNotGeneratedAgain) {
    scene::LoadRecord record;
    scene::LoadOptions lo;
    lo.record = &record;
    scene::Scene full = scene::load_builtin_nave(2, lo);
    const scene::Camera cam = full.camera;
    const size_t tris = full.stats.triangles, portals = full.portals.triangles.size();
    ddm::Partition p = ddm::partition_scene(full, 2);
    p.replicated = ddm::make_replicated_part(std::move(full), std::move(record));
    const fs::path dir = fs::path(test::temp_dir()) / "rep_nave";
    fs::remove_all(dir);
    ddm::write_partition(p, dir);
    const scene::Scene rep = ddm::load_replicated_scene(dir, ddm::read_directory(dir), [](const scene::LoadOptions& o) {
        return scene::load_builtin_nave(99, o);  // the bays are the description's, not 99
    });
    EXPECT_EQ(rep.stats.triangles, tris);
    EXPECT_EQ(rep.portals.triangles.size(), portals);
    EXPECT_EQ(rep.camera.eye, cam.eye);
    EXPECT_EQ(rep.camera.look_at, cam.look_at);
    uint64_t stored = 0;
    for (const auto& m : rep.meshes) stored += m.triangle_count();
    EXPECT_EQ(stored, portals);
}

TEST(DdmReplicatedFile, BadReplicatedFilesAreClearErrorsNamingTheFile) {
    const fs::path dir = write_room_partition("rep_bad", 2);
    const fs::path file = dir / ddm::kReplicatedFile;
    const std::string good = [&] {
        std::ifstream in(file, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    auto restore = [&] { std::ofstream(file, std::ios::binary | std::ios::trunc) << good; };
    auto load_error = [&] { return error_of([&] { load_room_replicated(dir); }); };

    // Truncated.
    fs::resize_file(file, good.size() - 7);
    std::string e = load_error();
    EXPECT_NE(e.find(file.string()), std::string::npos) << e;
    EXPECT_NE(e.find("truncated"), std::string::npos) << e;
    fs::resize_file(file, 20);
    e = load_error();
    EXPECT_NE(e.find("truncated"), std::string::npos) << e;
    // Not a replicated-part file.
    { std::ofstream(file, std::ios::binary | std::ios::trunc) << std::string(100, 'x'); }
    e = load_error();
    EXPECT_NE(e.find(file.string()), std::string::npos) << e;
    EXPECT_NE(e.find("bad magic"), std::string::npos) << e;
    // Corrupt payload (one byte of the meshes flipped).
    restore();
    {
        std::string bad = good;
        bad[bad.size() - 5] ^= 0x5a;
        std::ofstream(file, std::ios::binary | std::ios::trunc) << bad;
    }
    e = load_error();
    EXPECT_NE(e.find("checksum"), std::string::npos) << e;
    // From another partition (another K of the same scene: the header's K differs).
    const fs::path other = write_room_partition("rep_other", 3);
    fs::copy_file(other / ddm::kReplicatedFile, file, fs::copy_options::overwrite_existing);
    e = load_error();
    EXPECT_NE(e.find(file.string()), std::string::npos) << e;
    EXPECT_NE(e.find("another partition or scene"), std::string::npos) << e;
    // Missing file.
    fs::remove(file);
    e = load_error();
    EXPECT_NE(e.find(file.string()), std::string::npos) << e;
    EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
    // A directory without the entry (an older partition).
    restore();
    ddm::Directory d = ddm::read_directory(dir);
    d.replicated_file.clear();
    e = error_of([&] { ddm::read_replicated_file(dir, d); });
    EXPECT_NE(e.find("partition.json"), std::string::npos) << e;
    EXPECT_NE(e.find("run 'vitrail partition' again"), std::string::npos) << e;
    // The description changed since: the lamp no longer emits.
    e = error_of([&] { load_room_replicated(dir, false); });
    EXPECT_NE(e.find("lamp"), std::string::npos) << e;
    EXPECT_NE(e.find("run 'vitrail partition' again"), std::string::npos) << e;
    // Restored: loads again.
    EXPECT_EQ(load_room_replicated(dir).meshes.size(), 2u);
}

}  // namespace
}  // namespace vitrail
