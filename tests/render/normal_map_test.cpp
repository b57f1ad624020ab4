// Normal maps (scene/normal_map.h, docs/scene-format.md, "Normal maps"): a flat quad whose map
// tilts the shading normal by θ, lit by a sun, has the Lambertian radiance of the tilted normal;
// the identity map is no map, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "flat_pdf_render.h"
#include "support/paths.h"
#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "vitrail/io/image_io.h"
#include "vitrail/render/renderer.h"

using namespace vitrail;
namespace fs = std::filesystem;

namespace {

// A 2 x 2 EXR normal map of one normal n (texel (n + 1) / 2).
std::string constant_map(const std::string& name, Vec3f n) {
    ImageF img(2, 2, 3);
    for (size_t i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) img.data[3 * i + c] = (n[c] + 1.0f) * 0.5f;
    const fs::path p = fs::path(test::temp_dir()) / ("normal_map_" + name + ".exr");
    io::write_exr(p.string(), img);
    return p.string();
}

// A diffuse quad z = 0 with uvs (u along +x, v along +y) seen from above, a sun of elevation
// 60 degrees in the +x direction.
Json quad_scene(const Json& normal_map) {
    const float el = degrees_to_radians(60.0f);
    Json j;
    j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                   {"fov_deg", 20},    {"width", 8},           {"height", 8}};
    j["render"] = {{"spp", 2}, {"integrator", "direct"}, {"max_depth", 8}};
    j["materials"] = {{"ground", {{"type", "diffuse"}, {"reflectance", 0.5}}}};
    Json mesh = {{"file", "quad"}};
    if (!normal_map.is_null()) mesh["normal_map"] = normal_map;
    j["meshes"] = Json::array({mesh});
    j["lights"] = Json::array({{{"type", "sun"},
                                {"direction", {std::cos(el), 0.0f, std::sin(el)}},
                                {"irradiance", 2.0},
                                {"angular_diameter_deg", 0}}});
    return j;
}

scene::MeshMap quad_mesh() {
    scene::MeshMap m;
    auto q = test::quad_mesh({-100, -100, 0}, {200, 0, 0}, {0, 200, 0}, "ground");
    q.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    m["quad"] = q;
    return m;
}

ImageF render_quad(const Json& j, uint64_t* checksum = nullptr) {
    return test::render_flat_pdf(test::scene_from(j, quad_mesh()), 1, checksum);
}

}  // namespace

TEST(NormalMap, TiltedNormalGivesLambertOfTheTiltedAngle) {
    // The sun is 30 degrees from the zenith toward +x. A normal tilted by θ toward +x (tangent
    // space: x along dp/du = +x) sees it at 30 - θ: L = rho E cos(30 - θ) / pi. Toward -x: 30 + θ.
    const double rho = 0.5, E = 2.0;
    for (const float theta : {10.0f, 25.0f, -20.0f}) {
        const float t = degrees_to_radians(theta);
        for (const char* space : {"tangent", "object"}) {
            const Json nm = {
                {"file", constant_map(fmt::format("tilt{}_{}", theta, space), {std::sin(t), 0, std::cos(t)})},
                {"space", space}};
            const ImageF L = render_quad(quad_scene(nm));
            const double expected = rho * E * std::cos(degrees_to_radians(30.0 - theta)) / kPiD;
            for (float v : L.data) EXPECT_NEAR(v, expected, 2e-5 * expected) << theta << " " << space;
        }
    }
    // Tilted along y (tangent y along dp/dv = +y): the sun (in the x-z plane) is at the angle
    // acos(cos 30 cos θ).
    const float t = degrees_to_radians(40.0f);
    const ImageF L = render_quad(quad_scene({{"file", constant_map("tilty", {0, std::sin(t), std::cos(t)})}}));
    const double expected = rho * E * std::cos(degrees_to_radians(30.0)) * std::cos(t) / kPiD;
    for (float v : L.data) EXPECT_NEAR(v, expected, 2e-5 * expected);
}

TEST(NormalMap, IdentityMapIsNoMapBitForBit) {
    uint64_t a = 0, b = 0;
    render_quad(quad_scene(nullptr), &a);
    render_quad(quad_scene({{"file", constant_map("identity", {0, 0, 1})}}), &b);
    EXPECT_EQ(a, b);
    // A tilted map changes the image (the checksum sees the difference).
    uint64_t c = 0;
    render_quad(quad_scene({{"file", constant_map("tilt", {0.3f, 0, 0.95f})}}), &c);
    EXPECT_NE(a, c);
}

TEST(NormalMap, BadMapsAreInputErrors) {
    auto error = [](const Json& nm) -> std::string {
        try {
            test::scene_from(quad_scene(nm), quad_mesh());
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(error({{"file", "no_such_map.png"}}).find("no_such_map.png"), std::string::npos);
    EXPECT_NE(error({{"file", constant_map("sp", {0, 0, 1})}, {"space", "world"}}).find("space"), std::string::npos);
    // A texel (0.5, 0.5, 0.5) is the zero vector: no direction.
    EXPECT_NE(error({{"file", constant_map("zero", {0, 0, 0})}}).find("no direction"), std::string::npos);
}
