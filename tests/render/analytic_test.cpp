// Analytic checks of the integrators: Lambert under a directional source, a grazing sun
// without self-shadowing, the furnace, path == direct where only direct light exists.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scenes.h"
#include "vitrail/render/renderer.h"

using namespace vitrail;

namespace {

Json plane_under_sun(float sun_elevation_deg, float reflectance, float irradiance, float z, const char* integrator) {
    const float el = degrees_to_radians(sun_elevation_deg);
    Json j;
    j["camera"] = {{"eye", {0, 0, z + 5}}, {"look_at", {0, 0, z}}, {"up", {0, 1, 0}},
                   {"fov_deg", 20},        {"width", 8},           {"height", 8}};
    j["render"] = {{"spp", 2}, {"integrator", integrator}, {"max_depth", 8}};
    j["materials"] = {{"ground", {{"type", "diffuse"}, {"reflectance", reflectance}}}};
    j["meshes"] = Json::array({{{"file", "plane"}}});
    j["lights"] = Json::array({{{"type", "sun"},
                                {"direction", {std::cos(el), 0.0f, std::sin(el)}},
                                {"irradiance", irradiance},
                                {"angular_diameter_deg", 0}}});
    return j;
}

scene::MeshMap plane_mesh(float z) {
    scene::MeshMap m;
    m["plane"] = test::quad_mesh({-100, -100, z}, {200, 0, 0}, {0, 200, 0}, "ground");
    return m;
}

ImageF render_spectral(const scene::Scene& s, int threads = 0, uint64_t* checksum = nullptr) {
    render::RenderOptions o;
    o.threads = threads;
    o.spectral_bins = 1;
    render::RenderStats st;
    auto film = render::render_image(s, o, st);
    if (checksum) *checksum = film->checksum();
    return film->spectral(s.settings.spp);
}

}  // namespace

TEST(Analytic, LambertianPlaneUnderDirectionalSource) {
    // L = rho E cos(theta) / pi at every wavelength (theta: sun zenith angle).
    const float rho = 0.6f, E = 2.0f, elevation = 60.0f;
    auto s = test::scene_from(plane_under_sun(elevation, rho, E, 0, "direct"), plane_mesh(0));
    // A range beyond 360-830 nm has the flat wavelength pdf (docs/color.md §1), with which each
    // sample's one-bin estimate of a flat spectrum is exact (the visible pdf is exact only on average).
    s.settings.wavelengths = {300.0f, 1000.0f};
    const ImageF L = render_spectral(s);
    const double expected = rho * E * std::sin(degrees_to_radians(elevation)) / kPiD;
    for (float v : L.data) EXPECT_NEAR(v, expected, 1e-5 * expected);
}

TEST(Analytic, GrazingSunCastsNoSelfShadow) {
    // Sun 0.5 degrees above a plane far from the origin (large coordinates, few float bits
    // left for the offset): every pixel is lit, none shadowed by its own surface (acne).
    const float rho = 0.5f, E = 1.0f, elevation = 0.5f, z = 1000.25f;
    auto j = plane_under_sun(elevation, rho, E, z, "direct");
    j["camera"]["eye"] = {1000.3f, -2000.7f, z + 5};
    j["camera"]["look_at"] = {1000.3f, -2000.7f, z};
    scene::MeshMap m;
    m["plane"] = test::quad_mesh({900, -2100, z}, {200, 0, 0}, {0, 200, 0}, "ground");
    auto s = test::scene_from(j, m);
    s.settings.wavelengths = {300.0f, 1000.0f};  // flat pdf: exact per sample (as above)
    const ImageF L = render_spectral(s);
    const double expected = rho * E * std::sin(degrees_to_radians(elevation)) / kPiD;
    for (float v : L.data) EXPECT_NEAR(v, expected, 1e-4 * expected);
}

TEST(Analytic, PathEqualsDirectWhereOnlyDirectLightExists) {
    uint64_t a = 0, b = 0;
    const auto sd = test::scene_from(plane_under_sun(35, 0.7f, 1.5f, 0, "direct"), plane_mesh(0));
    const auto sp = test::scene_from(plane_under_sun(35, 0.7f, 1.5f, 0, "path"), plane_mesh(0));
    const ImageF ld = render_spectral(sd, 0, &a), lp = render_spectral(sp, 0, &b);
    EXPECT_EQ(a, b);
    for (size_t i = 0; i < ld.data.size(); ++i) EXPECT_FLOAT_EQ(ld.data[i], lp.data[i]);
}

