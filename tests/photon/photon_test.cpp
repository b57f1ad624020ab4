// Photon mapping: emitted power through an opening, photon maps (k nearest, halo regions,
// filters), the sppm radius schedule, and photon / sppm images against the path tracer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "vitrail/core/rng.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/photon/photon_renderer.h"
#include "vitrail/render/photon/photon_tracer.h"
#include "vitrail/render/renderer.h"

namespace vitrail {
namespace {

using geometry::TriangleMesh;
using render::photon::Photon;
using render::photon::PhotonMap;
using test::merge;
using test::quad_mesh;

// A closed 1 m room (inward normals) with an opening [0.3, 0.7]^2 in the ceiling, optionally
// glazed with a thin pane.
TriangleMesh room_with_opening(bool glazed) {
    const Vec3f ex{1, 0, 0}, ey{0, 1, 0}, ez{0, 0, 1};
    const Vec3f o{0, 0, 0};
    TriangleMesh m = quad_mesh(o, ex, ey, "wall");    // floor, +z
    m = merge(m, quad_mesh(o, ez, ex, "wall"));       // y = 0, +y
    m = merge(m, quad_mesh(o + ey, ex, ez, "wall"));  // y = 1, -y
    m = merge(m, quad_mesh(o, ey, ez, "wall"));       // x = 0, +x
    m = merge(m, quad_mesh(o + ex, ez, ey, "wall"));  // x = 1, -x
    // Ceiling frame around the opening, normals down.
    m = merge(m, quad_mesh({0, 0, 1}, {0, 0.3f, 0}, {1, 0, 0}, "wall"));
    m = merge(m, quad_mesh({0, 0.7f, 1}, {0, 0.3f, 0}, {1, 0, 0}, "wall"));
    m = merge(m, quad_mesh({0, 0.3f, 1}, {0, 0.4f, 0}, {0.3f, 0, 0}, "wall"));
    m = merge(m, quad_mesh({0.7f, 0.3f, 1}, {0, 0.4f, 0}, {0.3f, 0, 0}, "wall"));
    if (glazed) m = merge(m, quad_mesh({0.3f, 0.3f, 1}, {0, 0.4f, 0}, {0.4f, 0, 0}, "pane"));
    return m;
}

Vec3f sun_direction() { return normalize(Vec3f{0.3f, 0.2f, 0.9f}); }

Json room_json(const std::string& integrator, double sun_diameter_deg, bool area_light) {
    Json lights = Json::array();
    if (!area_light)
        lights.push_back({{"type", "sun"},
                          {"direction", {sun_direction().x, sun_direction().y, sun_direction().z}},
                          {"irradiance", 1.0},
                          {"angular_diameter_deg", sun_diameter_deg}});
    Json meshes = Json::array({{{"file", "room"}}});
    if (area_light) meshes.push_back({{"file", "lamp"}});
    Json j = {{"vitrail", 1},
              {"camera",
               {{"eye", {0.85, 0.15, 0.6}},
                {"look_at", {0.2, 0.8, 0.3}},
                {"up", {0, 0, 1}},
                {"fov_deg", 70},
                {"width", 24},
                {"height", 24}}},
              {"render", {{"spp", 16}, {"integrator", integrator}, {"max_depth", 40}}},
              {"materials",
               {{"wall", {{"type", "diffuse"}, {"reflectance", 0.5}}},
                {"pane", {{"type", "thin_glass"}, {"transmittance", 0.9}, {"reflectance", 0.05}}},
                {"lamp", {{"type", "diffuse"}, {"reflectance", 0.0}, {"emission", 5.0}}}}},
              {"meshes", meshes}};
    if (!lights.empty()) j["lights"] = lights;
    return j;
}

scene::Scene room_scene(const std::string& integrator, bool glazed, double sun_diameter_deg = 0.0,
                        bool area_light = false) {
    scene::MeshMap mm;
    mm["room"] = room_with_opening(glazed || area_light);
    // A lamp under the ceiling, facing down.
    mm["lamp"] = quad_mesh({0.35f, 0.35f, 0.95f}, {0, 0.3f, 0}, {0.3f, 0, 0}, "lamp");
    return test::scene_from(room_json(integrator, sun_diameter_deg, area_light), mm);
}

// Sum over emitted photons of the power at the hero wavelength of those whose line crosses
// the opening (from above).
double power_through_opening(const scene::Scene& s, uint64_t n) {
    render::photon::PhotonEmitter em(s);
    const auto begin = em.shares(n);
    double sum = 0;
    for (uint64_t i = 0; i < n; ++i) {
        const auto e = em.emit(0, i, begin);
        if (!e.valid || e.required_prim == render::photon::kNotThroughGlass || e.ray.dir.z >= 0) continue;
        const float t = (1.0f - e.ray.org.z) / e.ray.dir.z;
        const Vec3f p = e.ray.org + e.ray.dir * t;
        if (p.x >= 0.3f && p.x <= 0.7f && p.y >= 0.3f && p.y <= 0.7f)
            sum += e.power[0] / render::photon::kWavelengthGroups;  // every group carries the whole flux
    }
    return sum;
}

TEST(PhotonEmission, SunPowerThroughGlazedOpeningIsEAcosTheta) {
    const double expected = 1.0 * 0.16 * sun_direction().z;  // E A cos(theta)
    const scene::Scene s = room_scene("photon", true);
    render::photon::PhotonEmitter em(s);
    EXPECT_TRUE(em.aims_at_glass());
    EXPECT_NEAR(em.glass_area_m2(), 0.16, 1e-6);
    EXPECT_NEAR(power_through_opening(s, 64000) / expected, 1.0, 1e-3);
    // A sun disk (here 2 degrees wide) spreads the directions: still E A cos(theta).
    EXPECT_NEAR(power_through_opening(room_scene("photon", true, 2.0), 64000) / expected, 1.0, 0.01);
}

TEST(PhotonEmission, SunPowerThroughOpenWindowIsEAcosTheta) {
    // No pane: photons leave a disk across the scene's bounding sphere; a few percent of
    // them cross the opening.
    const double expected = 1.0 * 0.16 * sun_direction().z;
    const scene::Scene s = room_scene("photon", false);
    render::photon::PhotonEmitter em(s);
    EXPECT_FALSE(em.aims_at_glass());
    EXPECT_NEAR(power_through_opening(s, 1600000) / expected, 1.0, 0.01);
}

TEST(PhotonEmission, SharesSumToTotalAndTracingIsDeterministic) {
    const scene::Scene s = room_scene("photon", true);
    render::photon::PhotonEmitter em(s);
    EXPECT_EQ(em.shares(1000).back(), 1000u);
    render::photon::PhotonTraceOptions to;
    to.photons = 20000;
    to.max_depth = 20;
    auto a = render::photon::trace_photons(s, em, to);
    auto b = render::photon::trace_photons(s, em, to);
    ASSERT_GT(a.global.size(), 1000u);
    EXPECT_EQ(a.global.size(), b.global.size());
    // The maps are the same whatever order threads appended the photons in.
    PhotonMap ma(std::move(a.global), 0.1f), mb(std::move(b.global), 0.1f);
    ASSERT_EQ(ma.size(), mb.size());
    EXPECT_EQ(0, std::memcmp(ma.photons().data(), mb.photons().data(), ma.size() * sizeof(Photon)));
}

// A photon arriving along -n onto a surface of normal n.
Photon make_photon(Vec3f p, uint64_t key, float power = 1.0f, Vec3f n = {0, 0, 1}) {
    Photon ph{};
    ph.p[0] = p.x;
    ph.p[1] = p.y;
    ph.p[2] = p.z;
    for (float& x : ph.power) x = power;
    ph.key = key;
    ph.wi_oct = render::photon::encode_direction(n);
    ph.n_oct = render::photon::encode_normal(n);
    ph.flags = render::photon::kPhotonIndirect;
    return ph;
}

TEST(PhotonMap, FixedRadiusAndKnnWithKeyTieBreak) {
    std::vector<Photon> v;
    // Four photons at the same distance 0.1 from the origin, keys 40, 10, 30, 20; one at 0.05.
    v.push_back(make_photon({0.1f, 0, 0}, 40));
    v.push_back(make_photon({-0.1f, 0, 0}, 10));
    v.push_back(make_photon({0, 0.1f, 0}, 30));
    v.push_back(make_photon({0, -0.1f, 0}, 20));
    v.push_back(make_photon({0.05f, 0, 0}, 50));
    v.push_back(make_photon({0.5f, 0, 0}, 60));
    PhotonMap m(v, 0.2f);
    std::vector<const Photon*> out;
    float r2 = 0;
    m.query({{0, 0, 0}, 0.2f, 0}, out, r2);
    ASSERT_EQ(out.size(), 5u);
    EXPECT_FLOAT_EQ(r2, 0.04f);
    for (size_t i = 1; i < out.size(); ++i) EXPECT_LT(out[i - 1]->key, out[i]->key);  // summed in key order
    m.query({{0, 0, 0}, 0.2f, 3}, out, r2);
    ASSERT_EQ(out.size(), 3u);
    // The nearest (key 50), then the two smallest keys among the equidistant ones.
    EXPECT_EQ(out[0]->key, 10u);
    EXPECT_EQ(out[1]->key, 20u);
    EXPECT_EQ(out[2]->key, 50u);
    EXPECT_NEAR(r2, 0.01f, 1e-6f);
}

TEST(PhotonMap, RegionWithHaloAnswersLikeTheWholeMap) {
    std::vector<Photon> v;
    uint64_t key = 0;
    for (int i = 0; i < 20000; ++i) {
        const uint64_t h = mix64(i);
        v.push_back(make_photon({to_unit_float(h), to_unit_float(mix64(h)), to_unit_float(mix64(h + 1))}, key++,
                                to_unit_float(mix64(h + 2))));
    }
    const float r = 0.05f;
    PhotonMap whole(v, r);
    Bounds3f box;
    box.extend(Vec3f{0, 0, 0});
    box.extend(Vec3f{0.5f, 1, 1});
    PhotonMap part = whole.region(box, r);
    EXPECT_LT(part.size(), whole.size());
    std::vector<const Photon*> a, b;
    float ra = 0, rb = 0;
    for (int i = 0; i < 200; ++i) {
        const Vec3f q{0.5f * to_unit_float(mix64(1000 + i)), to_unit_float(mix64(2000 + i)),
                      to_unit_float(mix64(3000 + i))};
        for (int k : {0, 8}) {
            whole.query({q, r, k}, a, ra);
            part.query({q, r, k}, b, rb);
            ASSERT_EQ(a.size(), b.size());
            EXPECT_EQ(ra, rb);
            for (size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j]->key, b[j]->key);
        }
    }
}

TEST(PhotonMap, KnnMapWithFineCellsFindsWhatTheWholeRadiusSearchFinds) {
    // Photons on two planes 1 m apart, some equidistant pairs (ties broken by key), and a few
    // isolated ones; queries with a 20 m cap (as Virtuelium's scenes set it) on a map whose cells
    // were refined for k-nearest queries, against a map with one cell per cap radius.
    std::vector<Photon> v;
    uint64_t key = 0;
    for (int i = 0; i < 30000; ++i) {
        const uint64_t h = mix64(i);
        const float x = 4 * to_unit_float(h), y = 4 * to_unit_float(mix64(h));
        v.push_back(make_photon({x, y, (i % 2) ? 1.0f : 0.0f}, key++));
        if (i % 1000 == 0) v.push_back(make_photon({-x, y, 0}, key++));  // mirrored: ties about x = 0
    }
    for (int i = 0; i < 5; ++i) v.push_back(make_photon({30.0f + i, 0, 0}, key++));
    const float cap = 20.0f;
    const PhotonMap coarse(v, cap), fine(v, cap, 16);
    EXPECT_LT(fine.cell_size(), cap / 8);
    std::vector<const Photon*> a, b;
    float ra = 0, rb = 0;
    for (int i = 0; i < 300; ++i) {
        const Vec3f q{10 * to_unit_float(mix64(5000 + i)) - 3, 5 * to_unit_float(mix64(6000 + i)),
                      1.5f * to_unit_float(mix64(7000 + i))};
        for (int k : {1, 16, 50}) {
            coarse.query({q, cap, k}, a, ra);
            fine.query({q, cap, k}, b, rb);
            ASSERT_EQ(a.size(), b.size());
            EXPECT_EQ(ra, rb);
            for (size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j]->key, b[j]->key);
        }
    }
    // A fixed radius of many fine cells (more cells than photons: read by a scan of the map).
    for (int i = 0; i < 5; ++i) {
        const Vec3f q{4 * to_unit_float(mix64(8000 + i)), 4 * to_unit_float(mix64(9000 + i)), 0.5f};
        coarse.query({q, 6.0f, 0}, a, ra);
        fine.query({q, 6.0f, 0}, b, rb);
        ASSERT_EQ(a.size(), b.size());
        EXPECT_GT(a.size(), 1000u);
        for (size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j]->key, b[j]->key);
    }
    // Near the isolated photons fewer than k lie within the cap: all of them, radius the cap.
    fine.query({{32, 0, 0}, 2.5f, 16}, b, rb);
    EXPECT_EQ(b.size(), 5u);
    EXPECT_EQ(rb, 2.5f * 2.5f);
}

