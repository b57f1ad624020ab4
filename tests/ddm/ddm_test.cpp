// Domain decomposition: routing by ray parameter (faces grazed and followed), the partition
// (coverage, duplicates, files and their errors), and the decomposed renderer against the
// one-domain renderer: bit-identical films for K in {1, 2, 3, 8}, thread counts, direct and
// path, with and without pass-through glass, under a memory budget; conservation of rays.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstring>
#include <fstream>
#include <iterator>

#include "support/paths.h"
#include "ddm/ddm_helpers.h"
#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "vitrail/ddm/binary_file.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/ddm/route.h"
#include "vitrail/render/renderer.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using ddm::Directory;
using geometry::TriangleMesh;
using test::merge;
using test::quad_mesh;

// A closed 1 m room with an opening in the ceiling, optionally glazed with a thin pane; a
// cluster of tiny quads just behind the camera makes the kd split cut tiny cells around it.
TriangleMesh room(bool glazed, bool cluster) {
    TriangleMesh m = test::glazed_room(glazed);
    if (cluster) {
        // Quads of 2 mm on a 5 mm grid in a 4 cm cube centred on the eye, only behind it.
        const Vec3f eye{0.85f, 0.15f, 0.6f}, fwd = normalize(Vec3f{0.2f, 0.8f, 0.3f} - eye);
        for (int i = -4; i < 4; ++i)
            for (int j = -4; j < 4; ++j)
                for (int k = -4; k < 4; ++k) {
                    const Vec3f p = eye + Vec3f{0.005f * i + 0.001f, 0.005f * j + 0.001f, 0.005f * k + 0.001f};
                    if (dot(p - eye, fwd) > -0.004f) continue;
                    m = merge(m, quad_mesh(p, {0.002f, 0, 0}, {0, 0, 0.002f}, "wall"));
                }
    }
    return m;
}

scene::Scene room_scene(const std::string& integrator, bool glazed, bool area_light = false, bool cluster = false,
                        int spp = 4) {
    const Vec3f sd = normalize(Vec3f{0.3f, 0.2f, 0.9f});
    Json lights = Json::array();
    lights.push_back(
        {{"type", "sun"}, {"direction", {sd.x, sd.y, sd.z}}, {"irradiance", 1.0}, {"angular_diameter_deg", 0.53}});
    Json meshes = Json::array({{{"file", "room"}}});
    if (area_light) meshes.push_back({{"file", "lamp"}});
    Json j = {{"vitrail", 1},
              {"camera",
               {{"eye", {0.85, 0.15, 0.6}},
                {"look_at", {0.2, 0.8, 0.3}},
                {"up", {0, 0, 1}},
                {"fov_deg", 70},
                {"width", 24},
                {"height", 20}}},
              {"render", {{"spp", spp}, {"integrator", integrator}, {"max_depth", 12}}},
              {"materials",
               {{"wall", {{"type", "diffuse"}, {"reflectance", 0.5}}},
                {"pane", {{"type", "thin_glass"}, {"transmittance", 0.9}, {"reflectance", 0.05}}},
                {"lamp", {{"type", "diffuse"}, {"reflectance", 0.0}, {"emission", 5.0}}}}},
              {"meshes", meshes},
              {"lights", lights}};
    if (!glazed) j["materials"].erase("pane");  // no pass-through material: occlusion queries
    scene::MeshMap mm;
    mm["room"] = room(glazed, cluster);
    mm["lamp"] = quad_mesh({0.35f, 0.35f, 0.95f}, {0, 0.3f, 0}, {0.3f, 0, 0}, "lamp");
    scene::Scene s = test::scene_from(j, mm);
    EXPECT_STREQ(s.camera.prepare(), "");
    return s;
}

using test::reference_checksum;
using DdmResult = test::DdmRun;

DdmResult ddm_render(const scene::Scene& s, int K, int threads, int64_t budget = 0, size_t queue_records = 0) {
    return test::ddm_render(s, K, test::ddm_options(budget, queue_records), threads);
}

// ---------------------------------------------------------------- routing

Directory two_boxes() {
    // Root [0,2] x [0,1] x [0,1], split at x = 1: sd 0 left, sd 1 right.
    Directory d;
    d.domains = 2;
    d.root = {{0, 0, 0}, {2, 1, 1}};
    d.nodes = {{0, 1.0f, 1, 2, -1}, {0, 0, -1, -1, 0}, {0, 0, -1, -1, 1}};
    d.sub_models.resize(2);
    return d;
}

