// End-to-end tests of errors that only one MPI rank sees (docs/ddm.md, "Errors under MPI"): a
// sub-model file owned by one rank (rank 0 or another) is missing, truncated or corrupt. The
// job must end with exit code 2 and exactly one line naming the file, never hang: under
// `timeout 60` the job must not be killed by the timeout (the seconds it took are printed).
//  - resident sub-models (read when the session is made) and an out-of-core size check: the
//    ranks agree after loading, the first failing rank prints its line, all exit 2;
//  - out of core, a corrupt payload is only found when the loader reads it mid-render: the
//    owner prints its line and ends the job with MPI_Abort(2).
// Rank r owns the sub-domains k with k % R == r (ddm/session.h): with K = 4, sd_0000 is rank
// 0's, sd_0001 rank 1's, sd_0003 rank 3's at R = 4 (rank 1's at R = 2).
// And the opposite case: an error every rank meets before MPI starts (a bad option, a missing
// scene file) is printed once, by rank 0, and every rank exits 2.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <utility>

#include "support/cli.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using test::have_mpirun;
using test::lines_with;
using test::run_vitrail;
using test::slurp;

const std::string kImage = "--bays 2 --width 40 --height 30 --spp 2 -q --threads 1";

std::string tmp(const std::string& name) { return test::scratch("mpierr", name); }

const std::string& partition_dir() {
    static const std::string dir = test::make_partition(tmp("part4"), 2, 4);
    return dir;
}

enum class Damage { Missing, Truncated, Corrupt };

// A copy of the partition with sd_NNNN.vsm damaged.
std::string damaged_copy(int sd, Damage how, const std::string& name) {
    const std::string d = tmp(name);
    fs::remove_all(d);
    fs::copy(partition_dir(), d);
    const std::string f = d + "/sd_000" + std::to_string(sd) + ".vsm";
    if (how == Damage::Missing) fs::remove(f);
    if (how == Damage::Truncated) fs::resize_file(f, fs::file_size(f) / 2);
    if (how == Damage::Corrupt) {  // same size, one payload byte changed: only the checksum tells
        std::fstream io(f, std::ios::in | std::ios::out | std::ios::binary);
        io.seekg(-16, std::ios::end);
        char c = 0;
        io.get(c);
        io.seekp(-16, std::ios::end);
        io.put(static_cast<char>(c ^ 0x5a));
    }
    return d;
}

struct JobResult {
    int exit_code = -1;  // of mpirun (under timeout: 124 when it hung)
    double seconds = 0;
    std::string err;
};

JobResult mpirun_render(int ranks, const std::string& dir, const std::string& extra) {
    const std::string out = tmp("out.exr"), log = tmp("job.log");
    fs::remove(out);
    const std::string cmd = test::mpirun_vitrail(ranks, 60) + "render " + dir + " " + kImage + " " + extra + " -o " +
                            out + " >/dev/null 2>" + log;
    const auto t0 = std::chrono::steady_clock::now();
    JobResult r;
    r.exit_code = test::shell(cmd);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.err = slurp(log);
    EXPECT_FALSE(fs::exists(out)) << "an image was written";
    return r;
}

void expect_one_line_exit_2(int ranks, int sd, Damage how, const std::string& extra, const char* why) {
    const std::string file = "sd_000" + std::to_string(sd) + ".vsm";
    const std::string d = damaged_copy(sd, how, "dmg");
    const JobResult r = mpirun_render(ranks, d, extra);
    const std::string what = "R=" + std::to_string(ranks) + " " + file + " " + extra;
    std::printf("[ figures  ] R=%d %s %s: exit %d after %.2f s\n", ranks, file.c_str(), extra.c_str(), r.exit_code,
                r.seconds);
    EXPECT_NE(r.exit_code, 124) << what << ": the job hung (killed by timeout 60)\n" << r.err;
    EXPECT_EQ(r.exit_code, 2) << what << "\n" << r.err;
    EXPECT_EQ(lines_with(r.err, file), 1) << what << ": one line naming the file\n" << r.err;
    EXPECT_EQ(lines_with(r.err, "vitrail: error: "), 1) << what << "\n" << r.err;
    EXPECT_EQ(lines_with(r.err, "vitrail: error: "), lines_with(r.err, "vitrail: error: " + d + "/" + file))
        << what << "\n"
        << r.err;
    EXPECT_EQ(lines_with(r.err, why), 1) << what << "\n" << r.err;
}

// (ranks, a sub-model that one rank owns): rank 1 and rank 0 of 2, rank 3 and rank 0 of 4.
const std::pair<int, int> kOwned[] = {{2, 1}, {2, 0}, {4, 3}, {4, 0}};

TEST(MpiErrorsCli, MissingSubModelOfOneRankEndsTheJobWithOneLine) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    for (const auto& [ranks, sd] : kOwned) expect_one_line_exit_2(ranks, sd, Damage::Missing, "", "cannot open");
}

TEST(MpiErrorsCli, TruncatedSubModelOfOneRankEndsTheJobWithOneLine) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    for (const auto& [ranks, sd] : kOwned) expect_one_line_exit_2(ranks, sd, Damage::Truncated, "", "truncated");
}