TEST(PhotonMap, FiltersIntegrateToOneAndDirectionsRoundTrip) {
    using render::photon::Filter;
    for (Filter f : {Filter::Uniform, Filter::Cone, Filter::Epanechnikov}) {
        // ∫ K 2π ρ dρ over the disk of radius 1.
        double sum = 0;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            const double rho = (i + 0.5) / n;
            sum += render::photon::filter_weight(f, float(rho * rho), 1.0f) * 2 * kPiD * rho / n;
        }
        EXPECT_NEAR(sum, 1.0, 1e-3);
    }
    for (Vec3f d : {Vec3f{0, 0, 1}, Vec3f{0, 0, -1}, normalize(Vec3f{1, -2, 3}), normalize(Vec3f{-1, 2, -0.5f})}) {
        const Vec3f e = render::photon::decode_direction(render::photon::encode_direction(d));
        EXPECT_GT(dot(d, e), 0.99999f);
    }
}

TEST(PhotonMap, NormalTestKeepsTheFacesOfAThinWallApart) {
    // A wall 2 cm thick (faces x = 0, normal -x, and x = 0.02, normal +x) meeting a floor
    // (z = 0, +z): a query on the inner face reads only photons whose normal is on its side.
    std::vector<Photon> v;
    uint64_t key = 0;
    for (int i = 0; i < 3000; ++i) {
        const float a = to_unit_float(mix64(i)), b = to_unit_float(mix64(i + 77777));
        v.push_back(make_photon({0, a, b}, key++, 1.0f, {-1, 0, 0}));
        v.push_back(make_photon({0.02f, a, b}, key++, 1.0f, {1, 0, 0}));
        v.push_back(make_photon({-a, b, 0}, key++, 1.0f, {0, 0, 1}));
    }
    const PhotonMap m(v, 0.1f);
    std::vector<const Photon*> out;
    float r2 = 0;
    render::photon::PhotonQuery q{{0, 0.5f, 0.5f}, 0.1f, 0};
    m.query(q, out, r2);
    size_t inner = 0;
    for (const Photon* ph : out) inner += ph->p[0] == 0.0f;
    EXPECT_GT(inner, 20u);
    EXPECT_GT(out.size(), inner + 20);  // without the test: both faces
    q.n = {-1, 0, 0};
    q.min_cos = 0.0f;
    m.query(q, out, r2);
    EXPECT_EQ(out.size(), inner);
    for (const Photon* ph : out) EXPECT_EQ(ph->p[0], 0.0f);
    // At the foot of the wall the floor (perpendicular) is not read either, with k nearest too.
    q.p = {-0.001f, 0.5f, 0.001f};
    q.knn = 30;
    m.query(q, out, r2);
    ASSERT_EQ(out.size(), 30u);
    for (const Photon* ph : out) EXPECT_EQ(ph->p[0], 0.0f);
    // Normals round trip within about a degree (8 bits per coordinate, codes 0 ... 254).
    for (int i = 0; i < 1000; ++i) {
        const Vec3f d = normalize(Vec3f{to_unit_float(mix64(3 * i)) - 0.5f, to_unit_float(mix64(3 * i + 1)) - 0.5f,
                                        to_unit_float(mix64(3 * i + 2)) - 0.5f});
        EXPECT_GT(dot(d, render::photon::decode_normal(render::photon::encode_normal(d))), 0.9997f);
    }
}