TEST(DdmRoute, HalfOpenIntervalsTileTheRay) {
    const Directory d = two_boxes();
    const Vec3f o{0.25f, 0.5f, 0.5f}, dir = normalize(Vec3f{1, 0.1f, 0.05f});
    const auto a = ddm::route(d, o, dir, 0.0f);
    EXPECT_EQ(a.sd, 0);
    const auto b = ddm::route(d, o, dir, a.t_exit);  // exactly t_exit: the next sub-domain
    EXPECT_EQ(b.sd, 1);
    EXPECT_GT(b.t_exit, a.t_exit);
    // The float just below t_exit is still in sd 0.
    EXPECT_EQ(ddm::route(d, o, dir, std::nextafter(a.t_exit, 0.0f)).sd, 0);
    EXPECT_EQ(ddm::route(d, o, dir, b.t_exit).sd, -1);  // left the scene box
}

TEST(DdmRoute, RayOnAFaceBelongsToTheSideItPointsInto) {
    const Directory d = two_boxes();
    // Starts exactly on the plane x = 1.
    EXPECT_EQ(ddm::route(d, {1, 0.5f, 0.5f}, {1, 0, 0}, 0.0f).sd, 1);
    EXPECT_EQ(ddm::route(d, {1, 0.5f, 0.5f}, {-1, 0, 0}, 0.0f).sd, 0);
}

TEST(DdmRoute, RayAlongAFaceStaysOnAFixedSide) {
    const Directory d = two_boxes();
    // Parallel to the plane x = 1 and inside it: the right side, for its whole length.
    const auto r = ddm::route(d, {1, 0.0f, 0.5f}, {0, 1, 0}, 0.0f);
    EXPECT_EQ(r.sd, 1);
    EXPECT_FLOAT_EQ(r.t_exit, 1.0f);
    EXPECT_EQ(ddm::route(d, {1, 0.0f, 0.5f}, {0, 1, 0}, r.t_exit).sd, -1);
}

TEST(DdmRoute, GrazingRayCrossesOnceAndStartsOutsideClip) {
    const Directory d = two_boxes();
    // Nearly parallel to the face: crosses it once, far along the ray, and never returns.
    const Vec3f o{0.9995f, 0.0f, 0.5f}, dir = normalize(Vec3f{1e-3f, 1, 0});
    auto r = ddm::route(d, o, dir, 0.0f);
    EXPECT_EQ(r.sd, 0);
    int hops = 0;
    float t = 0;
    while (r.sd >= 0) {
        ASSERT_GT(r.t_exit, t);
        t = r.t_exit;
        r = ddm::route(d, o, dir, t);
        ++hops;
    }
    EXPECT_EQ(hops, 2);
    // A ray from outside the scene box is clipped to it first.
    const auto c = ddm::route(d, {-1, 0.5f, 0.5f}, {1, 0, 0}, 0.0f);
    EXPECT_EQ(c.sd, 0);
    EXPECT_FLOAT_EQ(c.t_exit, 2.0f);
    EXPECT_EQ(ddm::route(d, {-1, 0.5f, 0.5f}, {-1, 0, 0}, 0.0f).sd, -1);
}

// ---------------------------------------------------------------- partition

TEST(DdmPartition, EveryTriangleStoredAndBoxesTileTheScene) {
    const scene::Scene s = scene::load_builtin_nave(2);
    for (int K : {1, 3, 8}) {
        const ddm::Partition p = ddm::partition_scene(s, K);
        const Directory& d = p.directory;
        ASSERT_EQ(static_cast<int>(p.sub_models.size()), K);
        std::vector<int> seen(s.stats.triangles, 0);
        uint64_t stored = 0;
        double volume = 0;
        for (int k = 0; k < K; ++k) {
            for (const auto& m : p.sub_models[k]->meshes)
                for (uint32_t g : m.global_prim) ++seen[g];
            stored += p.sub_models[k]->triangle_count();
            const Vec3f e = d.sub_models[k].box.diagonal();
            volume += double(e.x) * e.y * e.z;
        }
        for (int c : seen) ASSERT_GE(c, 1);
        EXPECT_EQ(stored, s.stats.triangles + d.duplicated_triangles());
        const Vec3f e = d.root.diagonal();
        EXPECT_NEAR(volume, double(e.x) * e.y * e.z, 1e-4 * volume);
        if (K > 1) {
            // Balanced by bytes: no sub-model holds more than twice its share.
            for (int k = 0; k < K; ++k)
                EXPECT_LT(p.sub_models[k]->array_bytes(), 2.0 * p.sub_models[0]->array_bytes() * K);
        }
    }
}