// Every integrator follows the delta lobes of surfaces that also have others: a floor of a
// smooth varnish over a black body, and a blend of black diffuse and a mirror conductor, under a
// constant sky of radiance 1 seen from straight above, show the sky's reflection, F(0) (times
// the blend's weight), as the path tracer does, and so do photon mapping and sppm (all three were
// black: light sampling cannot see a delta lobe, and photon mapping's gathering rays that escape
// add nothing).
TEST(Analytic, EveryIntegratorFollowsTheDeltaLobesOfMixedSurfaces) {
    const double n = 1.5, eta = 0.2, k = 3.0, w = 0.4;
    const double f_varnish = (n - 1) * (n - 1) / ((n + 1) * (n + 1));
    const double f_mirror = ((eta - 1) * (eta - 1) + k * k) / ((eta + 1) * (eta + 1) + k * k);
    const Json varnish = {{"type", "varnished_diffuse"}, {"reflectance", 0.0}, {"ior", n}};
    const Json blend = {{"type", "blend"},
                        {"a", {{"type", "diffuse"}, {"reflectance", 0.0}}},
                        {"b", {{"type", "conductor"}, {"eta", eta}, {"k", k}}},
                        {"weight", w}};
    for (const auto& [material, expected] : {std::pair{varnish, f_varnish}, std::pair{blend, w * f_mirror}}) {
        double mean[4];
        for (int integ = 0; integ < 4; ++integ) {
            Json j;
            j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                           {"fov_deg", 4},     {"width", 8},          {"height", 8}};
            j["render"] = {{"spp", 256}, {"integrator", integ == 0 ? "direct" : integ == 1 ? "path" : integ == 2 ? "photon" : "sppm"}, {"max_depth", 4}, {"seed", 5}};
            j["materials"] = {{"ground", material}};
            j["meshes"] = Json::array({{{"file", "plane"}}});
            j["lights"] = Json::array({{{"type", "environment"}, {"radiance", 1.0}}});
            auto s = test::scene_from(j, plane_mesh(0));
            s.settings.wavelengths = {300.0f, 1000.0f};  // flat pdf: a flat spectrum exact per sample
            if (integ >= 2) {  // few photons: the black body and the black diffuse store none worth reading
                s.settings.spp = 64;
                s.settings.photon.photons = 2000;
                s.settings.photon.passes = 4;
                s.settings.photon.final_gather_rays = 4;
            }
            mean[integ] = test::channel_mean(render_spectral(s), 0);
        }
        const std::string name = material["type"].get<std::string>();
        // The varnish is exact per sample (over a black body its coat is always chosen); the
        // blend's choice of the mirror, probability w, over 16384 samples (photon, sppm: 4096):
        // 1.9 % (3.8 %) standard error.
        const double tol = name == "blend" ? 0.08 * expected : 0.01 * expected;
        EXPECT_NEAR(mean[0], expected, tol) << name << ", direct";
        EXPECT_NEAR(mean[1], expected, tol) << name << ", path";
        EXPECT_NEAR(mean[2], expected, 2 * tol) << name << ", photon";
        EXPECT_NEAR(mean[3], expected, 2 * tol) << name << ", sppm";
    }
}

TEST(Analytic, FurnaceGivesEmissionOverOneMinusAlbedo) {
    // A closed diffuse room of albedo rho whose walls all emit E: L = E / (1 - rho).
    for (float rho : {0.5f, 0.8f}) {
        Json j;
        j["camera"] = {
            {"eye", {0.5, 0.5, 0.5}}, {"look_at", {0.5, 1.5, 0.3}}, {"fov_deg", 90}, {"width", 16}, {"height", 16}};
        j["render"] = {{"spp", 64}, {"integrator", "path"}, {"max_depth", 1000}, {"seed", 3}};
        j["materials"] = {{"wall", {{"type", "diffuse"}, {"reflectance", rho}, {"emission", 1.0}}}};
        j["meshes"] = Json::array({{{"file", "room"}}});
        scene::MeshMap m;
        m["room"] = test::box_mesh({0, 0, 0}, {1, 1, 1}, true, "wall");
        const auto s = test::scene_from(j, m);
        const ImageF L = render_spectral(s);
        EXPECT_NEAR(test::channel_mean(L, 0), 1.0 / (1.0 - rho), 0.01 / (1.0 - rho)) << "rho " << rho;
    }
}

