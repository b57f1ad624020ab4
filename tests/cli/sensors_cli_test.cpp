// End to end: `vitrail render --sensors-out` (JSON and CSV contract keys), --illuminance-map
// (channels Y and UV, --falsecolor with a lux legend), --sky, and bad sensor input (one line,
// exit 2, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
using test::run_vitrail;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {
// A folder of its own with a floor OBJ and a scene around it (sensors as given).
std::string make_scene(const std::string& name, const Json& sensors, const std::string& sky = "clear") {
    const std::string dir = test::fresh_scratch_dir("sensors_cli", name);
    std::ofstream(dir + "/floor.obj")
        << "v -20 -20 0\nv 20 -20 0\nv 20 20 0\nv -20 20 0\nusemtl grey\nf 1 2 3\nf 1 3 4\n";
    Json j;
    j["vitrail"] = 1;
    j["camera"] = {{"eye", {0, -6, 4}}, {"look_at", {0, 0, 0}}, {"width", 24}, {"height", 16}};
    j["render"] = {{"spp", 1}};
    j["materials"] = {{"grey", {{"type", "diffuse"}, {"reflectance", 0.3}}}};
    j["meshes"] = Json::array({{{"file", "floor.obj"}, {"up", "z"}}});
    j["sun"] = {{"latitude", 48.85}, {"longitude", 2.35}, {"time", "2025-06-21T13:50:00+02:00"}, {"sky", sky}};
    j["sensors"] = sensors;
    std::ofstream(dir + "/scene.json") << j.dump();
    return dir;
}
Json two_sensors() {
    return Json::array({{{"name", "floor"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}},
                        {{"name", "grid"}, {"grid", {{"mesh", "floor.obj"}, {"spacing_m", 20}}}}});
}
void expect_bad(const std::string& args, const std::string& needle, const std::string& output) {
    const auto r = run_vitrail(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(output)) << output;
}
}  // namespace

TEST(SensorsCli, JsonContract) {
    const std::string dir = make_scene("sensors_json", two_sensors());
    const auto r = run_vitrail("render " + dir + "/scene.json -q -o " + dir +
                               "/img.png --sensor-samples 256 --sensors-out " + dir + "/s.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Json j = Json::parse(test::slurp(dir + "/s.json"));
    ASSERT_EQ(j["sensors"].size(), 5u);  // one point and a 2 x 2 grid
    for (const auto& s : j["sensors"]) {
        for (const char* key : {"name", "position", "normal", "illuminance_lux", "uv_irradiance_W_m2"})
            ASSERT_TRUE(s.contains(key)) << key;
        EXPECT_FALSE(s.contains("daylight_factor_percent"));  // not under the clear sky
        EXPECT_GT(s["illuminance_lux"].get<double>(), 50000);
        EXPECT_GT(s["uv_irradiance_W_m2"].get<double>(), 10);
        EXPECT_EQ(s["position"].size(), 3u);
    }
    EXPECT_EQ(j["sensors"][0]["name"], "floor");
    EXPECT_EQ(j["sensors"][1]["name"], "grid/0");
    EXPECT_EQ(j["wavelength_range_nm"][0].get<double>(), 300.0);
}

TEST(SensorsCli, CsvAndDaylightFactorUnderOvercast) {
    // --sky overcast adds daylight_factor_percent: an unobstructed horizontal sensor has 100 %.
    const std::string dir = make_scene("sensors_csv", two_sensors());
    const auto r = run_vitrail("render " + dir + "/scene.json -q -o " + dir +
                               "/img.png --sky overcast --sensor-samples 1024 --sensors-out " + dir + "/s.csv");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string csv = test::slurp(dir + "/s.csv");
    ASSERT_EQ(csv.rfind("name,position_x,position_y,position_z,normal_x,normal_y,normal_z,illuminance_lux,"
                        "uv_irradiance_W_m2,daylight_factor_percent\n",
                        0),
              0u)
        << csv;
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
    const std::string first = csv.substr(csv.find('\n') + 1);
    const double df = std::stod(first.substr(first.rfind(',', first.find('\n')) + 1));
    EXPECT_NEAR(df, 100.0, 1.0);
}

TEST(SensorsCli, IlluminanceMapAndFalsecolor) {
    const std::string dir = make_scene("sensors_map", two_sensors());
    const auto r = run_vitrail("render " + dir + "/scene.json -q -o " + dir + "/img.png --illuminance-map " + dir +
                               "/map.exr --map-spp 8 --falsecolor " + dir + "/fc.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> names;
    const ImageF map = io::read_exr(dir + "/map.exr", &names);
    ASSERT_EQ(names.size(), 2u);
    EXPECT_TRUE(std::find(names.begin(), names.end(), "Y") != names.end());
    EXPECT_TRUE(std::find(names.begin(), names.end(), "UV") != names.end());
    EXPECT_EQ(map.width, 24);
    EXPECT_TRUE(fs::exists(dir + "/fc.png"));
    EXPECT_GT(io::read_png(dir + "/fc.png").width, 24);  // the legend widens it
}

TEST(SensorsCli, BadInputOneLineExit2) {
    const std::string d1 = make_scene("sensors_bad1", Json::array({{{"name", "a"}, {"position", {0, 0, 0}}}}));
    expect_bad("render " + d1 + "/scene.json -q -o " + d1 + "/img.png --sensors-out " + d1 + "/s.json", "normal",
               d1 + "/s.json");
    const std::string d2 =
        make_scene("sensors_bad2", Json::array({{{"name", "g"}, {"grid", {{"mesh", "roof.obj"}, {"spacing_m", 1}}}}}));
    expect_bad("render " + d2 + "/scene.json -q -o " + d2 + "/img.png --sensors-out " + d2 + "/s.json", "roof.obj",
               d2 + "/s.json");
    const std::string d3 = make_scene("sensors_bad3", two_sensors());
    expect_bad("render " + d3 + "/scene.json -q -o " + d3 + "/img.png --sky cie:16", "cie:16", d3 + "/img.png");
    expect_bad("render " + d3 + "/scene.json -q -o " + d3 + "/img.png --sensors-out " + d3 + "/s.txt", "--sensors-out",
               d3 + "/img.png");
    const std::string d4 = make_scene("sensors_bad4", two_sensors(), "drizzle");
    expect_bad("render " + d4 + "/scene.json -q -o " + d4 + "/img.png", "drizzle", d4 + "/img.png");
}
