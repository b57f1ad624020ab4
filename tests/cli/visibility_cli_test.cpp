// End to end: a material's "visibility" (docs/scene-format.md, "visibility"). A camera_only
// emitter is seen by the camera (and in a mirror) but lights nothing and casts no shadow: every
// pixel off its footprint is the image without it (but for the film's rounding), and every pixel
// on it is the emission a visible emitter shows, bit for bit. A hidden_from_camera emitter
// lights the scene as a visible one does, bit for bit, and the camera sees through it. The same
// images with 3 sub-domains.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/core/image.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string dir() { return test::scratch("visibility_cli"); }

// The lamp: a 0.6 m square at height h, facing down.
std::string fmt_lamp(float h) {
    std::string s;
    for (const auto& [x, y] : {std::pair{-0.3, -0.3}, {0.3, -0.3}, {0.3, 0.3}, {-0.3, 0.3}})
        s += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(h) + "\n";
    return s + "f 1 3 2\nf 1 4 3\n";  // facing down (-z)
}

// A 4 m x 4 m floor at z = 0 under a sun, seen from 3 m above, and the lamp of material `lamp`
// at height h (none if null).
std::string scene_file(const std::string& name, const json& lamp, float h, const json& floor,
                       const json& environment = json()) {
    std::ofstream(dir() + "/floor.obj") << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3\nf 1 3 4\n";
    std::ofstream(dir() + "/lamp_" + name + ".obj") << fmt_lamp(h);
    json j;
    j["camera"] = {{"eye", {0, 0, 3}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                   {"fov_deg", 60},    {"width", 32},          {"height", 32}};
    j["render"] = {{"spp", 8}, {"integrator", "path"}, {"seed", 3}, {"max_depth", 4}};
    j["materials"] = {{"floor", floor}};
    j["meshes"] = json::array({{{"file", "floor.obj"}, {"material", "floor"}}});
    if (!lamp.is_null()) {
        j["materials"]["lamp"] = lamp;
        j["meshes"].push_back({{"file", "lamp_" + name + ".obj"}, {"material", "lamp"}});
    }
    j["lights"] = json::array({{{"type", "sun"}, {"direction", {0.3, 0.2, 1}}, {"irradiance", 3}}});
    if (!environment.is_null()) j["lights"].push_back(environment);
    const std::string path = dir() + "/" + name + ".json";
    std::ofstream(path) << j.dump(2);
    return path;
}

ImageF render(const std::string& scene, const std::string& extra = "") {
    const std::string out = dir() + "/" + fs::path(scene).stem().string() + std::to_string(extra.size()) + ".exr";
    const auto r = test::run_vitrail("render " + scene + " -q --threads 2 " + extra + " -o " + out);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return io::read_exr(out);
}

const json kDiffuse = {{"type", "diffuse"}, {"reflectance", 0.5}};
const json kMirror = {{"type", "conductor"}, {"eta", 0.2}, {"k", 3.5}};
const json kGlow = {{"type", "diffuse"}, {"reflectance", 0}, {"emission", 5}, {"two_sided", true}};

json with_visibility(json m, const char* v) {
    m["visibility"] = v;
    return m;
}

// Pixel (x, y) with 32 x 32 pixels over +-tan(30 deg) at the lamp's distance d from the eye:
// the square of half-size 0.3 m covers [16 - w, 16 + w), w = 16 * 0.3 / (d tan 30).
bool inside(int x, int y, float w) {
    return std::fabs(x + 0.5f - 16) + 0.5f < w && std::fabs(y + 0.5f - 16) + 0.5f < w;
}
bool outside(int x, int y, float w) {
    return std::fabs(x + 0.5f - 16) - 0.5f > w || std::fabs(y + 0.5f - 16) - 0.5f > w;
}
float half_width(float d) { return 16.0f * 0.3f / (d * std::tan(30.0f * static_cast<float>(M_PI) / 180.0f)); }

bool same_pixel(const ImageF& a, const ImageF& b, int x, int y) {
    for (int c = 0; c < a.channels; ++c)
        if (a.pixel(x, y)[c] != b.pixel(x, y)[c]) return false;
    return true;
}
// Equal but for the film's fixed-point rounding, whose quantum follows the brightest emitter
// (render/film.h): a scene with one more emitter rounds a few deposits differently.
bool same_but_rounding(const ImageF& a, const ImageF& b, int x, int y) {
    for (int c = 0; c < a.channels; ++c) {
        const float p = a.pixel(x, y)[c], q = b.pixel(x, y)[c];
        if (!(std::fabs(p - q) <= 1e-6f * std::max(std::fabs(p), std::fabs(q)) + 1e-9f)) return false;
    }
    return true;
}

}  // namespace

