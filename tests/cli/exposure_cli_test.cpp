// End to end: `vitrail exposure` files and keys, its sums against its own CSV, plots, and bad
// input (one line, exit 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
using test::run_vitrail;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {
std::string make_scene(const std::string& name) {
    const std::string dir = test::fresh_scratch_dir("exposure_cli", name);
    std::ofstream(dir + "/floor.obj")
        << "v -20 -20 0\nv 20 -20 0\nv 20 20 0\nv -20 20 0\nusemtl grey\nf 1 2 3\nf 1 3 4\n"
           "v -5 0 0\nv 5 0 0\nv 5 0 4\nv -5 0 4\nf 5 6 7\nf 5 7 8\n";
    Json j;
    j["vitrail"] = 1;
    j["camera"] = {{"eye", {0, -6, 4}}, {"look_at", {0, 0, 0}}, {"width", 8}, {"height", 8}};
    j["materials"] = {{"grey", {{"type", "diffuse"}, {"reflectance", 0.3}}}};
    j["meshes"] = Json::array({{{"file", "floor.obj"}, {"up", "z"}}});
    j["sun"] = {{"latitude", 48.85}, {"longitude", 2.35}, {"time", "2025-06-21T12:00:00+02:00"}};
    j["sensors"] = Json::array({{{"name", "north"}, {"position", {0, 1, 0}}, {"normal", {0, 0, 1}}},
                                {{"name", "south"}, {"position", {0, -1, 0}}, {"normal", {0, 0, 1}}}});
    std::ofstream(dir + "/scene.json") << j.dump();
    return dir;
}
}  // namespace

TEST(ExposureCli, FilesKeysAndSums) {
    const std::string dir = make_scene("exposure_day");
    const auto r = run_vitrail("exposure " + dir + "/scene.json -q --from 2025-06-21T00:00:00+02:00 --to " +
                               "2025-06-22T00:00:00+02:00 --step 1h --samples 512 -o " + dir + "/day");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Json j = Json::parse(test::slurp(dir + "/day_summary.json"));
    EXPECT_EQ(j["steps"].get<int>(), 24);
    EXPECT_EQ(j["sky"], "clear");
    ASSERT_TRUE(j.contains("seconds_per_simulated_hour"));
    ASSERT_EQ(j["sensors"].size(), 2u);
    // The CSV: a header and one row per hour and sensor; the summary's sums are its sums.
    std::istringstream csv(test::slurp(dir + "/day.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "time,sensor,illuminance_lux,uv_irradiance_W_m2");
    std::map<std::string, double> lux, uv;
    int rows = 0;
    while (std::getline(csv, line)) {
        std::stringstream ss(line);
        std::string t, name, e, u;
        std::getline(ss, t, ',');
        std::getline(ss, name, ',');
        std::getline(ss, e, ',');
        std::getline(ss, u, ',');
        lux[name] += std::stod(e);
        uv[name] += std::stod(u);
        ++rows;
    }
    EXPECT_EQ(rows, 48);
    for (const auto& s : j["sensors"]) {
        const std::string name = s["name"];
        for (const char* key : {"lux_hours", "uv_dose_J_m2", "uv_per_lumen_uW_lm", "hours_above_50_lux",
                                "hours_above_200_lux", "position", "normal"})
            ASSERT_TRUE(s.contains(key)) << key;
        EXPECT_NEAR(s["lux_hours"].get<double>(), lux[name], 1e-6 * lux[name]);
        EXPECT_NEAR(s["uv_dose_J_m2"].get<double>(), uv[name] * 3600, 1e-6 * uv[name] * 3600);
        EXPECT_NEAR(s["uv_per_lumen_uW_lm"].get<double>(), uv[name] / lux[name] * 1e6, 1e-3);
        // Midsummer in Paris: the sun is up about 16 h, above 200 lux most of them.
        EXPECT_GT(s["hours_above_50_lux"].get<double>(), 14);
        EXPECT_LT(s["hours_above_50_lux"].get<double>(), 18);
    }
    // The north sensor is in the wall's shadow at noon: less light than the south one.
    EXPECT_LT(lux["north"], lux["south"]);
    EXPECT_TRUE(fs::exists(dir + "/day_north_daily.png"));
    EXPECT_EQ(io::read_png(dir + "/day_south_daily.png").width, 800);
    EXPECT_FALSE(fs::exists(dir + "/day_north_heatmap.png"));  // one day: no heat map
}

TEST(ExposureCli, HeatMapOverManyDays) {
    const std::string dir = make_scene("exposure_weeks");
    const auto r = run_vitrail("exposure " + dir + "/scene.json -q --from 2025-06-01T00:00:00+02:00 --to " +
                               "2025-06-15T00:00:00+02:00 --step 2h --samples 128 --sky cie:7 -o " + dir + "/w");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir + "/w_north_heatmap.png"));
    EXPECT_EQ(Json::parse(test::slurp(dir + "/w_summary.json"))["sky"], "cie:7");
}