TEST(DdmPartition, FilesRoundTripAndBadFilesAreClearErrors) {
    const scene::Scene s = room_scene("path", true);
    ddm::Partition p = ddm::partition_scene(s, 3);
    const fs::path dir = fs::path(test::temp_dir()) / "ddm_part3";
    fs::remove_all(dir);
    ddm::write_partition(p, dir);
    ASSERT_TRUE(ddm::is_partition_dir(dir));
    const Directory d = ddm::read_directory(dir);
    EXPECT_EQ(d.scene_hash, ddm::scene_geometry_hash(s));
    ASSERT_EQ(d.nodes.size(), p.directory.nodes.size());
    for (size_t i = 0; i < d.nodes.size(); ++i) EXPECT_EQ(d.nodes[i].plane, p.directory.nodes[i].plane);
    for (int k = 0; k < 3; ++k) {
        auto m = ddm::read_sub_model(dir, d, k);
        ASSERT_EQ(m->meshes.size(), p.sub_models[k]->meshes.size());
        for (size_t i = 0; i < m->meshes.size(); ++i) {
            EXPECT_EQ(m->meshes[i].positions, p.sub_models[k]->meshes[i].positions);
            EXPECT_EQ(m->meshes[i].indices, p.sub_models[k]->meshes[i].indices);
            EXPECT_EQ(m->meshes[i].global_prim, p.sub_models[k]->meshes[i].global_prim);
        }
    }
    EXPECT_NE(ddm::describe_partition(dir).find("duplicated"), std::string::npos);

    // Truncated.
    const fs::path f1 = dir / d.sub_models[1].file;
    fs::resize_file(f1, fs::file_size(f1) - 10);
    try {
        ddm::read_sub_model(dir, d, 1);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    // From another scene: sub-model 2 replaced by one of a different partition.
    const scene::Scene other = room_scene("path", false);
    ddm::Partition q = ddm::partition_scene(other, 3);
    ddm::write_sub_model(*q.sub_models[2], q.directory, dir / d.sub_models[2].file);
    try {
        ddm::read_sub_model(dir, d, 2);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("another"), std::string::npos) << e.what();
    }
    // A vertex count of four billion in a well-formed file (checksum mended): refused from the
    // payload's size, before anything is allocated (a fuzz finding: it asked for 48 GB).
    {
        const fs::path f0 = dir / d.sub_models[0].file;
        std::string bytes;
        {
            std::ifstream in(f0, std::ios::binary);
            bytes.assign(std::istreambuf_iterator<char>(in), {});
        }
        ddm::BinaryHeader h{};
        ASSERT_GT(bytes.size(), sizeof h + 8);
        const uint32_t huge = 0xFFFFFFF0u;
        std::memcpy(bytes.data() + sizeof h + 4, &huge, 4);  // MeshHeader::vertex_count
        std::memcpy(&h, bytes.data(), sizeof h);
        h.payload_hash = ddm::payload_hash(bytes.data() + sizeof h, bytes.size() - sizeof h);
        std::memcpy(bytes.data(), &h, sizeof h);
        std::ofstream(f0, std::ios::binary) << bytes;
        try {
            ddm::read_sub_model(dir, d, 0);
            FAIL() << "no error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("larger than the payload"), std::string::npos) << e.what();
        }
    }
    // Not a sub-model at all.
    { std::ofstream(dir / d.sub_models[0].file) << "hello"; }
    EXPECT_THROW(ddm::read_sub_model(dir, d, 0), InputError);
}