// Photons on a 1 m square floor (+z) and on its two faces of a thin wall above it (x = 0.5),
// powers varying with the position; one wavelength group in four.
std::vector<Photon> floor_and_wall_photons(int n) {
    std::vector<Photon> v;
    uint64_t key = 0;
    for (int i = 0; i < n; ++i) {
        const float a = to_unit_float(mix64(i)), b = to_unit_float(mix64(i + 99991));
        Photon f = make_photon({a, b, 0}, key++, 1.0f + a, {0, 0, 1});
        Photon w = make_photon({0.5f, a, b}, key++, 2.0f, {(i / 4) % 2 ? 1.0f : -1.0f, 0, 0});
        f.group = w.group = static_cast<uint8_t>(i % 4);
        v.push_back(f);
        v.push_back(w);
    }
    return v;
}

TEST(PhotonMap, PrecomputedIrradianceIsTheEstimateAtEveryFourthPhoton) {
    // Christensen 1999: E at a photon = sum of the selected photons' power x kernel, with the
    // normal test against the photon's own normal; records at a quarter of the photons.
    using render::photon::Filter;
    const std::vector<Photon> v = floor_and_wall_photons(40000);
    const float r = 0.05f;
    for (int k : {0, 20}) {
        PhotonMap m(v, r, k);
        render::photon::PhotonQuery q{{0, 0, 0}, r, k};
        q.min_cos = 0.0f;
        m.precompute_irradiance(q, Filter::Epanechnikov, 4);
        ASSERT_NE(m.irradiance(), nullptr);
        const PhotonMap& irr = *m.irradiance();
        EXPECT_NEAR(double(irr.size()) / v.size(), 0.25, 0.01) << k;
        EXPECT_GT(m.memory_bytes(), irr.memory_bytes());
        // Floor records away from the edges and the wall: E(x) = (1 + x) x 10000 per group (10000
        // photons of power 1 + x on 1 m^2; the kernel's bias is second order, E being linear in
        // x). Wall records read their own face only: 5000 photons of power 2 per group.
        double floor_sum = 0, floor_expect = 0, wall_sum = 0;
        int walls = 0;
        for (const Photon& rec : irr.photons()) {
            const Vec3f n = render::photon::decode_normal(rec.n_oct);
            const bool inside = rec.p[1] > 0.1f && rec.p[1] < 0.9f;
            if (n.z > 0.99f && inside && rec.p[0] > 0.1f && rec.p[0] < 0.4f) {
                floor_sum += rec.power[0];
                floor_expect += (1.0 + rec.p[0]) * 10000.0;
            }
            if (std::fabs(n.x) > 0.99f && inside && rec.p[2] > 0.1f && rec.p[2] < 0.9f) {
                wall_sum += rec.power[0];
                ++walls;
            }
        }
        EXPECT_NEAR(floor_sum / floor_expect, 1.0, 0.03) << k;
        ASSERT_GT(walls, 1000);
        EXPECT_NEAR(wall_sum / walls / 10000.0, 1.0, 0.03) << k;  // both faces: 2
        // A region whose halo is twice the radius holds, within one radius of its box, the
        // same records bit for bit (what a sub-domain's final gather reads, docs/ddm.md).
        Bounds3f box;
        box.extend(Vec3f{0, 0, -0.1f});
        box.extend(Vec3f{0.45f, 1, 1});
        PhotonMap part = PhotonMap(v, r, k).region(box, 2 * r);
        part.precompute_irradiance(q, Filter::Epanechnikov, 4);
        std::map<uint64_t, const Photon*> whole;
        for (const Photon& rec : irr.photons()) whole[rec.key] = &rec;
        size_t compared = 0;
        for (const Photon& rec : part.irradiance()->photons()) {
            const Vec3f p = rec.position();
            const Vec3f d = vmax(vmax(box.lo - p, p - box.hi), Vec3f{0, 0, 0});
            if (dot(d, d) > r * r) continue;
            ASSERT_TRUE(whole.count(rec.key));
            EXPECT_EQ(0, std::memcmp(rec.power, whole[rec.key]->power, sizeof rec.power));
            ++compared;
        }
        EXPECT_GT(compared, 1000u);
    }
}

