// End to end: `vitrail sun` JSON contract, text mode, below-horizon output and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <nlohmann/json.hpp>

#include "support/paths.h"

using vitrail::test::run_vitrail;
using Json = nlohmann::json;

namespace {
// Reda & Andreas (2008) A.5 inputs.
const char* kGolden =
    "sun --lat 39.742476 --lon -105.1786 --time 2003-10-17T12:30:30-07:00 --altitude 1830.14 --pressure 820 "
    "--temperature 11 --delta-t 67";

Json run_json(const std::string& args) {
    const auto r = run_vitrail(args + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return Json::parse(r.out);
}

void expect_one_line_error(const std::string& args, const std::string& needle) {
    const auto r = run_vitrail(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
}
}  // namespace

TEST(SunCli, JsonContractOnTheSpaExample) {
    const Json j = run_json(kGolden);
    for (const char* key : {"zenith_deg", "azimuth_deg", "elevation_deg", "air_mass", "direction_to_sun_enu",
                            "wavelength_nm", "extraterrestrial", "direct_normal_irradiance"})
        ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_NEAR(j["zenith_deg"].get<double>(), 50.11162, 1e-4);
    EXPECT_NEAR(j["azimuth_deg"].get<double>(), 194.34024, 1e-4);
    EXPECT_NEAR(j["elevation_deg"].get<double>(), 90.0 - 50.11162, 1e-4);
    EXPECT_NEAR(j["julian_day"].get<double>(), 2452930.312847, 1e-6);
    EXPECT_DOUBLE_EQ(j["delta_t_s"].get<double>(), 67.0);
    const double am = j["air_mass"].get<double>();
    EXPECT_GT(am, 1.5);
    EXPECT_LT(am, 1.6);  // sec(50.1 deg) = 1.56
    // Direction: unit, east = sin(az) cos(el), north = cos(az) cos(el), up = sin(el).
    const auto d = j["direction_to_sun_enu"].get<std::vector<double>>();
    ASSERT_EQ(d.size(), 3u);
    const double el = j["elevation_deg"].get<double>() * std::numbers::pi / 180,
                 az = j["azimuth_deg"].get<double>() * std::numbers::pi / 180;
    EXPECT_NEAR(d[0], std::sin(az) * std::cos(el), 1e-9);
    EXPECT_NEAR(d[1], std::cos(az) * std::cos(el), 1e-9);
    EXPECT_NEAR(d[2], std::sin(el), 1e-9);
    const auto w = j["wavelength_nm"].get<std::vector<double>>();
    const auto et = j["extraterrestrial"].get<std::vector<double>>();
    const auto dni = j["direct_normal_irradiance"].get<std::vector<double>>();
    const auto dhi = j["diffuse_horizontal_irradiance"].get<std::vector<double>>();
    ASSERT_EQ(w.size(), 701u);
    EXPECT_EQ(w.front(), 300.0);
    EXPECT_EQ(w.back(), 1000.0);
    ASSERT_EQ(et.size(), w.size());
    ASSERT_EQ(dni.size(), w.size());
    ASSERT_EQ(dhi.size(), w.size());
    for (size_t i = 0; i < w.size(); ++i) {
        EXPECT_GE(dni[i], 0.0);
        EXPECT_LE(dni[i], et[i]);
    }
    EXPECT_GT(dni[200], 1.0);  // 500 nm, ~1.4 W m^-2 nm^-1 through 1.56 air masses
    EXPECT_TRUE(j["sunrise"].is_string());
    EXPECT_EQ(j["solar_noon"].get<std::string>().substr(0, 16), "2003-10-17T11:46");  // 18:46:05 UT
}

TEST(SunCli, BelowTheHorizonIsZeroAndExitsZero) {
    const Json j = run_json("sun --lat 39.742476 --lon -105.1786 --time 2003-10-17T00:30:00-07:00");
    EXPECT_TRUE(j["air_mass"].is_null());
    EXPECT_LT(j["elevation_deg"].get<double>(), 0.0);
    EXPECT_LT(j["direction_to_sun_enu"][2].get<double>(), 0.0);
    for (double v : j["direct_normal_irradiance"].get<std::vector<double>>()) EXPECT_EQ(v, 0.0);
    for (double v : j["diffuse_horizontal_irradiance"].get<std::vector<double>>()) EXPECT_EQ(v, 0.0);
    EXPECT_GT(j["extraterrestrial"][200].get<double>(), 1.0);
}

TEST(SunCli, MedievalJulianDateAndOptions) {
    // 1250-06-21 is read in the Julian calendar: JD 2177792.0 at noon UT (tests/sun/time_test.cpp).
    const Json j = run_json("sun --lat 48.4478 --lon 1.4876 --time 1250-06-21T12:00:00+00:00 --step-nm 10");
    EXPECT_EQ(j["calendar"], "julian");
    EXPECT_DOUBLE_EQ(j["julian_day"].get<double>(), 2177792.0);
    EXPECT_EQ(j["wavelength_nm"].size(), 71u);
    const Json g = run_json("sun --lat 48.4478 --lon 1.4876 --time 1250-06-21T12:00:00+00:00 --calendar gregorian");
    EXPECT_DOUBLE_EQ(g["julian_day"].get<double>(), 2177792.0 - 7.0);
    // Negative years and an explicit atmosphere; --lon=-x form.
    const Json n = run_json(
        "sun --lat 37.97 --lon=23.72 --time -0500-03-21T12:00:00+01:35 --ozone 0.3 --water 2 "
        "--aod500 0.2");
    EXPECT_GT(n["elevation_deg"].get<double>(), 40.0);
    // More aerosol, less direct light.
    const Json clean = run_json("sun --lat 37.97 --lon=23.72 --time -0500-03-21T12:00:00+01:35 --aod500 0.02");
    EXPECT_LT(n["direct_normal_irradiance"][200].get<double>(), clean["direct_normal_irradiance"][200].get<double>());
    // Zero pressure: no refraction.
    const Json vac = run_json("sun --lat 10 --lon 0 --time 2020-01-01T08:00:00Z --pressure 0");
    EXPECT_DOUBLE_EQ(vac["elevation_deg"].get<double>(), vac["elevation_without_refraction_deg"].get<double>());
}

TEST(SunCli, ReadableTableWithoutJson) {
    const auto r = run_vitrail(kGolden);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("zenith               50.11162 deg"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("azimuth              194.34024 deg"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("wavelength_nm"), std::string::npos);
}

TEST(SunCli, BadInputIsOneLineAndExitTwo) {
    expect_one_line_error("sun --lat 10 --lon 0 --time 2003-10-17T12:30:30", "missing UTC offset");
    expect_one_line_error("sun --lat 10 --lon 0 --time noon+01:00", "time 'noon+01:00'");
    expect_one_line_error("sun --lat 91 --lon 0 --time 2003-10-17T12:30:30Z", "latitude");
    expect_one_line_error("sun --lat=-90.5 --lon 0 --time 2003-10-17T12:30:30Z", "latitude");
    expect_one_line_error("sun --lat 10 --lon 180.1 --time 2003-10-17T12:30:30Z", "longitude");
    expect_one_line_error("sun --lat 10 --lon 0 --time 2003-10-17T12:30:30Z --pressure -3", "pressure");
    expect_one_line_error("sun --lat 10 --lon 0 --time 2003-02-30T12:30:30Z", "day 30");
    expect_one_line_error("sun --lat 10 --lon 0 --time 2003-10-17T12:30:30Z --calendar mayan", "calendar");
    expect_one_line_error("sun --lat 10 --lon 0 --time 2003-10-17T12:30:30Z --water -1", "water_cm");
    expect_one_line_error("sun --lon 0 --time 2003-10-17T12:30:30Z", "--lat");
}
