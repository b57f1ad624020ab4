// End-to-end tests of long renders: SIGTERM (or SIGINT) stops a render cleanly — exit code
// 128 + signal, nothing of vitrail's left in TMPDIR (out of core: the sub-model folder; spill
// files are unnamed), under mpirun too (the job ends, nothing left) — and the progress display
// writes a few plain lines into a log file.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using test::bash;
using test::have_mpirun;
using test::run_vitrail;
using test::slurp;

std::string tmp(const std::string& name) { return test::scratch("intr", name); }

// vitrail's entries in a folder (under mpirun, Open MPI keeps its own session folder there).
int count_vitrail_entries(const fs::path& dir) {
    std::error_code ec;
    int n = 0;
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
        if (it->path().filename().string().rfind("vitrail", 0) == 0) ++n;
    return n;
}

// A budget (MiB) of a quarter of the nave's sub-models at K = 8 (at least the largest one):
// the render swaps sub-models and spills queues.
double quarter_budget_mib() {
    const test::PartitionBytes b = test::partition_bytes(test::make_partition(tmp("part8"), 2, 8));
    return std::max(b.total / 4, b.largest * 1.01) / 1048576.0;
}

struct Stopped {
    int exit_code = -1;        // of the process signalled
    int folders_running = -1;  // vitrail's entries in TMPDIR while it ran
    int folders_after = -1;    // vitrail's entries in TMPDIR after it ended
    std::string err;
};

// Starts `prefix vitrail ARGS` in the background with TMPDIR a fresh folder, waits for its
// first progress line (at most 30 s), sends `signal` to it, waits for it (under timeout 60).
Stopped start_and_signal(const std::string& prefix, const std::string& args, const std::string& signal) {
    const std::string t = test::fresh_scratch_dir("intr", "tmpdir"), log = tmp("run.log"), rc = tmp("rc"),
                      seen = tmp("seen");
    fs::remove(rc);
    const std::string script = "export TMPDIR='" + t + "'; " + prefix + " '" + test::vitrail_exe() + "' " + args +
                               " 2>'" + log +
                               "' >/dev/null & P=$!; "
                               "for i in $(seq 300); do grep -q \"%\" '" +
                               log +
                               "' 2>/dev/null && break; sleep 0.1; done; "
                               "sleep 0.5; ls -A '" +
                               t + "' | grep -c ^vitrail >'" + seen + "'; kill -" + signal +
                               " $P; "
                               "wait $P; echo $? >'" +
                               rc + "'";
    bash(script);
    Stopped s;
    s.exit_code = std::atoi(slurp(rc).c_str());
    s.folders_running = std::atoi(slurp(seen).c_str());
    s.folders_after = count_vitrail_entries(t);
    s.err = slurp(log);
    return s;
}

const std::string kLong = "--bays 2 --width 200 --height 150 --spp 256 --threads 2";

TEST(InterruptCli, SigtermStopsAnOutOfCoreRenderAndRemovesItsTemporaryFolders) {
    const std::string out = tmp("ooc.exr");
    fs::remove(out);
    const Stopped s = start_and_signal(
        "timeout 60",
        "render " + kLong + " --domains 8 --memory-budget " + std::to_string(quarter_budget_mib()) + " -o " + out,
        "TERM");
    EXPECT_EQ(s.exit_code, 143) << s.err;  // 128 + SIGTERM, not killed by the timeout (124)
    // The sub-model folder exists while it runs (spill files are unlinked once open).
    EXPECT_EQ(s.folders_running, 1) << s.err;
    EXPECT_EQ(s.folders_after, 0) << "temporary folders left behind\n" << s.err;
    EXPECT_NE(s.err.find("interrupted"), std::string::npos) << s.err;
}

TEST(InterruptCli, SigintStopsAOneDomainRender) {
    const std::string out = tmp("one.exr");
    fs::remove(out);
    const Stopped s = start_and_signal("timeout 60", "render " + kLong + " -o " + out, "INT");
    EXPECT_EQ(s.exit_code, 130) << s.err;
    EXPECT_EQ(s.folders_after, 0) << s.err;
    EXPECT_NE(s.err.find("interrupted"), std::string::npos) << s.err;
}