TEST(Sppm, RadiusScheduleAndNoiseEstimate) {
    // r_2^2 = r_1^2 (1 + a)/2, r_3^2 = r_2^2 (2 + a)/3 (Knaus & Zwicker 2011, eq. 15).
    EXPECT_DOUBLE_EQ(render::photon::sppm_radius(1.0, 0.5, 0), 1.0);
    EXPECT_NEAR(render::photon::sppm_radius(1.0, 0.5, 1), std::sqrt(0.75), 1e-12);
    EXPECT_NEAR(render::photon::sppm_radius(1.0, 0.5, 2), std::sqrt(0.75 * 2.5 / 3), 1e-12);
    // Two pixels, passes {1, 3} and {2, 2}: variances 2 and 0, means 2 and 2.
    const std::vector<double> s1{4, 4}, s2{10, 8};
    EXPECT_NEAR(render::photon::relative_standard_error(s1, s2, 2), std::sqrt((2.0 / 2 + 0) / 2) / 2, 1e-12);
    EXPECT_TRUE(std::isnan(render::photon::relative_standard_error(s1, s2, 1)));
}

struct Rendered {
    ImageF xyz;
    uint64_t checksum = 0;
    render::RenderStats stats;
};

Rendered render_room(const scene::Scene& s, int threads = 0) {
    render::RenderOptions ro;
    ro.threads = threads;
    Rendered r;
    auto film = render::render_image(s, ro, r.stats);
    r.xyz = film->xyz(s.settings.spp);
    r.checksum = film->checksum();
    return r;
}

