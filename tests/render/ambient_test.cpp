// The direct integrator's ambient term (docs/scene-format.md, "Ambient term"): a non-physical
// E_a f_r(ω_o, n) at every non-specular camera vertex, Virtuelium's SimpleRenderer ambient.
#include <gtest/gtest.h>

#include <cmath>

#include "flat_pdf_render.h"
#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "vitrail/render/renderer.h"

using namespace vitrail;

namespace {

// A diffuse plane z = 0 seen from above, a sun at 60 degrees of irradiance sun_E, the ambient
// irradiance ambient_E (negative: no "ambient" key).
Json plane(float rho, float sun_E, float ambient_E, const char* integrator = "direct") {
    Json j;
    j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                   {"fov_deg", 20},    {"width", 8},           {"height", 8}};
    j["render"] = {{"spp", 2}, {"integrator", integrator}, {"max_depth", 8}};
    if (ambient_E >= 0) j["render"]["ambient"] = {{"irradiance", ambient_E}};
    j["materials"] = {{"ground", {{"type", "diffuse"}, {"reflectance", rho}}}};
    j["meshes"] = Json::array({{{"file", "plane"}}});
    const float el = degrees_to_radians(60.0f);
    j["lights"] = Json::array({{{"type", "sun"},
                                {"direction", {std::cos(el), 0.0f, std::sin(el)}},
                                {"irradiance", sun_E},
                                {"angular_diameter_deg", 0}}});
    return j;
}

scene::MeshMap plane_mesh() {
    scene::MeshMap m;
    m["plane"] = test::quad_mesh({-100, -100, 0}, {200, 0, 0}, {0, 200, 0}, "ground");
    return m;
}

ImageF render_bands(const Json& j, int bins, uint64_t* checksum = nullptr) {
    return test::render_flat_pdf(test::scene_from(j, plane_mesh()), bins, checksum);
}

}  // namespace

TEST(Ambient, DiffusePlaneUnderAmbientOnlyIsRhoEOverPi) {
    // L = E_a f_r(ω_o, n) = rho E_a / pi, in every band (no other light: the sun is dark).
    for (const auto& [rho, Ea] : {std::pair{0.6f, 2.0f}, std::pair{0.25f, 0.05f}}) {
        const ImageF L = render_bands(plane(rho, 0.0f, Ea), 4);
        ASSERT_EQ(L.channels, 4);
        const double expected = rho * Ea / kPiD;
        for (float v : L.data) EXPECT_NEAR(v, expected, 1e-5 * expected) << rho << " " << Ea;
    }
}

TEST(Ambient, AddsToTheDirectLight) {
    // L = rho (E_sun cos θ_sun + E_a) / pi.
    const float rho = 0.5f, Es = 3.0f, Ea = 0.4f;
    const ImageF L = render_bands(plane(rho, Es, Ea), 2);
    const double expected = rho * (Es * std::sin(degrees_to_radians(60.0f)) + Ea) / kPiD;
    for (float v : L.data) EXPECT_NEAR(v, expected, 1e-5 * expected);
}

TEST(Ambient, ZeroAmbientIsNoAmbientBitForBit) {
    uint64_t a = 0, b = 0;
    render_bands(plane(0.5f, 3.0f, -1.0f), 2, &a);
    render_bands(plane(0.5f, 3.0f, 0.0f), 2, &b);
    EXPECT_EQ(a, b);
}

TEST(Ambient, OnlyTheDirectIntegratorTakesIt) {
    try {
        test::scene_from(plane(0.5f, 1.0f, 0.2f, "path"), plane_mesh());
        FAIL() << "an ambient term with the path integrator was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("ambient"), std::string::npos) << e.what();
    }
}