TEST(DdmPartition, ReplicatedSceneSamplesLightsLikeTheFullScene) {
    scene::Scene full = room_scene("path", true, true);
    const auto cdf = full.area_lights.cdf;
    const auto pick = full.area_lights.pick_pdf;
    const double total = full.area_lights.total_power;
    const scene::Scene rep = ddm::replicated_scene(room_scene("path", true, true));
    ASSERT_EQ(rep.portals.triangles.size(), full.portals.triangles.size());
    EXPECT_GT(rep.portals.triangles.size(), 0u);
    for (size_t i = 0; i < rep.portals.triangles.size(); ++i)
        EXPECT_EQ(rep.portals.triangles[i].area, full.portals.triangles[i].area);
    EXPECT_EQ(rep.portals.total_area, full.portals.total_area);
    EXPECT_EQ(rep.area_lights.cdf, cdf);
    EXPECT_EQ(rep.area_lights.pick_pdf, pick);
    EXPECT_EQ(rep.area_lights.total_power, total);
    EXPECT_LT(rep.meshes[0].triangle_count(), full.meshes[0].triangle_count() + full.meshes[1].triangle_count());
}

// ---------------------------------------------------------------- bit-identical images

TEST(DdmRender, BuiltInNaveIdenticalToOneDomain) {
    scene::Scene s = scene::load_builtin_nave(2);
    s.camera.width = 40;
    s.camera.height = 28;
    s.settings.spp = 2;
    ASSERT_STREQ(s.camera.prepare(), "");
    for (auto integ : {scene::IntegratorKind::Direct, scene::IntegratorKind::Path}) {
        s.settings.integrator = integ;
        const uint64_t ref = reference_checksum(s, 2);
        for (int K : {1, 2, 3, 8})
            for (int T : {1, 2, 3}) {
                const DdmResult r = ddm_render(s, K, T);
                EXPECT_EQ(r.checksum, ref) << scene::to_string(integ) << " K=" << K << " T=" << T;
                EXPECT_EQ(r.counters.created, r.counters.retired);
                EXPECT_EQ(r.counters.stuck, 0u);
                EXPECT_EQ(r.stats.rays, r.stats.camera_rays + r.stats.continuation_rays + r.stats.shadow_rays);
                if (K > 1) {
                    EXPECT_GT(r.counters.handovers, 0u);
                }
            }
    }
}

TEST(DdmRender, GlassAndOpaqueScenesIdenticalAndRaysConserved) {
    // Glazed (shadow rays through thin glass: closest-hit visits) and open (occlusion visits),
    // with an area light (light sampling from the replicated part).
    for (bool glazed : {true, false}) {
        for (const char* integ : {"direct", "path"}) {
            const scene::Scene s = room_scene(integ, glazed, !glazed);
            bool pass_through = false;
            for (const auto& m : s.materials) pass_through |= m.passes_shadow_rays();
            ASSERT_EQ(pass_through, glazed);
            const uint64_t ref = reference_checksum(s, 1);
            for (int K : {2, 3, 8}) {
                const DdmResult r = ddm_render(s, K, 2);
                EXPECT_EQ(r.checksum, ref) << integ << " glazed=" << glazed << " K=" << K;
                // Conservation: every record generated is retired exactly once.
                const uint64_t generated = r.stats.camera_rays + r.stats.continuation_rays + r.stats.shadow_rays;
                EXPECT_EQ(r.counters.created, generated);
                EXPECT_EQ(r.counters.retired, generated);
                EXPECT_EQ(r.stats.extra["ddm"]["live_at_end"].get<uint64_t>(), 0u);
            }
        }
    }
}

TEST(DdmRender, CameraInsideATinySubDomain) {
    const scene::Scene s = room_scene("path", true, false, true);
    ddm::Partition p = ddm::partition_scene(s, 64);
    const auto r = ddm::route(p.directory, s.camera.eye, {0, 0, 1}, 0.0f);
    ASSERT_GE(r.sd, 0);
    const Vec3f e = p.directory.sub_models[r.sd].box.diagonal(), re = p.directory.root.diagonal();
    EXPECT_LT(double(e.x) * e.y * e.z, 5e-3 * double(re.x) * re.y * re.z);  // < 0.5 % of the box
    const DdmResult dr = ddm_render(s, 64, 2);
    EXPECT_EQ(dr.checksum, reference_checksum(s, 2));
    EXPECT_GT(dr.counters.handovers, dr.stats.camera_rays);  // every camera ray leaves the tiny cell
}