double mean_y(const ImageF& img) { return test::channel_mean(img, 1); }

// RMSE of the luminance over 4 x 4 pixel blocks (block means: the reference's own noise
// matters less than per pixel).
double rmse_y(const ImageF& a, const ImageF& b) {
    double s = 0;
    int n = 0;
    for (int by = 0; by + 4 <= a.height; by += 4)
        for (int bx = 0; bx + 4 <= a.width; bx += 4) {
            double d = 0;
            for (int y = by; y < by + 4; ++y)
                for (int x = bx; x < bx + 4; ++x) d += a.pixel(x, y)[1] - b.pixel(x, y)[1];
            s += (d / 16) * (d / 16);
            ++n;
        }
    return std::sqrt(s / n);
}

const ImageF& path_reference_lamp() {
    static const ImageF ref = [] {
        scene::Scene s = room_scene("path", true, 0.0, true);
        s.settings.spp = 512;
        return render_room(s).xyz;
    }();
    return ref;
}

TEST(PhotonIntegrator, DiffuseRoomUnderALampMatchesPathTracer) {
    const ImageF& ref = path_reference_lamp();
    scene::Scene s = room_scene("photon", true, 0.0, true);
    s.settings.photon.photons = 5000;
    const Rendered lo = render_room(s);
    s.settings.photon.photons = 200000;
    const Rendered hi = render_room(s);
    std::printf("photon/path mean %.5f rmse %.4g -> %.4g\n", mean_y(hi.xyz) / mean_y(ref), rmse_y(lo.xyz, ref),
                rmse_y(hi.xyz, ref));
    EXPECT_NEAR(mean_y(hi.xyz) / mean_y(ref), 1.0, 0.01);
    EXPECT_LT(rmse_y(hi.xyz, ref), rmse_y(lo.xyz, ref));
    EXPECT_EQ(hi.stats.extra["photons_shot"].get<uint64_t>(), 200000u);
    EXPECT_GT(hi.stats.extra["photons_stored_global"].get<uint64_t>(), 200000u);
}

TEST(SppmIntegrator, DiffuseRoomUnderALampMatchesPathTracer) {
    const ImageF& ref = path_reference_lamp();
    scene::Scene s = room_scene("sppm", true, 0.0, true);
    s.settings.photon.photons = 30000;
    s.settings.photon.passes = 2;
    const Rendered lo = render_room(s);
    s.settings.photon.passes = 32;
    const Rendered hi = render_room(s);
    std::printf("sppm/path mean %.5f rmse %.4g -> %.4g\n", mean_y(hi.xyz) / mean_y(ref), rmse_y(lo.xyz, ref),
                rmse_y(hi.xyz, ref));
    EXPECT_NEAR(mean_y(hi.xyz) / mean_y(ref), 1.0, 0.01);
    EXPECT_LT(rmse_y(hi.xyz, ref), rmse_y(lo.xyz, ref));
    EXPECT_EQ(hi.stats.extra["passes"].get<int>(), 32);
}

TEST(PhotonIntegrators, SunThroughAPaneMatchesPathTracer) {
    // Direct sun through the pane is ray traced (shadow rays cross thin glass); the photons
    // that only passed the pane are not stored, so nothing is counted twice.
    scene::Scene p = room_scene("path", true);
    p.settings.spp = 512;
    const ImageF ref = render_room(p).xyz;
    scene::Scene s = room_scene("photon", true);
    s.settings.photon.photons = 200000;
    const double m_photon = mean_y(render_room(s).xyz) / mean_y(ref);
    scene::Scene q = room_scene("sppm", true);
    q.settings.photon.photons = 30000;
    q.settings.photon.passes = 32;
    const double m_sppm = mean_y(render_room(q).xyz) / mean_y(ref);
    std::printf("sun: photon/path %.5f sppm/path %.5f\n", m_photon, m_sppm);
    // Over seeds 0-3: photon/path 0.995-1.002, sppm/path 0.989-0.996 (random pixel positions:
    // 0.991-1.000), the path tracer against itself 0.5 %: sppm is about 0.7 % dark here (issue
    // 13, "Agreement"). Counting the pane-only photons as well would double the direct light.
    EXPECT_NEAR(m_photon, 1.0, 0.01);
    EXPECT_NEAR(m_sppm, 1.0, 0.015);
}

