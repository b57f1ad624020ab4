// End to end: a mesh's "normal_map" (docs/scene-format.md, "Normal maps") renders, and a bad
// map file is one line naming it, exit 2, no image left behind.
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

std::string dir() { return test::test_case_dir("normal_map_cli"); }

// A floor with uvs under a sun; its normal map named map_file.
std::string scene_file(const std::string& name, const std::string& map_file) {
    std::ofstream(dir() + "/floor.obj") << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                           "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n";
    json j;
    j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                   {"fov_deg", 30},    {"width", 16},          {"height", 16}};
    j["render"] = {{"spp", 1}, {"integrator", "direct"}};
    j["materials"] = {{"floor", {{"type", "diffuse"}, {"reflectance", 0.5}}}};
    j["meshes"] = json::array({{{"file", "floor.obj"}, {"material", "floor"}, {"normal_map", {{"file", map_file}}}}});
    j["lights"] = json::array({{{"type", "sun"}, {"direction", {0.5, 0, 0.866}}, {"irradiance", 1}}});
    const std::string p = dir() + "/" + name;
    std::ofstream(p) << j.dump(2);
    return p;
}

}  // namespace

TEST(NormalMapCli, RendersWithAMap) {
    ImageF img(4, 4, 3);
    for (size_t i = 0; i < 16; ++i) img.data[3 * i] = 0.6f, img.data[3 * i + 1] = 0.5f, img.data[3 * i + 2] = 0.98f;
    io::write_png8(dir() + "/bumps.png", img);
    const std::string out = dir() + "/ok.png";
    const auto r = test::run_vitrail("render " + scene_file("ok.json", "bumps.png") + " -o " + out + " -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(out));
}

TEST(NormalMapCli, BadMapFileIsOneLineExit2) {
    std::ofstream(dir() + "/garbage.png") << "not a png";
    for (const char* map : {"missing.png", "garbage.png", "floor.obj"}) {
        const std::string out = dir() + "/bad_" + std::string(map) + ".png";
        const auto r = test::run_vitrail("render " + scene_file("bad.json", map) + " -o " + out + " -q");
        EXPECT_EQ(r.exit_code, 2) << map << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(map), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out)) << out;
    }
}