TEST(Analytic, ImageDoesNotDependOnThreadCount) {
    const auto s = scene::load_builtin_nave(2);
    auto small = [&](int threads) {
        scene::Scene& ms = const_cast<scene::Scene&>(s);
        ms.camera.width = 48;
        ms.camera.height = 27;
        ms.camera.prepare();
        ms.settings.spp = 2;
        uint64_t c = 0;
        render_spectral(s, threads, &c);
        return c;
    };
    const uint64_t one = small(1), two = small(2), four = small(4);
    EXPECT_EQ(one, two);
    EXPECT_EQ(one, four);
    const_cast<scene::Scene&>(s).settings.seed = 99;
    EXPECT_NE(small(2), one) << "another seed must give another image";
}

TEST(Analytic, SkyThroughWindowPortalsIsUnbiased) {
    // A closed room with a glass skylight under a constant sky: the image is the same (within
    // noise) whether the sky is sampled through the pane (portals) or over the whole sphere.
    Json j;
    j["camera"] = {
        {"eye", {0.5, 0.1, 0.5}}, {"look_at", {0.5, 1, 0.2}}, {"fov_deg", 80}, {"width", 16}, {"height", 16}};
    j["render"] = {{"spp", 1024}, {"integrator", "path"}, {"max_depth", 6}, {"seed", 4}};
    j["materials"] = {{"wall", {{"type", "diffuse"}, {"reflectance", 0.6}}},
                      {"pane", {{"type", "thin_glass"}, {"transmittance", 0.9}, {"reflectance", 0.05}}}};
    j["meshes"] = Json::array({{{"file", "room"}}, {{"file", "skylight"}}});
    j["lights"] = Json::array({{{"type", "environment"}, {"radiance", 1.0}}});
    scene::MeshMap m;
    // The room's ceiling has a hole (0.3..0.7)^2 closed by the pane.
    auto room = test::box_mesh({0, 0, 0}, {1, 1, 1}, true, "wall");
    room.indices.erase(room.indices.begin() + 6, room.indices.begin() + 12);  // drop the ceiling quad
    room.material.erase(room.material.begin() + 2, room.material.begin() + 4);
    for (const auto& q : {test::quad_mesh({0, 0, 1}, {0.3f, 0, 0}, {0, 1, 0}, "wall"),
                          test::quad_mesh({0.7f, 0, 1}, {0.3f, 0, 0}, {0, 1, 0}, "wall"),
                          test::quad_mesh({0.3f, 0, 1}, {0.4f, 0, 0}, {0, 0.3f, 0}, "wall"),
                          test::quad_mesh({0.3f, 0.7f, 1}, {0.4f, 0, 0}, {0, 0.3f, 0}, "wall")}) {
        auto inward = q;
        std::swap(inward.indices[1], inward.indices[2]);
        std::swap(inward.indices[4], inward.indices[5]);
        room = test::merge(room, inward);
    }
    m["room"] = room;
    m["skylight"] = test::quad_mesh({0.3f, 0.3f, 1}, {0.4f, 0, 0}, {0, 0.4f, 0}, "pane");
    auto s = test::scene_from(j, m);
    ASSERT_FALSE(s.portals.empty());
    const double with = test::channel_mean(render_spectral(s), 0);
    s.portals = {};
    const double without = test::channel_mean(render_spectral(s), 0);
    EXPECT_GT(with, 0.01);
    // 'with' is stable to 0.1% across seeds, 'without' (a small skylight, found mostly by BSDF
    // samples) to about 0.6%. This test found a 1.9% bias: max_depth cut paths at the pane,
    // removing the BSDF partner of the last vertex's MIS-weighted sky sample.
    EXPECT_NEAR(with / without, 1.0, 0.015);
}