TEST(PhotonIntegrators, SunThroughAPaneAtAShortMaxDepthMatchesPathTracer) {
    // max_depth counts scattering vertices; the pane a photon is aimed through is not one (the
    // shadow rays of next-event estimation cross it free). At max_depth 3 the paths with a third
    // diffuse bounce carry a good part of the light (checked against max_depth 2 below): a photon
    // method that counted the pane would lose them (sppm was 8 % dark on the built-in nave).
    auto render_at = [](const std::string& integ, int max_depth) {
        scene::Scene s = room_scene(integ, true);
        s.settings.max_depth = max_depth;
        s.settings.spp = 512;
        s.settings.photon.photons = integ == "sppm" ? 30000 : 200000;
        s.settings.photon.passes = 32;
        return mean_y(render_room(s).xyz);
    };
    const double path3 = render_at("path", 3), path2 = render_at("path", 2);
    const double m_photon = render_at("photon", 3) / path3, m_sppm = render_at("sppm", 3) / path3;
    std::printf("max_depth 3: path2/path3 %.4f photon/path %.5f sppm/path %.5f\n", path2 / path3, m_photon, m_sppm);
    EXPECT_LT(path2 / path3, 0.95);  // the third bounce is more than 5 % of the image
    // The tolerances of the max_depth 40 test above at the same photon counts (sppm about 0.7 %
    // dark there).
    EXPECT_NEAR(m_photon, 1.0, 0.01);
    EXPECT_NEAR(m_sppm, 1.0, 0.015);
}

TEST(PhotonIntegrators, SunReflectedIntoThePaneByAnOutsideWallMatchesPathTracer) {
    // A sunlit wall on the roof beside the glazed opening, facing it: part of the light enters
    // only after a bounce outside. Pane-aimed photons never land on that wall; the photons of
    // the lines whose first surface is not a pane do (docs/photon-mapping.md, "Agreement").
    auto make = [](const std::string& integ, bool wall_on_roof) {
        scene::MeshMap mm;
        mm["room"] = room_with_opening(true);
        if (wall_on_roof) mm["room"] = merge(mm["room"], quad_mesh({0.2f, 0.25f, 1}, {0, 0, 0.5f}, {0.6f, 0, 0}, "wall"));
        scene::Scene s = test::scene_from(room_json(integ, 0.0, false), mm);
        s.settings.spp = 512;
        s.settings.photon.photons = integ == "sppm" ? 30000 : 200000;
        s.settings.photon.passes = 32;
        return mean_y(render_room(s).xyz);
    };
    // (Final gathering, `photon`, does not emit those lines: docs/photon-mapping.md.)
    const double path = make("path", true);
    const double gain = path / make("path", false) - 1;
    const double m_sppm = make("sppm", true) / path;
    std::printf("outside wall: +%.3f of path; sppm/path %.5f\n", gain, m_sppm);
    EXPECT_GT(gain, 0.02);  // the class matters (about 3 %)
    // 1.5 %: the outside lines are a third of the photons and few of them enter.
    EXPECT_NEAR(m_sppm, 1.0, 0.015);
}

TEST(PhotonIntegrators, SkyThroughAPaneMatchesPathTracer) {
    // A constant environment instead of the sun: photons enter through the pane (cosine
    // directions on the pane), direct sky light is next-event estimated through it.
    auto make = [](const std::string& integ) {
        scene::MeshMap mm;
        mm["room"] = room_with_opening(true);
        Json j = room_json(integ, 0.0, false);
        j["lights"] = Json::array({{{"type", "environment"}, {"radiance", 1.0}}});
        return test::scene_from(j, mm);
    };
    scene::Scene p = make("path");
    p.settings.spp = 512;
    const ImageF ref = render_room(p).xyz;
    scene::Scene s = make("photon");
    s.settings.photon.photons = 200000;
    const double m_photon = mean_y(render_room(s).xyz) / mean_y(ref);
    scene::Scene q = make("sppm");
    q.settings.photon.photons = 30000;
    q.settings.photon.passes = 32;
    const double m_sppm = mean_y(render_room(q).xyz) / mean_y(ref);
    std::printf("sky: photon/path %.5f sppm/path %.5f\n", m_photon, m_sppm);
    EXPECT_NEAR(m_photon, 1.0, 0.01);
    EXPECT_NEAR(m_sppm, 1.0, 0.01);
}

TEST(PhotonIntegrators, SameImageForAnyThreadCount) {
    for (const char* integ : {"photon", "sppm"}) {
        scene::Scene s = room_scene(integ, true);
        s.settings.photon.photons = 20000;
        s.settings.photon.passes = 3;
        s.settings.photon.knn = std::string(integ) == "photon" ? 20 : 0;
        s.settings.spp = 4;
        EXPECT_EQ(render_room(s, 1).checksum, render_room(s, 2).checksum) << integ;
        EXPECT_EQ(render_room(s, 1).checksum, render_room(s, 3).checksum) << integ;
    }
}

