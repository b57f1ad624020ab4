// End-to-end tests of `vitrail fresnel`: the JSON contract, the table, and bad input (exit 2).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/paths.h"

namespace vitrail {
namespace {

using test::run_vitrail;

nlohmann::ordered_json run_json(const std::string& args) {
    const auto r = run_vitrail("fresnel " + args + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line expected: " << r.out;
    return nlohmann::ordered_json::parse(r.out);
}

TEST(FresnelCli, JsonContractAtNormalIncidence) {
    const auto j = run_json("--n 1.5 --angle 0");
    ASSERT_EQ(j.size(), 4u);
    // Keys in the documented order.
    std::vector<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"Rs", "Rp", "R", "T"}));
    EXPECT_NEAR(j["Rs"].get<double>(), 0.04, 1e-12);
    EXPECT_NEAR(j["Rp"].get<double>(), 0.04, 1e-12);
    EXPECT_NEAR(j["R"].get<double>(), 0.04, 1e-12);
    EXPECT_NEAR(j["T"].get<double>(), 0.96, 1e-12);
}

TEST(FresnelCli, ConductorAndBrewster) {
    // ((n-1)^2 + k^2) / ((n+1)^2 + k^2) for n = 0.43, k = 2.455 (J&C gold, 548.6 nm) = 0.786913.
    const auto j = run_json("--n 0.43 --k 2.455 --angle 0");
    EXPECT_NEAR(j["R"].get<double>(), (0.57 * 0.57 + 2.455 * 2.455) / (1.43 * 1.43 + 2.455 * 2.455), 1e-12);
    const double brewster = std::atan(1.5) * 180.0 / 3.14159265358979323846;
    const auto b = run_json("--n 1.5 --angle " + std::to_string(brewster));
    EXPECT_LT(b["Rp"].get<double>(), 1e-10);
    EXPECT_NEAR(b["R"].get<double>(), 0.5 * (b["Rs"].get<double>() + b["Rp"].get<double>()), 1e-15);
    EXPECT_NEAR(b["T"].get<double>(), 1.0 - b["R"].get<double>(), 1e-15);
}

TEST(FresnelCli, TotalInternalReflectionFromInside) {
    const auto j = run_json("--n 1 --outside 1.5 --angle 60");
    EXPECT_EQ(j["R"].get<double>(), 1.0);
    EXPECT_EQ(j["Rs"].get<double>(), 1.0);
    EXPECT_EQ(j["Rp"].get<double>(), 1.0);
    EXPECT_EQ(j["T"].get<double>(), 0.0);
    EXPECT_LT(run_json("--n 1 --outside 1.5 --angle 30")["R"].get<double>(), 1.0);
    EXPECT_EQ(run_json("--n 1.5 --angle 90")["R"].get<double>(), 1.0);  // grazing
}

TEST(FresnelCli, MaterialByNameAndFile) {
    // McPeak gold at 550 nm, normal incidence: 0.848 (../shared/data/README.md spot checks).
    EXPECT_NEAR(run_json("--material gold --wavelength 550 --angle 0")["R"].get<double>(), 0.848, 6e-4);
    EXPECT_NEAR(run_json("--material metal/Au --wavelength 550 --angle 0")["R"].get<double>(), 0.848, 6e-4);
    // A refractiveindex.info file: fused silica at 587.56 nm, n = 1.45846: R = 0.034887.
    const double n = 1.45846, r = (n - 1) * (n - 1) / ((n + 1) * (n + 1));
    const auto j =
        run_json("--material '" + test::test_data("optics/main_SiO2_Malitson.yml") + "' --wavelength 587.56 --angle 0");
    EXPECT_NEAR(j["R"].get<double>(), r, 1e-6);
}

TEST(FresnelCli, TableWithoutJson) {
    const auto r = run_vitrail("fresnel --material glass/BK7 --wavelength 587.56 --angle 45");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Rs"), std::string::npos);
    EXPECT_NE(r.out.find("n = 1.5168"), std::string::npos) << r.out;
}

TEST(FresnelCli, BadInputIsOneLineAndExitTwo) {
    for (const char* args :
         {"--n 1.5 --material gold --wavelength 500 --angle 10",  // both
          "--angle 10",                                           // neither
          "--n 1.5 --k -0.1 --angle 10", "--n 0 --angle 10", "--n -2 --angle 10", "--n 1.5 --angle 91",
          "--n 1.5 --angle -1", "--material unobtainium --wavelength 500 --angle 10",
          "--material gold --angle 10",  // no wavelength
          "--n 1.5"}) {                  // no angle
        const auto r = run_vitrail(std::string("fresnel ") + args);
        EXPECT_EQ(r.exit_code, 2) << args;
        EXPECT_TRUE(r.out.empty()) << args;
        ASSERT_FALSE(r.err.empty()) << args;
        EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << ": " << r.err;
    }
    EXPECT_NE(run_vitrail("fresnel --material unobtainium --wavelength 500 --angle 10")
                  .err.find("unknown material 'unobtainium'"),
              std::string::npos);
    EXPECT_NE(run_vitrail("fresnel --n 1.5 --k -0.1 --angle 10").err.find("--k"), std::string::npos);
    EXPECT_NE(run_vitrail("fresnel --n 1.5 --angle 91").err.find("[0, 90]"), std::string::npos);
}

TEST(FresnelCli, WavelengthBeyondTheSpectralGridIsRefusedNotClamped) {
    // A file covering 4600 nm: the value there is not the grid's end value at 2500 nm.
    const std::string f = test::write_temp("wide_ir.csv", "wavelength_nm,n,k\n300,1.5,0\n5000,2.5,0\n");
    const auto r = run_vitrail("fresnel --material '" + f + "' --wavelength 4600 --angle 0 --json");
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.err.find("--wavelength 4600"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("200-2500 nm"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_EQ(run_vitrail("fresnel --material '" + f + "' --wavelength 2400 --angle 0 --json").exit_code, 0);
}

}  // namespace
}  // namespace vitrail
