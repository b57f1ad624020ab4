// End to end: a mesh's "alpha" cut-out (docs/scene-format.md, "Alpha cut-outs"). A screen under
// the sun whose mask is half black (stripes of 1 m every 2 m) lights exactly half of the floor
// below it, and the image is bit for bit the image of a screen made of those stripes as
// geometry; the same for any thread count. The decomposition refuses a cut-out (one line, exit
// 2), and bad alpha entries are one line naming the field, exit 2, no image left behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/paths.h"
#include "vitrail/core/image.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string dir() { return test::test_case_dir("alpha_cli"); }

// Writes the floor (z = 0), the screen (z = 1, 100 m square, u = x / 2) with its 2 x 1 mask
// (texel 0 black: absent; texel 1 white: present, so the screen is there where x mod 2 is in
// [1, 2)), and the same stripes as geometry.
void write_files() {
    std::ofstream(dir() + "/floor.obj") << "v -50 -50 0\nv 50 -50 0\nv 50 50 0\nv -50 50 0\n"
                                           "f 1 2 3\nf 1 3 4\n";
    std::ofstream(dir() + "/screen.obj") << "v -50 -50 1\nv 50 -50 1\nv 50 50 1\nv -50 50 1\n"
                                            "vt -25 -25\nvt 25 -25\nvt 25 25\nvt -25 25\n"
                                            "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
    std::ofstream(dir() + "/screen_nouv.obj") << "v -50 -50 1\nv 50 -50 1\nv 50 50 1\nv -50 50 1\nf 1 2 3\nf 1 3 4\n";
    std::ofstream strips(dir() + "/strips.obj");
    int v = 1;
    for (int k = -25; k < 25; ++k) {
        const int x0 = 2 * k + 1, x1 = 2 * k + 2;
        strips << "v " << x0 << " -50 1\nv " << x1 << " -50 1\nv " << x1 << " 50 1\nv " << x0 << " 50 1\n";
        strips << "f " << v << " " << v + 1 << " " << v + 2 << "\nf " << v << " " << v + 2 << " " << v + 3 << "\n";
        v += 4;
    }
    ImageF mask(2, 1, 3);
    mask.data = {0, 0, 0, 1, 1, 1};
    io::write_png8(dir() + "/half.png", mask);
}