TEST(VisibilityCli, CameraOnlyEmitterIsSeenButLightsNothingAndCastsNoShadow) {
    const ImageF none = render(scene_file("none", json(), 1, kDiffuse));
    const ImageF seen = render(scene_file("seen", with_visibility(kGlow, "camera_only"), 1, kDiffuse));
    const ImageF lit = render(scene_file("lit", kGlow, 1, kDiffuse));  // the same square, a light
    const float w = half_width(2.0f);
    int in = 0, out = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            if (outside(x, y, w)) {
                EXPECT_TRUE(same_but_rounding(seen, none, x, y)) << x << "," << y << ": lit or shadowed by it";
                ++out;
            } else if (inside(x, y, w)) {
                EXPECT_TRUE(same_pixel(seen, lit, x, y)) << x << "," << y << ": not its emission";
                EXPECT_GT(seen.pixel(x, y)[1], 2 * none.pixel(x, y)[1]) << x << "," << y;
                ++in;
            }
        }
    EXPECT_GT(in, 16);
    EXPECT_GT(out, 700);
    // The visible light does light the floor (the test would pass vacuously otherwise).
    EXPECT_FALSE(same_pixel(lit, none, 2, 2));
    // 3 sub-domains, and a partition folder read out of core: the same image.
    const std::string scene = scene_file("seen", with_visibility(kGlow, "camera_only"), 1, kDiffuse);
    const ImageF seen3 = render(scene, "--domains 3");
    const std::string part = dir() + "/seen_part";
    fs::remove_all(part);
    const auto r = test::run_vitrail("partition " + scene + " --domains 3 -o " + part + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF seen_ooc = render(part, "--memory-budget 1");
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            EXPECT_TRUE(same_pixel(seen, seen3, x, y)) << x << "," << y;
            EXPECT_TRUE(same_pixel(seen, seen_ooc, x, y)) << x << "," << y;
        }
}

TEST(VisibilityCli, CameraOnlyEmitterIsSeenInAMirror) {
    // The square 1 m above the eye, emitting both ways: the camera looks down at a mirror floor
    // and sees it there (a specular chain from the camera), at 3 + 4 = 7 m.
    const ImageF none = render(scene_file("mirror_none", json(), 4, kMirror));
    const ImageF seen = render(scene_file("mirror_seen", with_visibility(kGlow, "camera_only"), 4, kMirror));
    const float w = half_width(7.0f);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            if (inside(x, y, w)) EXPECT_GT(seen.pixel(x, y)[1], none.pixel(x, y)[1] + 1.0f) << x << "," << y;
            if (outside(x, y, w)) EXPECT_TRUE(same_but_rounding(seen, none, x, y)) << x << "," << y;
        }
}

TEST(VisibilityCli, HiddenEmitterLightsTheSceneAndTheCameraSeesThroughIt) {
    const ImageF none = render(scene_file("h_none", json(), 1, kDiffuse));
    const ImageF shown = render(scene_file("h_shown", kGlow, 1, kDiffuse));
    const ImageF hidden = render(scene_file("h_hidden", with_visibility(kGlow, "hidden_from_camera"), 1, kDiffuse));
    const float w = half_width(2.0f);
    int in = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            if (outside(x, y, w)) EXPECT_TRUE(same_pixel(hidden, shown, x, y)) << x << "," << y;
            if (inside(x, y, w)) {
                // The floor under it (lit by it, and partly in its shadow from the sun: to every
                // ray but the camera's it is there), far darker than the emitter itself.
                EXPECT_LT(hidden.pixel(x, y)[1], 0.5f * shown.pixel(x, y)[1]) << x << "," << y;
                ++in;
            }
        }
    EXPECT_GT(in, 16);
    EXPECT_FALSE(same_pixel(shown, none, 2, 2));  // it lights the floor
    const ImageF hidden3 =
        render(scene_file("h_hidden", with_visibility(kGlow, "hidden_from_camera"), 1, kDiffuse), "--domains 3");
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) EXPECT_TRUE(same_pixel(hidden, hidden3, x, y)) << x << "," << y;
}

TEST(VisibilityCli, UnknownVisibilityIsOneLineExit2) {
    const std::string scene = scene_file("bad", with_visibility(kGlow, "camera"), 1, kDiffuse);
    const std::string out = dir() + "/bad.png";
    fs::remove(out);
    const auto r = test::run_vitrail("render " + scene + " -q -o " + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("visibility"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("camera_only"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(VisibilityCli, CameraOnlyEnvironmentIsABackdropThatLightsNothing) {
    const json env = {{"type", "environment"}, {"radiance", 0.2}, {"visibility", "camera_only"}};
    json lighting = env;
    lighting.erase("visibility");
    const ImageF none = render(scene_file("e_none", json(), 1, kDiffuse));
    const ImageF backdrop = render(scene_file("e_backdrop", json(), 1, kDiffuse, env));
    const ImageF lit = render(scene_file("e_lit", json(), 1, kDiffuse, lighting));
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) EXPECT_TRUE(same_but_rounding(backdrop, none, x, y)) << x << "," << y;
    EXPECT_GT(lit.pixel(16, 16)[1], none.pixel(16, 16)[1] * 1.01f);  // the same environment lights the floor
    // Over a mirror floor the camera sees it: every pixel (no sun in the view) shows the
    // conductor's reflectance times 0.2 W m^-2 sr^-1 nm^-1, as with the lighting environment.
    const ImageF m_none = render(scene_file("em_none", json(), 1, kMirror));
    const ImageF m_backdrop = render(scene_file("em_backdrop", json(), 1, kMirror, env));
    const ImageF m_lit = render(scene_file("em_lit", json(), 1, kMirror, lighting));
    EXPECT_GT(m_backdrop.pixel(3, 3)[1], m_none.pixel(3, 3)[1] + 1.0f);
    EXPECT_NEAR(m_backdrop.pixel(3, 3)[1], m_lit.pixel(3, 3)[1], 1e-4f * m_lit.pixel(3, 3)[1]);
    const std::string bad = scene_file("e_bad", json(), 1, kDiffuse,
                                       {{"type", "environment"}, {"radiance", 0.2}, {"visibility", "hidden_from_camera"}});
    const auto r = test::run_vitrail("render " + bad + " -q -o " + dir() + "/e_bad.png");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("visibility"), std::string::npos) << r.err;
}
