// End to end: `vitrail render --integrator photon|sppm` settings validation and statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"

using vitrail::test::run_vitrail;
using Json = nlohmann::json;

namespace {

std::string tmp(const std::string& name) { return vitrail::test::scratch("photon_cli", name); }

void expect_bad_setting(const std::string& options, const std::string& needle) {
    const std::string out = tmp("bad.png");
    const auto r = run_vitrail("render -q --width 8 --height 6 -o " + out + " " + options);
    EXPECT_EQ(r.exit_code, 2) << options << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST(PhotonCli, BadSettingsExitWithCode2) {
    expect_bad_setting("--integrator photon --photons 0", "--photons");
    expect_bad_setting("--integrator sppm --gather-radius -0.5", "--gather-radius");
    expect_bad_setting("--integrator photon --caustic-radius -1", "--caustic-radius");
    expect_bad_setting("--integrator sppm --alpha 1.5", "--alpha");
    expect_bad_setting("--integrator sppm --passes 0", "--passes");
    expect_bad_setting("--integrator sppm --noise-target 0", "--noise-target");
}

TEST(PhotonCli, SppmOnTheNaveWritesImageAndStatistics) {
    const std::string out = tmp("sppm.png"), stats = tmp("sppm.json");
    const auto r =
        run_vitrail("render -q --bays 2 --width 16 --height 12 --integrator sppm --photons 4000 --passes 2 -o " + out +
                    " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream f(stats);
    const Json j = Json::parse(f);
    const Json& x = j;  // integrator figures sit at the top level
    EXPECT_EQ(x.at("passes").get<int>(), 2);
    EXPECT_EQ(x.at("photons_shot").get<uint64_t>(), 8000u);
    for (const char* key : {"photons_stored_global", "photons_per_s", "map_build_s", "map_bytes"})
        EXPECT_TRUE(x.contains(key)) << key;
}

TEST(PhotonCli, PhotonIntegratorRuns) {
    const std::string out = tmp("photon.png"), stats = tmp("photon.json");
    const auto r = run_vitrail(
        "render -q --bays 2 --width 12 --height 8 --spp 2 --integrator photon --photons 5000 "
        "--final-gather 4 -o " +
        out + " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream f(stats);
    const Json j = Json::parse(f);
    EXPECT_EQ(j.at("photons_shot").get<uint64_t>(), 5000u);
    EXPECT_GT(j.at("photons_stored_global").get<uint64_t>(), 0u);
}