TEST(ExposureCli, BadInputOneLineExit2) {
    const std::string dir = make_scene("exposure_bad");
    const std::string base = "exposure " + dir + "/scene.json -q --from 2025-06-21T00:00:00+02:00 ";
    auto expect_bad = [&](const std::string& args, const std::string& needle) {
        const auto r = run_vitrail(base + args);
        EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(dir + "/x.csv"));
    };
    expect_bad("--to 2025-06-22T00:00:00+02:00 --step 1 -o " + dir + "/x", "--step");
    expect_bad("--to 2025-06-22T00:00:00+02:00 --step 1h --sky rainy -o " + dir + "/x", "rainy");
    expect_bad("--to 2025-06-20T00:00:00+02:00 --step 1h -o " + dir + "/x", "--to");
    expect_bad("--to tomorrow --step 1h -o " + dir + "/x", "--to");
    const auto r = run_vitrail(
        "exposure -q --from 2025-06-21T00:00:00+02:00 --to 2025-06-22T00:00:00+02:00 --step 1h -o " + dir + "/x");
    EXPECT_EQ(r.exit_code, 2);  // the built-in nave has no sensors
    EXPECT_NE(r.err.find("sensors"), std::string::npos) << r.err;
}

TEST(ExposureCli, MapIntegratesTheIlluminanceMapOverThePeriod) {
    // The map of a morning (10 h to 14 h, hourly) against the sum of the four hourly
    // illuminance maps that `render --illuminance-map` writes of the same view: the same
    // sensor-ray estimator, the exposure's by daylight coefficients. Within 5 % over the image.
    const std::string dir = make_scene("exposure_map");
    const auto r = run_vitrail("exposure " + dir + "/scene.json -q --from 2025-06-21T10:00:00+02:00 --to " +
                               "2025-06-21T14:00:00+02:00 --step 1h --samples 64 --map-samples 512 --map " + dir +
                               "/map.exr -o " + dir + "/m");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // --to is excluded: 10, 11, 12 and 13 h (Julian-day rounding once added 14 h).
    EXPECT_EQ(Json::parse(test::slurp(dir + "/m_summary.json"))["steps"].get<int>(), 4);
    std::vector<std::string> names;
    const ImageF map = io::read_exr(dir + "/map.exr", &names);
    ASSERT_EQ(map.width, 8);
    ASSERT_EQ(map.height, 8);
    ASSERT_EQ(names, (std::vector<std::string>{"lux_hours", "uv_dose_J_m2"}));
    double map_lux_h = 0, map_uv = 0, sum_lux_h = 0, sum_uv = 0;
    for (int i = 0; i < 64; ++i) {
        map_lux_h += map.data[2 * i];
        map_uv += map.data[2 * i + 1];
    }
    for (int h = 10; h < 14; ++h) {
        const std::string exr = dir + "/hour" + std::to_string(h) + ".exr";
        const auto rr = run_vitrail("render " + dir + "/scene.json -q --spp 1 --sensor-samples 512 --time 2025-06-21T" +
                                    std::to_string(h) + ":00:00+02:00 -o " + dir + "/h.png --illuminance-map " + exr);
        ASSERT_EQ(rr.exit_code, 0) << rr.err;
        std::vector<std::string> ch;
        const ImageF m = io::read_exr(exr, &ch);
        ASSERT_EQ(ch.size(), 2u);
        const int y = ch[0] == "Y" ? 0 : 1, uv = 1 - y;  // EXR lists channels by name
        ASSERT_EQ(ch[size_t(uv)], "UV");
        for (int i = 0; i < 64; ++i) {
            sum_lux_h += m.data[2 * i + y];         // lux x 1 h
            sum_uv += m.data[2 * i + uv] * 3600;  // W/m^2 x 3600 s
        }
    }
    EXPECT_GT(map_lux_h, 0);
    EXPECT_NEAR(map_lux_h / sum_lux_h, 1.0, 0.05);
    EXPECT_NEAR(map_uv / sum_uv, 1.0, 0.05);
    const Json j = Json::parse(test::slurp(dir + "/m_summary.json"));
    EXPECT_NEAR(j["map"]["mean_lux_hours"].get<double>(), map_lux_h / 64, 1e-3 * map_lux_h / 64);
}
