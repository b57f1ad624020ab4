// End to end: the noise estimate and adaptive sampling of `vitrail render` (docs/architecture.md,
// "Noise and adaptive sampling"): --noise-target and --time-limit for path and photon, the
// --error-map file, the statistics, bit-identity of an adaptive render across threads,
// sub-domains and MPI ranks, and bad values (one line, exit 2, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/io/image_io.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using test::have_mpirun;
using test::run_vitrail;
using test::slurp;

std::string tmp(const std::string& name) { return test::scratch("adaptive", name); }

Json read_json(const std::string& path) {
    std::ifstream f(path);
    return Json::parse(f);
}

// A small nave whose tiles differ in noise: 8 x 6 tiles of 8 x 8 pixels.
const std::string kFrame = "--bays 2 --width 64 --height 48 -q";
const std::string kPath = "--integrator path --spp 128 --noise-target 0.2";
const std::string kPhoton = "--integrator photon --photons 4000 --final-gather 2 --spp 64 --noise-target 0.1";

// Renders `args` to `out` (mode "": one domain, 2 threads; "--threads 1", "--domains 3" or "mpi").
std::string render(const std::string& args, const std::string& out, const std::string& mode) {
    fs::remove(out);
    const std::string cmd = "render " + kFrame + " " + args + " -o " + out;
    if (mode == "mpi") {
        const std::string log = out + ".log";
        const int rc = test::shell(test::mpirun_vitrail(2, 180) + cmd + " --domains 3 --threads 1 >" + log + " 2>&1");
        EXPECT_EQ(rc, 0) << slurp(log);
    } else {
        const auto r = run_vitrail(cmd + (mode.empty() ? " --threads 2" : " " + mode));
        EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    const std::string bytes = slurp(out);
    EXPECT_FALSE(bytes.empty()) << args << " " << mode;
    return bytes;
}

void identical_in_every_mode(const std::string& name, const std::string& args) {
    const std::string stats = tmp(name + ".json");
    const std::string one = render(args + " --stats " + stats, tmp(name + "_one.exr"), "");
    // The render was adaptive: some tiles stopped before --spp, others went on.
    const Json j = read_json(stats);
    EXPECT_GT(j.at("noise_tiles_converged").get<int>(), 0) << j.dump();
    EXPECT_LT(j.at("mean_spp").get<double>(), j.at("spp").get<double>()) << j.dump();
    EXPECT_GT(j.at("samples_done").get<int>(), 8) << j.dump();
    EXPECT_TRUE(render(args, tmp(name + "_t1.exr"), "--threads 1") == one) << name << " --threads 1";
    EXPECT_TRUE(render(args, tmp(name + "_d3.exr"), "--domains 3") == one) << name << " --domains 3";
    if (!have_mpirun()) return;  // the MPI column needs mpirun
    EXPECT_TRUE(render(args, tmp(name + "_mpi.exr"), "mpi") == one) << name << " under mpirun -np 2";
}

TEST(AdaptiveCli, PathAdaptiveRenderIsIdenticalForAnyThreadsDomainsAndRanks) {
    identical_in_every_mode("path", kPath);
}

TEST(AdaptiveCli, PhotonAdaptiveRenderIsIdenticalForAnyThreadsDomainsAndRanks) {
    identical_in_every_mode("photon", kPhoton);
}

// The error map: two channels of the image's size; the RMS of "error" is the noise estimate of
// the statistics, "spp" each pixel's samples (mean: mean_spp), whole 8 x 8 tiles alike.
TEST(AdaptiveCli, ErrorMapHoldsTheEstimateAndTheSamplesPerPixel) {
    const std::string out = tmp("map.exr"), map = tmp("map_error.exr"), stats = tmp("map.json");
    const auto r = run_vitrail("render " + kFrame + " " + kPath + " --threads 2 -o " + out + " --error-map " + map +
                               " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> names;
    const ImageF m = io::read_exr(map, &names);
    ASSERT_EQ(m.width, 64);
    ASSERT_EQ(m.height, 48);
    ASSERT_EQ(m.channels, 2);
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"error", "spp"}));
    // read_exr orders the channels by name: error, spp.
    const Json j = read_json(stats);
    double se = 0, spp = 0;
    for (int i = 0; i < 64 * 48; ++i) {
        se += double(m.data[2 * i]) * m.data[2 * i];
        spp += m.data[2 * i + 1];
        EXPECT_EQ(m.data[2 * i + 1], m.data[2 * ((i / 64 / 8 * 8) * 64 + (i % 64) / 8 * 8) + 1]) << i;
    }
    EXPECT_NEAR(std::sqrt(se / (64 * 48)), j.at("noise_estimate").get<double>(), 1e-4);
    EXPECT_NEAR(spp / (64 * 48), j.at("mean_spp").get<double>(), 1e-6);
    EXPECT_EQ(j.at("samples").get<double>(), spp);
    // sppm: the same map from its passes.
    const std::string sppm_map = tmp("sppm_error.exr");
    const auto s = run_vitrail("render " + kFrame + " --integrator sppm --photons 2000 --passes 3 -o " + tmp("s.exr") +
                               " --error-map " + sppm_map);
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const ImageF sm = io::read_exr(sppm_map);
    ASSERT_EQ(sm.channels, 2);
    EXPECT_EQ(sm.data[1], 3.0f);
}

// --time-limit for path: stops after the round in which the time ran out (a round of the nave
// takes more than a millisecond), with the image of the samples done, not "interrupted".
TEST(AdaptiveCli, TimeLimitStopsPathAfterTheRound) {
    const std::string out = tmp("time.exr"), stats = tmp("time.json");
    const auto r = run_vitrail("render " + kFrame + " --threads 2 --time-limit 0.001 --round-samples 2 -o " + out +
                               " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Json j = read_json(stats);
    EXPECT_EQ(j.at("samples_done").get<int>(), 2) << j.dump();
    EXPECT_EQ(j.at("spp").get<int>(), 65536) << "no --spp: a stopping rule's maximum";
    EXPECT_FALSE(j.at("interrupted").get<bool>());
    EXPECT_TRUE(fs::exists(out));
}

void expect_refused(const std::string& options, const std::string& needle) {
    const std::string out = tmp("bad.exr"), map = tmp("bad_map.exr");
    fs::remove(out);
    fs::remove(map);
    const auto r = run_vitrail("render -q --width 8 --height 6 -o " + out + " " + options);
    EXPECT_EQ(r.exit_code, 2) << options << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << options << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << options;
    EXPECT_FALSE(fs::exists(map)) << options;
}

TEST(AdaptiveCli, BadValuesAreRefusedWithOneLine) {
    for (const char* integrator : {"path", "photon"}) {
        const std::string i = std::string("--integrator ") + integrator + " ";
        expect_refused(i + "--noise-target -1", "--noise-target");
        expect_refused(i + "--noise-target 0", "--noise-target");
        expect_refused(i + "--noise-target nan", "--noise-target");
        expect_refused(i + "--noise-target 1", "--noise-target");
        expect_refused(i + "--time-limit abc", "--time-limit");
        expect_refused(i + "--time-limit 0", "--time-limit");
        expect_refused(i + "--time-limit inf", "--time-limit");
    }
    expect_refused("--error-map " + tmp("no_such_folder/e.exr"), "--error-map");
    expect_refused("--error-map " + tmp("bad_map.png"), "--error-map");
    expect_refused("--spp 1 --error-map " + tmp("bad_map.exr"), "--error-map");
}

}  // namespace
}  // namespace vitrail