// The floor seen from z = 0.5 looking down (orthographic, 4 m x 4 m, 16 x 16 pixels of 0.25 m),
// under a sun at the zenith; the screen as `screen` with mesh entry `screen_entry`.
std::string scene_file(const std::string& name, const json& screen_entry,
                       const json& screen_material = {{"type", "diffuse"}, {"reflectance", 0.5}}) {
    write_files();
    json j;
    j["camera"] = {{"type", "orthographic"}, {"eye", {0, 0, 0.5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                   {"view_height_m", 4},     {"width", 16},        {"height", 16}};
    j["render"] = {{"spp", 4}, {"integrator", "direct"}};
    j["materials"] = {{"floor", {{"type", "diffuse"}, {"reflectance", 0.5}}}, {"screen", screen_material}};
    j["meshes"] = json::array({{{"file", "floor.obj"}, {"material", "floor"}}, screen_entry});
    j["lights"] =
        json::array({{{"type", "sun"}, {"direction", {0, 0, 1}}, {"irradiance", 1}, {"angular_diameter_deg", 0}}});
    const std::string p = dir() + "/" + name;
    std::ofstream(p) << j.dump(2);
    return p;
}

const json kCutOut = {{"file", "screen.obj"}, {"material", "screen"}, {"alpha", {{"file", "half.png"}}}};

}  // namespace

TEST(AlphaCli, HalfBlackMaskLetsHalfTheSunThroughAsTheStripsWould) {
    const std::string cut = dir() + "/cut.exr", strips = dir() + "/strips.exr";
    auto r = test::run_vitrail("render " + scene_file("cut.json", kCutOut) + " --luminance-map " + cut + " -o " +
                               dir() + "/cut.png -q --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_vitrail("render " + scene_file("strips.json", {{"file", "strips.obj"}, {"material", "screen"}}) +
                          " --luminance-map " + strips + " -o " + dir() + "/strips.png -q --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF y = io::read_exr(cut);
    // Exactly half of the pixels (0.25 m each, the stripes' edges on pixel edges) see the sun.
    int lit = 0, dark = 0;
    for (size_t i = 0; i < static_cast<size_t>(y.width) * y.height; ++i) {
        const float v = y.data[i * y.channels];
        if (v == 0.0f)
            ++dark;
        else if (v > 0.0f)
            ++lit;
    }
    EXPECT_EQ(lit, 128);
    EXPECT_EQ(dark, 128);
    // Lit where x mod 2 is in [0, 1): the columns of x in [0, 1) (pixels 8-11) are lit, [1, 2) dark.
    EXPECT_GT(y.data[(8 * y.width + 9) * y.channels], 0.0f);
    EXPECT_EQ(y.data[(8 * y.width + 13) * y.channels], 0.0f);
    // The cut-out is the geometry of its stripes: the same image, bit for bit.
    EXPECT_EQ(test::slurp(cut), test::slurp(strips));
    // Whatever the threads.
    const std::string one = dir() + "/cut1.exr";
    r = test::run_vitrail("render " + scene_file("cut.json", kCutOut) + " --luminance-map " + one + " -o " + dir() +
                          "/cut1.png -q --threads 1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(test::slurp(one), test::slurp(cut));
}

TEST(AlphaCli, DecompositionRefusesACutOutInOneLine) {
    const std::string out = dir() + "/ddm.png";
    const auto r = test::run_vitrail("render " + scene_file("ddm.json", kCutOut) + " -o " + out + " -q --domains 3");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("alpha cut-outs are not supported with domain decomposition"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("screen.obj"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(AlphaCli, BadAlphaEntriesAreOneLineExit2) {
    std::ofstream(dir() + "/garbage.png") << "not a png";
    struct Case {
        json entry, material;
        const char* needle;
    };
    const json diffuse = {{"type", "diffuse"}, {"reflectance", 0.5}};
    const std::vector<Case> cases = {
        {{{"file", "screen.obj"}, {"material", "screen"}, {"alpha", {{"file", "missing.png"}}}},
         diffuse,
         "missing.png"},
        {{{"file", "screen.obj"}, {"material", "screen"}, {"alpha", {{"file", "garbage.png"}}}},
         diffuse,
         "garbage.png"},
        {{{"file", "screen.obj"}, {"material", "screen"}, {"alpha", {{"file", "half.png"}, {"threshold", 1.5}}}},
         diffuse,
         "/alpha/threshold"},
        {{{"file", "screen.obj"}, {"material", "screen"}, {"alpha", {{"file", "half.png"}, {"threshold", 0}}}},
         diffuse,
         "/alpha/threshold"},
        {{{"file", "screen.obj"}, {"material", "screen"}, {"alpha", {{"file", "half.png"}, {"treshold", 0.5}}}},
         diffuse,
         "treshold"},
        {{{"file", "screen_nouv.obj"}, {"material", "screen"}, {"alpha", {{"file", "half.png"}}}},
         diffuse,
         "needs the mesh's texture coordinates"},
        {kCutOut, {{"type", "diffuse"}, {"emission", 1.0}}, "alpha cut-outs on emitters"},
        {kCutOut, {{"type", "thin_glass"}}, "is a pane"},
    };
    for (const auto& c : cases) {
        const std::string out = dir() + "/bad.png";
        const auto r =
            test::run_vitrail("render " + scene_file("bad.json", c.entry, c.material) + " -o " + out + " -q");
        EXPECT_EQ(r.exit_code, 2) << c.entry.dump() << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out)) << out;
    }
}