TEST(PhotonIntegrators, IntermediateImagesEveryKPasses) {
    scene::Scene s = room_scene("sppm", true);
    s.settings.photon.photons = 5000;
    s.settings.photon.passes = 6;
    s.settings.photon.write_every = 2;
    render::RenderOptions ro;
    std::vector<int> seen;
    ro.on_intermediate = [&](const render::Film& f, int pass) {
        seen.push_back(pass);
        EXPECT_GT(mean_y(f.xyz(s.settings.spp)), 0.0);
    };
    render::RenderStats st;
    render::render_image(s, ro, st);
    EXPECT_EQ(seen, (std::vector<int>{2, 4}));
}

TEST(PhotonIntegrators, NoiseTargetStopsEarly) {
    scene::Scene s = room_scene("sppm", true);
    s.settings.photon.photons = 5000;
    s.settings.photon.noise_target = 0.5;  // loose: reached after the minimum of 4 passes
    const Rendered r = render_room(s);
    EXPECT_EQ(r.stats.extra["passes"].get<int>(), 4);
    EXPECT_LE(r.stats.extra["noise_estimate"].get<double>(), 0.5);
}

TEST(PhotonIntegrators, BadSettingsAreInputErrors) {
    scene::Scene s = room_scene("photon", true);
    s.settings.photon.photons = 0;
    EXPECT_THROW(render_room(s), InputError);
    s.settings.photon.photons = 10;
    s.settings.photon.gather_radius_m = -1;
    EXPECT_THROW(render_room(s), InputError);
}