TEST(MpiErrorsCli, OutOfCoreSubModelErrorsEndTheJobWithOneLine) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string budget = "--memory-budget 1000";
    // Checked before rendering (size against partition.json), agreed after loading.
    expect_one_line_exit_2(2, 1, Damage::Truncated, budget, "truncated");
    expect_one_line_exit_2(4, 0, Damage::Missing, budget, "cannot open");
    // Found by the loader in the middle of the render: the abort path (MPI_Abort).
    for (const auto& [ranks, sd] : {std::pair{2, 1}, std::pair{4, 2}, std::pair{2, 0}})
        expect_one_line_exit_2(ranks, sd, Damage::Corrupt, budget, "corrupt");
}

TEST(MpiErrorsCli, CorruptResidentSubModelIsAgreedAfterLoading) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    expect_one_line_exit_2(4, 1, Damage::Corrupt, "", "corrupt");
}

// An input error every rank meets before MPI is initialised (the command line, the scene file:
// the same on every rank) is one line for the job, printed by rank 0 (the lowest failing rank of
// the start-up agreement, ddm::report_error), and every rank exits 2. Each rank runs under a shell that records its own exit code and then
// exits 0, so that mpirun does not end the other rank before it has recorded its code; mpirun's
// own exit code is checked by a second, plain job.
TEST(MpiErrorsCli, ErrorEveryRankSeesIsPrintedOnceAndEveryRankExits2) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string out = tmp("every.png");
    const std::pair<std::string, std::string> cases[] = {
        {"render --spp -1", "--spp: -1 is outside"},
        {"render --no-such-option 3", "--no-such-option"},
        {"render '" + tmp("missing.json") + "'", "missing.json"},
        {"render --integrator bogus", "unknown integrator 'bogus'"},
    };
    for (const auto& [args, needle] : cases) {
        const std::string cmd = args + " --bays 2 --width 40 --height 30 -q --threads 1 -o '" + out + "'";
        const std::string log = tmp("every.log"), codes = tmp("codes");
        fs::remove(codes);
        const int rc =
            test::shell(test::mpirun(2, 60) + " bash -c \"'" + test::vitrail_exe() + "' " + cmd +
                        "; echo \\$OMPI_COMM_WORLD_RANK:\\$? >>'" + codes + "'\" >/dev/null 2>'" + log + "'");
        const std::string err = slurp(log);
        EXPECT_NE(rc, 124) << args << ": the job hung\n" << err;
        EXPECT_EQ(lines_with(err, "vitrail: error: "), 1) << args << ": one line for the job\n" << err;
        EXPECT_EQ(lines_with(err, needle), 1) << args << "\n" << err;
        const std::string c = slurp(codes);
        EXPECT_EQ(lines_with(c, ":2"), 2) << args << ": every rank exits 2, got\n" << c;
        EXPECT_EQ(lines_with(c, "0:2"), 1) << c;
        EXPECT_EQ(lines_with(c, "1:2"), 1) << c;
        const int plain = test::shell(test::mpirun_vitrail(2, 60) + cmd + " >/dev/null 2>'" + log + "'");
        EXPECT_EQ(plain, 2) << args << "\n" << slurp(log);
        EXPECT_EQ(lines_with(slurp(log), "vitrail: error: "), 1) << args << "\n" << slurp(log);
        EXPECT_FALSE(fs::exists(out)) << args << ": an image was written";
    }
}

// An input error only one rank meets before MPI is initialised (its scene file is missing: a
// node without the file) is that rank's one line for the job, and every rank exits 2: the failing
// rank joins the start-up agreement of the others' MPI sessions (ddm::report_error). Both ways
// round: the lowest failing rank prints, whichever it is. mpirun's MPMD form gives each rank its
// own command line.
TEST(MpiErrorsCli, ErrorOnlyOneRankSeesBeforeMpiIsItsOneLine) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string out = tmp("one.exr"), log = tmp("one.log");
    const std::string good = test::make_partition(tmp("one_part"), 2, 2), missing = tmp("no_such_partition");
    const std::string opts = " --width 40 --height 30 --spp 2 -q --threads 1 -o '" + out + "'";
    const std::string exe = " '" + test::vitrail_exe() + "' render ";
    for (int bad : {1, 0}) {
        const std::string r0 = bad == 0 ? missing : good, r1 = bad == 1 ? missing : good;
        fs::remove(out);
        const int rc = test::shell(test::mpi_env() + "timeout 60 mpirun --oversubscribe --bind-to none -np 1" + exe +
                                   "'" + r0 + "'" + opts + " : -np 1" + exe + "'" + r1 + "'" + opts + " >/dev/null 2>'" +
                                   log + "'");
        const std::string err = slurp(log);
        EXPECT_NE(rc, 124) << "rank " << bad << ": the job hung\n" << err;
        EXPECT_EQ(rc, 2) << "rank " << bad << "\n" << err;
        EXPECT_EQ(lines_with(err, "vitrail: error: "), 1) << "rank " << bad << "\n" << err;
        EXPECT_EQ(lines_with(err, "no_such_partition"), 1) << "rank " << bad << "\n" << err;
        EXPECT_FALSE(fs::exists(out)) << "rank " << bad << ": an image was written";
    }
}

}  // namespace
}  // namespace vitrail