// mpirun sends SIGTERM to every rank and SIGKILL about a second later: the ranks stop at their
// next poll; what they spill is unnamed, so nothing is left even when the SIGKILL comes first.
TEST(InterruptCli, SigintToMpirunEndsTheJobAndLeavesNothingInTmpdir) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string d = tmp("part8");
    const double budget = quarter_budget_mib();  // makes the partition folder
    const std::string out = tmp("mpi.exr");
    const Stopped s =
        start_and_signal(test::mpirun(2, 60),
                         "render " + d + " --width 200 --height 150 --spp 256 --threads 1 --memory-budget " +
                             std::to_string(budget) + " -o " + out,
                         "INT");
    EXPECT_NE(s.exit_code, 124) << "the job hung\n" << s.err;
    EXPECT_NE(s.exit_code, 0) << s.err;
    EXPECT_EQ(s.folders_running, 0) << "spill files are unnamed\n" << s.err;
    EXPECT_EQ(s.folders_after, 0) << "temporary folders left behind\n" << s.err;
}

// A batch system's cancel (e.g. scancel) signals every rank itself: the ranks finish the camera
// round in flight (8 samples of 256, --round-samples 8: out of core the first round would be 97 of
// them; a small image, so that a round is short also under the sanitizers),
// agree on the stop (rank 0's decision), finalise MPI together and exit 143;
// rank 0 says so once.
TEST(InterruptCli, SigtermToEveryRankStopsTheJobTogether) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string d = tmp("part8");
    const double budget = quarter_budget_mib();  // makes the partition folder
    const std::string t = test::fresh_scratch_dir("intr", "tmpdir_ranks"), log = tmp("ranks.log"), rc = tmp("ranks.rc");
    const std::string script = fmt::format(
        "export TMPDIR='{}'; {}render {} --width 120 "
        "--height 90 --spp 256 --round-samples 8 --threads 1 --memory-budget {} -o '{}' >/dev/null 2>'{}' & MP=$!; sleep 4; "
        "K=$(pgrep -P $MP | while read p; do pgrep -P $p; echo $p; done | xargs -r ps -o pid=,comm= -p | "
        "awk '$2==\"vitrail\"{{print $1}}'); [ -n \"$K\" ] && kill -TERM $K; wait $MP; echo $? >'{}'",
        t, test::mpirun_vitrail(2, 120), d, budget, tmp("ranks.exr"), log, rc);
    bash(script);
    const std::string err = slurp(log);
    EXPECT_EQ(std::atoi(slurp(rc).c_str()), 143) << err;
    EXPECT_EQ(test::lines_with(err, "interrupted by signal 15"), 1) << err;
    EXPECT_EQ(count_vitrail_entries(t), 0) << err;
}

TEST(InterruptCli, ProgressIntoALogFileIsAFewPlainLines) {
    const std::string out = tmp("log.exr"), log = tmp("progress.log");
    const auto t0 = std::chrono::steady_clock::now();
    const std::string cmd =
        fmt::format("'{}' render --bays 2 --width 160 --height 120 --spp 16 --threads 2 -o '{}' 2>'{}'",
                    test::vitrail_exe(), out, log);
    const int rc = bash(cmd);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string text = slurp(log);
    ASSERT_EQ(rc, 0) << text;
    EXPECT_EQ(text.find('\r'), std::string::npos) << text;
    int progress = 0;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (line.find("% ") != std::string::npos && line.find("elapsed") != std::string::npos) ++progress;
    EXPECT_GE(progress, 1) << text;  // the last line (100%) at least
    EXPECT_LE(progress, static_cast<int>(std::ceil(elapsed / 10)) + 2) << "elapsed " << elapsed << " s\n" << text;
    EXPECT_NE(text.find("100.0%"), std::string::npos) << text;
}

}  // namespace
}  // namespace vitrail