TEST(PhotonEmission, GlassSphereFocusesTheFluxItIntercepts) {
    // Photons through a clear glass sphere (no absorption) reach the floor with the flux the
    // sphere intercepts, E pi r^2, less what Fresnel reflection sends away (a few percent):
    // refraction must not scale photon power by eta^2 (photons carry flux, not radiance).
    scene::MeshMap mm;
    mm["plane"] = quad_mesh({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, "floor");
    mm["sphere"] = test::sphere_mesh({0, 0, 0.5f}, 0.4f, 64, 32, "glass");
    Json j = {
        {"vitrail", 1},
        {"camera", {{"eye", {0, -3, 1}}, {"look_at", {0, 0, 0}}, {"width", 8}, {"height", 8}}},
        {"render", {{"max_depth", 30}}},
        {"materials",
         {{"floor", {{"type", "diffuse"}, {"reflectance", 0.0}}}, {"glass", {{"type", "dielectric"}, {"ior", 1.5}}}}},
        {"meshes", Json::array({{{"file", "plane"}}, {{"file", "sphere"}}})},
        {"lights",
         Json::array({{{"type", "sun"}, {"direction", {0, 0, 1}}, {"irradiance", 1.0}, {"angular_diameter_deg", 0}}})}};
    const scene::Scene s = test::scene_from(j, mm);
    render::photon::PhotonEmitter em(s);
    render::photon::PhotonTraceOptions to;
    to.photons = 400000;
    to.max_depth = 30;
    to.global_flags = 0xff;
    const auto r = render::photon::trace_photons(s, em, to);
    double caustic = 0, direct = 0;
    for (const Photon& ph : r.global) (ph.flags & render::photon::kPhotonCaustic ? caustic : direct) += ph.power[0];
    caustic /= render::photon::kWavelengthGroups;
    direct /= render::photon::kWavelengthGroups;
    const double intercepted = kPiD * 0.4 * 0.4;  // E = 1
    EXPECT_GT(caustic / intercepted, 0.85);
    EXPECT_LT(caustic / intercepted, 1.0);
    EXPECT_NEAR(direct, 16.0 - intercepted, 0.02 * 16);
}

TEST(SppmIntegrator, CausticUnderAGlassSphereMatchesPathReference) {
    scene::MeshMap mm;
    mm["plane"] = quad_mesh({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, "floor");
    mm["sphere"] = test::sphere_mesh({0, 0, 0.5f}, 0.4f, 48, 24, "glass");
    auto make = [&](const std::string& integ) {
        Json j = {
            {"vitrail", 1},
            {"camera",
             {{"eye", {0, -0.01, 3}},
              {"look_at", {0, 0, 0}},
              {"up", {0, 1, 0}},
              {"fov_deg", 20},
              {"width", 16},
              {"height", 16}}},
            {"render", {{"spp", 16}, {"integrator", integ}, {"max_depth", 12}}},
            {"materials",
             {{"floor", {{"type", "diffuse"}, {"reflectance", 0.8}}},
              {"glass", {{"type", "dielectric"}, {"ior", 1.5}}}}},
            {"meshes", Json::array({{{"file", "plane"}}, {{"file", "sphere"}}})},
            {"lights",
             Json::array(
                 {{{"type", "sun"}, {"direction", {0, 0, 1}}, {"irradiance", 1.0}, {"angular_diameter_deg", 8}}})}};
        return test::scene_from(j, mm);
    };
    scene::Scene path = make("path");
    path.settings.spp = 2048;
    const ImageF ref = render_room(path).xyz;
    scene::Scene s = make("sppm");
    // The camera looks through the ball lens at its focal spot, which it magnifies: a gather
    // radius larger than the spot blurs it away (0.34 of the reference with the automatic
    // radius, about 0.18 m here). A 1 cm start, as a user would set for a sharp caustic.
    s.settings.photon.photons = 200000;
    s.settings.photon.gather_radius_m = 0.01f;
    s.settings.photon.passes = 64;
    const ImageF img = render_room(s).xyz;
    EXPECT_NEAR(mean_y(img) / mean_y(ref), 1.0, 0.03);
}

// A white floor under a glass slab, seen through it and lit by a uniform sky, almost all of it
// through the slab; path tracer and sppm at `max_depth`.
struct SlabUnderSky {
    Json glass;
    int max_depth = 8;
    scene::Scene make(const std::string& integrator) const {
        scene::MeshMap mm;
        mm["plane"] = quad_mesh({-3, -3, 0}, {6, 0, 0}, {0, 6, 0}, "floor");
        mm["slab"] = test::box_mesh({-2.5f, -2.5f, 0.5f}, {2.5f, 2.5f, 0.7f}, false, "glass");
        Json j = {{"vitrail", 1},
                  {"camera",
                   {{"eye", {0, -0.01, 2}},
                    {"look_at", {0, 0, 0}},
                    {"up", {0, 1, 0}},
                    {"fov_deg", 30},
                    {"width", 12},
                    {"height", 12}}},
                  {"render", {{"spp", 512}, {"integrator", integrator}, {"max_depth", max_depth}}},
                  {"materials", {{"floor", {{"type", "diffuse"}, {"reflectance", 0.8}}}, {"glass", glass}}},
                  {"meshes", Json::array({{{"file", "plane"}}, {{"file", "slab"}}})},
                  {"lights", Json::array({{{"type", "environment"}, {"radiance", 1.0}}})}};
        scene::Scene s = test::scene_from(j, mm);
        s.settings.photon.photons = 100000;
        s.settings.photon.gather_radius_m = 0.1f;
        s.settings.photon.passes = 32;
        return s;
    }
};

TEST(SppmIntegrator, LightThroughDispersiveGlassKeepsItsColour) {
    // BK7 is dispersive: at each refraction only the hero wavelength goes on. Which wavelength
    // is the hero must vary: with it always in the first quarter of the range the floor came
    // out blue. Brightness and chromaticity of sppm match the path tracer.
    // A sky and not the sun: under a 10-degree sun the path tracer finds this floor's light
    // only when a BSDF sample through the slab hits the disk (0.7 % of them), and its 1024-spp
    // reference scattered by +-12 % over seeds, which read as "sppm 11-19 % too bright"
    // (docs/photon-mapping.md, "Agreement").
    const SlabUnderSky slab{{{"type", "dielectric"}, {"material", "glass/BK7"}}};
    const ImageF ref = render_room(slab.make("path")).xyz;
    const ImageF img = render_room(slab.make("sppm")).xyz;
    const double yr = mean_y(ref), y = mean_y(img);
    ASSERT_GT(yr, 0.0);
    // Measured over seeds 0-3: 1.085, 1.027, 0.971, 0.996 (with random pixel positions: 1.06,
    // 1.03, 1.01, 1.04; a non-dispersive glass of the same index: 1.03, 1.00, 1.04, 1.00). The
    // spread is sppm's (sppm against itself over seeds: 0.93-1.10; 128 passes do not narrow it:
    // rare dispersive paths). With the hero always in the first quarter: Y 0.1 of the
    // reference and z/y 30 times too high; with both hero-only weights of 4 kept (camera and
    // photon): 4x too bright.
    EXPECT_NEAR(y / yr, 1.0, 0.12);
    const double xr = test::channel_mean(ref, 0) / yr, zr = test::channel_mean(ref, 2) / yr;
    EXPECT_NEAR(test::channel_mean(img, 0) / y / xr, 1.0, 0.1);
    EXPECT_NEAR(test::channel_mean(img, 2) / y / zr, 1.0, 0.1);
}

TEST(SppmIntegrator, MaxDepthBoundsTheWholePathBehindGlass) {
    // The camera reaches the floor at its 3rd vertex (slab top, slab bottom, floor); at
    // max_depth 6 the path tracer has the light through the slab (floor, slab bottom, slab top:
    // vertices 3-5) but not the floor's interreflection with the slab (vertices 3-7). sppm must
    // count the same paths: a photon's vertex m at the camera's vertex c makes a path of
    // c + m - 1 vertices. Counting photons of up to max_depth vertices, sppm was 8 % brighter
    // here (and 5 % brighter at max_depth 8 behind the BK7 slab above).
    const SlabUnderSky slab{{{"type", "dielectric"}, {"ior", 1.5}}, 6};
    const double yr = mean_y(render_room(slab.make("path")).xyz);
    const double y = mean_y(render_room(slab.make("sppm")).xyz);
    ASSERT_GT(yr, 0.0);
    EXPECT_NEAR(y / yr, 1.0, 0.05);  // measured 1.031; without the rule 1.081
}

TEST(PhotonIntegrator, MaxDepthBoundsTheGatherBehindGlass) {
    // Camera vertex c = 3 on the floor under the slab; a gather ray reflected by the slab's
    // underside back to the floor ends at vertex 5, where only photons of max_depth - 4 vertices
    // may count (the camera depth is carried in the gather ray's branch).
    const SlabUnderSky slab{{{"type", "dielectric"}, {"ior", 1.5}}, 6};
    const double yr = mean_y(render_room(slab.make("path")).xyz);
    scene::Scene s = slab.make("photon");
    s.settings.spp = 64;
    const double y = mean_y(render_room(s).xyz);
    ASSERT_GT(yr, 0.0);
    std::printf("slab: photon/path %.4f\n", y / yr);
    EXPECT_NEAR(y / yr, 1.0, 0.05);
}

}  // namespace
}  // namespace vitrail