TEST(DdmRender, MemoryBudgetOfAQuarterSwapsAndStaysIdentical) {
    scene::Scene s = scene::load_builtin_nave(2);
    s.camera.width = 32;
    s.camera.height = 24;
    s.settings.spp = 2;
    ASSERT_STREQ(s.camera.prepare(), "");
    const uint64_t ref = reference_checksum(s, 2);
    const ddm::Partition p = ddm::partition_scene(s, 8);
    const int64_t quarter = p.directory.total_resident_bytes() / 4;
    ASSERT_GE(quarter, p.directory.largest_resident_bytes());
    const DdmResult r = ddm_render(s, 8, 2, quarter, 512);
    EXPECT_EQ(r.checksum, ref);
    EXPECT_GT(r.counters.loads, 8u);
    EXPECT_GT(r.counters.evictions, 0u);
    EXPECT_GT(r.counters.spilled_records, 0u);
    EXPECT_LE(r.counters.peak_resident_bytes, quarter);
    EXPECT_EQ(r.counters.created, r.counters.retired);
}

TEST(DdmRender, CameraOnASplitPlaneRaysAlongAndGrazingTheFace) {
    // The eye and the point looked at lie in the root's split plane: the image's middle
    // column runs along the face, its neighbours graze it.
    scene::Scene s = room_scene("path", true);
    const ddm::Partition p0 = ddm::partition_scene(s, 2);
    const ddm::KdNode root = p0.directory.nodes[0];
    Vec3f eye = s.camera.eye, at = s.camera.look_at;
    eye[root.axis] = root.plane;
    at[root.axis] = root.plane;
    s.camera.eye = eye;
    s.camera.look_at = at;
    s.camera.width = 25;  // odd: a middle column
    ASSERT_STREQ(s.camera.prepare(), "");
    ASSERT_EQ(ddm::partition_scene(s, 2).directory.nodes[0].plane, root.plane);
    const uint64_t ref = reference_checksum(s, 2);
    for (int K : {2, 3}) EXPECT_EQ(ddm_render(s, K, 2).checksum, ref) << "K=" << K;
}

TEST(DdmRender, RawFilmAccumulatorsSumLikeTheFilm) {
    // The MPI reduction path: partial films summed through their raw int64 accumulators.
    const scene::Scene s = room_scene("path", true);
    render::RenderOptions ro;
    render::RenderStats st;
    auto a = render::render_image(s, ro, st);
    render::Film b(a->width(), a->height(), s.reference_luminance(), spectral::Observer::cie1931(),
                   s.settings.wavelengths, a->spectral_bins(), a->has_halves());
    ASSERT_TRUE(a->has_halves());  // a camera render's film keeps the noise estimate's odd half
    b.add_raw_accumulators(a->raw_accumulators());
    EXPECT_EQ(b.checksum(), a->checksum());
}

TEST(DdmRender, BudgetBelowLargestSubModelIsAnErrorBeforeRendering) {
    const scene::Scene s = room_scene("path", true);
    try {
        ddm_render(s, 2, 1, 1000);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("smaller than the largest sub-model"), std::string::npos) << e.what();
    }
}

// ---------------------------------------------------------------- photon mapping

// photon (with or without final gathering) and sppm settings small enough for tests.
void photon_settings(scene::Scene& s, const std::string& integrator, int fg_rays) {
    ASSERT_TRUE(scene::integrator_from_string(integrator, s.settings.integrator));
    s.settings.photon.photons = 20000;
    s.settings.photon.final_gather_rays = fg_rays;
    s.settings.photon.passes = 3;
    s.settings.spp = integrator == "sppm" ? 3 : 2;
}

// Checks the decomposed renders against one domain; returns the photons the maps were made of.
uint64_t expect_photon_identical(const scene::Scene& s, const std::string& what, std::initializer_list<int> Ks,
                                 std::initializer_list<int> threads, const char* count = "photons_stored_global") {
    render::RenderOptions ro;
    ro.threads = 2;
    render::RenderStats st;
    const uint64_t ref = render::render_image(s, ro, st)->checksum();
    const uint64_t stored = st.extra[count].get<uint64_t>();
    EXPECT_GT(stored, 0u) << what;
    for (int K : Ks)
        for (int T : threads) {
            const DdmResult r = ddm_render(s, K, T);
            EXPECT_EQ(r.checksum, ref) << what << " K=" << K << " T=" << T;
            EXPECT_EQ(r.stats.extra[count].get<uint64_t>(), stored) << what << " K=" << K;
            // Conservation over the photon and camera runs: every record retired once.
            EXPECT_EQ(r.counters.created, r.counters.retired) << what << " K=" << K;
            EXPECT_EQ(r.counters.stuck, 0u);
            EXPECT_EQ(r.stats.extra["ddm"]["live_at_end"].get<int64_t>(), 0);
            if (K > 1) {
                EXPECT_GT(r.counters.handovers, 0u);
                EXPECT_GT(r.stats.extra["ddm"]["photon_ghosts"].get<uint64_t>(), 0u) << what << " K=" << K;
            }
        }
    return stored;
}

TEST(DdmPhoton, PhotonAndSppmIdenticalToOneDomainInAGlazedRoom) {
    // Sun and sky photons aimed at the pane, handed over between sub-domains, stored where they
    // land; the maps of a sub-domain hold its photons and the ghosts of its neighbours'.
    for (const auto& [integ, fg] :
         std::vector<std::pair<std::string, int>>{{"photon", 0}, {"photon", 4}, {"sppm", 0}}) {
        scene::Scene s = room_scene("path", true);
        photon_settings(s, integ, fg);
        expect_photon_identical(s, integ + " fg=" + std::to_string(fg), {2, 3, 8}, {1, 2});
    }
}

TEST(DdmPhoton, SppmIdenticalOnTheNaveAndUnderABudget) {
    scene::Scene s = scene::load_builtin_nave(2);
    s.camera.width = 32;
    s.camera.height = 24;
    ASSERT_STREQ(s.camera.prepare(), "");
    photon_settings(s, "sppm", 0);
    s.settings.photon.passes = 2;
    expect_photon_identical(s, "nave sppm", {3, 8}, {2});
    // A quarter of the scene resident: photon and camera runs both swap.
    ddm::Partition p = ddm::partition_scene(s, 8);
    const int64_t budget = std::max(p.directory.total_resident_bytes() / 4, p.directory.largest_resident_bytes());
    const DdmResult r = ddm_render(s, 8, 2, budget);
    EXPECT_EQ(r.checksum, reference_checksum(s, 2));
    EXPECT_GT(r.counters.loads, 8u);
    EXPECT_EQ(r.counters.created, r.counters.retired);
    // A budget that holds the whole scene (twice: Embree's BVH sizes vary a little from one
    // build to the next): the 4 runs (photons and camera, 2 passes) share what the first
    // loaded, so each sub-model is read once.
    const DdmResult all = ddm_render(s, 8, 2, 2 * p.directory.total_resident_bytes());
    EXPECT_EQ(all.checksum, r.checksum);
    EXPECT_LE(all.counters.loads, 8u);
    EXPECT_EQ(all.counters.evictions, 0u);
}

TEST(DdmPhoton, CausticUnderAGlassSphereIdenticalToOneDomain) {
    // Photons refracted twice by a glass ball (handed over inside it) make a caustic on the
    // floor, read from the caustic map by the photon integrator and the global map by sppm.
    scene::MeshMap mm;
    mm["plane"] = quad_mesh({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, "floor");
    mm["sphere"] = test::sphere_mesh({0, 0, 0.5f}, 0.4f, 24, 12, "glass");
    for (const char* integ : {"photon", "sppm"}) {
        Json j = {
            {"vitrail", 1},
            {"camera",
             {{"eye", {0.3, -1.5, 2}},
              {"look_at", {0, 0, 0.2}},
              {"up", {0, 0, 1}},
              {"fov_deg", 40},
              {"width", 20},
              {"height", 16}}},
            {"render", {{"spp", 2}, {"integrator", integ}, {"max_depth", 10}}},
            {"materials",
             {{"floor", {{"type", "diffuse"}, {"reflectance", 0.8}}},
              {"glass", {{"type", "dielectric"}, {"ior", 1.5}}}}},
            {"meshes", Json::array({{{"file", "plane"}}, {{"file", "sphere"}}})},
            {"lights",
             Json::array(
                 {{{"type", "sun"}, {"direction", {0.2, 0.1, 1}}, {"irradiance", 1.0}, {"angular_diameter_deg", 2}}})}};
        scene::Scene s = test::scene_from(j, mm);
        photon_settings(s, integ, 0);
        s.settings.photon.gather_radius_m = 0.03f;
        expect_photon_identical(s, std::string("caustic ") + integ, {2, 8}, {2},
                                std::string(integ) == "photon" ? "photons_stored_caustic" : "photons_stored_global");
    }
}

}  // namespace
}  // namespace vitrail
