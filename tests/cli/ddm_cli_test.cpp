// End-to-end tests of the domain decomposition: `vitrail partition`, `vitrail render DIR`,
// --domains and --memory-budget give the same image as one domain (the EXR files are equal
// byte for byte); bad partitions and budgets are clear errors (exit 2); under mpirun with 2
// and 4 ranks the image is the same, for every integrator, on the nave and on a glass block's
// caustics; a rank killed with SIGKILL ends the job quickly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using test::have_mpirun;
using test::run_vitrail;
using test::shell;
using test::slurp;

const std::string kImageBase = "--bays 2 --width 40 --height 30 --spp 2 -q";
const std::string kImage = kImageBase + " --threads 2";

// Per process: ctest runs each test case as its own process, several at once.
std::string tmp(const std::string& name) { return test::scratch("ddmcli", name); }

// The partition every test uses (made once per test program run).
const std::string& partition_dir() {
    static const std::string dir = test::make_partition(tmp("part3"), 2, 3);
    return dir;
}

const std::string& reference_image() {
    static const std::string img = [] {
        const std::string f = tmp("ref.exr");
        const auto r = run_vitrail("render " + kImage + " -o " + f);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return slurp(f);
    }();
    return img;
}

TEST(DdmCli, PartitionWritesFilesAndInfoSummary) {
    const std::string d = partition_dir();
    EXPECT_TRUE(fs::exists(d + "/partition.json"));
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(fs::exists(d + "/sd_000" + std::to_string(k) + ".vsm"));
    const auto j = nlohmann::json::parse(slurp(d + "/partition.json"));
    EXPECT_EQ(j["domains"], 3);
    EXPECT_EQ(j["sub_models"].size(), 3u);
    const auto r = run_vitrail("partition --bays 2 --domains 2 -q -o " + tmp("part2"));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto bad = run_vitrail("partition --bays 2 --domains 0 -o " + tmp("part0"));
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("--domains"), std::string::npos) << bad.err;
}

TEST(DdmCli, FolderDomainsAndBudgetRendersAreIdenticalToOneDomain) {
    const std::string& ref = reference_image();
    ASSERT_FALSE(ref.empty());
    const auto a = run_vitrail("render " + partition_dir() + " " + kImage + " -o " + tmp("dir.exr"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    EXPECT_TRUE(slurp(tmp("dir.exr")) == ref);
    for (int K : {2, 8}) {
        const auto b = run_vitrail("render --domains " + std::to_string(K) + " " + kImage + " -o " + tmp("k.exr"));
        ASSERT_EQ(b.exit_code, 0) << b.err;
        EXPECT_TRUE(slurp(tmp("k.exr")) == ref) << "K=" << K;
    }
    // A budget of a quarter of the partition: sub-models are swapped, same image.
    const std::string d8 = test::make_partition(tmp("part8"), 2, 8);
    const test::PartitionBytes bytes = test::partition_bytes(d8);
    const double quarter_mib = bytes.total / 4 / 1048576.0;
    ASSERT_GE(quarter_mib * 1048576.0, bytes.largest);
    const auto c = run_vitrail("render " + d8 + " " + kImage + " --memory-budget " + std::to_string(quarter_mib) +
                               " --stats " + tmp("budget.json") + " -o " + tmp("budget.exr"));
    ASSERT_EQ(c.exit_code, 0) << c.err;
    EXPECT_TRUE(slurp(tmp("budget.exr")) == ref);
    const auto st = nlohmann::json::parse(slurp(tmp("budget.json")));
    EXPECT_GT(st["ddm"]["loads"].get<int>(), 8);
    EXPECT_GT(st["ddm"]["evictions"].get<int>(), 0);
    EXPECT_EQ(st["ddm"]["records_created"], st["ddm"]["records_retired"]);
}

TEST(DdmCli, BudgetBelowLargestSubModelFailsBeforeRendering) {
    fs::remove(tmp("nobudget.exr"));
    const auto r =
        run_vitrail("render " + partition_dir() + " " + kImage + " --memory-budget 0.01 -o " + tmp("nobudget.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("smaller than the largest sub-model"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp("nobudget.exr")));
}

TEST(DdmCli, TruncatedOrForeignPartitionFilesAreClearErrors) {
    // Truncated sub-model file.
    const std::string d = tmp("trunc");
    fs::remove_all(d);
    fs::copy(partition_dir(), d);
    fs::resize_file(d + "/sd_0001.vsm", fs::file_size(d + "/sd_0001.vsm") / 2);
    auto r = run_vitrail("render " + d + " " + kImage + " -o " + tmp("t.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("sd_0001.vsm"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
    // One byte of a sub-model's payload changed: its checksum, in core and at the loader's first
    // load out of core (reloads skip it, engine_loader.cpp).
    const std::string c = tmp("corrupt");
    fs::remove_all(c);
    fs::copy(partition_dir(), c);
    {
        std::fstream io(c + "/sd_0001.vsm", std::ios::in | std::ios::out | std::ios::binary);
        io.seekg(-2, std::ios::end);
        const char b = static_cast<char>(io.get() ^ 0x10);
        io.seekp(-2, std::ios::end);
        io.put(b);
    }
    for (const char* budget : {"", " --memory-budget 1000"}) {
        const std::string out = tmp("c.exr");
        r = run_vitrail("render " + c + " " + kImage + budget + " -o " + out);
        EXPECT_EQ(r.exit_code, 2) << budget;
        EXPECT_NE(r.err.find("sd_0001.vsm: corrupt sub-model file (checksum)"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
    // A sub-model from another scene (a nave of 3 bays).
    const std::string other = tmp("other");
    fs::remove_all(other);
    ASSERT_EQ(run_vitrail("partition --bays 3 --domains 3 -q -o " + other).exit_code, 0);
    const std::string f = tmp("foreign");
    fs::remove_all(f);
    fs::copy(partition_dir(), f);
    fs::copy_file(other + "/sd_0002.vsm", f + "/sd_0002.vsm", fs::copy_options::overwrite_existing);
    r = run_vitrail("render " + f + " " + kImage + " -o " + tmp("f.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("another partition or scene"), std::string::npos) << r.err;
    // A directory file cut short.
    const std::string j = tmp("badjson");
    fs::remove_all(j);
    fs::copy(partition_dir(), j);
    const std::string text = slurp(j + "/partition.json");
    std::ofstream(j + "/partition.json") << text.substr(0, text.size() / 2);
    r = run_vitrail("render " + j + " " + kImage + " -o " + tmp("j.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("partition.json"), std::string::npos) << r.err;
}

// ---------------------------------------------------------------- MPI

std::string mpirun(int ranks) { return test::mpirun_vitrail(ranks, 120); }

TEST(DdmCli, MpiRanksGiveTheSameImage) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string& ref = reference_image();
    for (int R : {2, 4}) {
        const std::string out = tmp("mpi" + std::to_string(R) + ".exr");
        fs::remove(out);
        const std::string log = tmp("mpi.log");
        const int rc = shell(mpirun(R) + "render " + partition_dir() + " " + kImageBase + " --threads 1 --stats " +
                             tmp("mpi.json") + " -o " + out + " >" + log + " 2>&1");
        ASSERT_EQ(rc, 0) << slurp(log);
        EXPECT_TRUE(slurp(out) == ref) << "R=" << R;
        const auto st = nlohmann::json::parse(slurp(tmp("mpi.json")));
        EXPECT_EQ(st["ddm"]["ranks"], R);
        EXPECT_GT(st["ddm"]["inter_rank_records"].get<double>(), 0);
        EXPECT_EQ(st["ddm"]["records_created"], st["ddm"]["records_retired"]);  // conservation over ranks
        EXPECT_EQ(st["ddm"]["per_rank"].size(), static_cast<size_t>(R));
    }
}

TEST(DdmCli, PhotonIntegratorsAreDecomposedInThreadsAndUnderMpi) {
    // sppm (3 passes) and photon (final gathering) on the nave: --domains 3, the partition
    // folder, and 2 or 4 ranks give the one-domain image byte for byte.
    const std::string photon = " --photons 20000 --passes 3 --final-gather 2";
    for (const char* integ : {"sppm", "photon"}) {
        const std::string opts = kImageBase + " --integrator " + integ + photon;
        const std::string ref = tmp(std::string("pref_") + integ + ".exr");
        auto r = run_vitrail("render " + opts + " --threads 2 --stats " + tmp("pref.json") + " -o " + ref);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto st_ref = nlohmann::json::parse(slurp(tmp("pref.json")));
        EXPECT_GT(st_ref["photons_stored_global"].get<double>(), 0);
        r = run_vitrail("render --domains 3 " + opts + " --threads 2 -o " + tmp("pk3.exr"));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(slurp(tmp("pk3.exr")) == slurp(ref)) << integ << " --domains 3";
        r = run_vitrail("render " + partition_dir() + " " + opts + " --threads 2 --stats " + tmp("pdir.json") + " -o " +
                        tmp("pdir.exr"));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(slurp(tmp("pdir.exr")) == slurp(ref)) << integ << " partition folder";
        const auto st = nlohmann::json::parse(slurp(tmp("pdir.json")));
        EXPECT_EQ(st["photons_stored_global"], st_ref["photons_stored_global"]);
        EXPECT_GT(st["ddm"]["photon_ghosts"].get<double>(), 0);
        if (!have_mpirun()) continue;
        for (int R : {2, 4}) {
            const std::string out = tmp(std::string("pmpi_") + integ + std::to_string(R) + ".exr");
            fs::remove(out);
            const std::string log = tmp("pmpi.log");
            const int rc = shell(mpirun(R) + "render " + partition_dir() + " " + opts + " --threads 1 --stats " +
                                 tmp("pmpi.json") + " -o " + out + " >" + log + " 2>&1");
            ASSERT_EQ(rc, 0) << slurp(log);
            EXPECT_TRUE(slurp(out) == slurp(ref)) << integ << " R=" << R;
            const auto sm = nlohmann::json::parse(slurp(tmp("pmpi.json")));
            EXPECT_EQ(sm["ddm"]["records_created"], sm["ddm"]["records_retired"]) << integ << " R=" << R;
            EXPECT_EQ(sm["photons_stored_global"], st_ref["photons_stored_global"]);
            EXPECT_EQ(sm["rays"], st_ref["rays"]) << integ << " R=" << R;
        }
    }
}

TEST(DdmCli, CausticsUnderAGlassBlockAreIdenticalUnderMpi) {
    // examples/dielectric.json: sunlight refracted by a BK7 block makes caustics on the floor.
    // Paths and photons cross the block (dispersion: the hero wavelength only) and are handed
    // over; the block stands on the floor (coincident faces: the tie-break of geometry/accel).
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string scene = (fs::path(test::test_data("")) / ".." / ".." / "examples" / "dielectric.json").string();
    for (const char* integ : {"direct", "path", "photon", "sppm"}) {
        const bool photons = std::string(integ) == "photon" || std::string(integ) == "sppm";
        const std::string opts = " --width 40 --height 30 --spp 2 -q --integrator " + std::string(integ) +
                                 (photons ? " --photons 20000 --passes 2 --gather-radius 0.05" : "");
        const std::string ref = tmp(std::string("cref_") + integ + ".exr");
        auto r =
            run_vitrail("render '" + scene + "'" + opts + " --threads 2 --stats " + tmp("cref.json") + " -o " + ref);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto st = nlohmann::json::parse(slurp(tmp("cref.json")));
        if (photons) {
            EXPECT_GT(
                st[std::string(integ) == "photon" ? "photons_stored_caustic" : "photons_stored_global"].get<double>(),
                0);
        }
        for (int R : {2, 4}) {
            const std::string out = tmp(std::string("cmpi_") + integ + std::to_string(R) + ".exr");
            fs::remove(out);
            const std::string log = tmp("cmpi.log");
            const int rc = shell(mpirun(R) + "render '" + scene + "' --domains 5" + opts + " --threads 1 -o " + out +
                                 " >" + log + " 2>&1");
            ASSERT_EQ(rc, 0) << slurp(log);
            EXPECT_TRUE(slurp(out) == slurp(ref)) << integ << " R=" << R;
        }
    }
}

TEST(DdmCli, RankKilledMidRenderEndsTheJobQuickly) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    // In both exchange modes (docs/ddm.md "Exchange between ranks"): the asynchronous ranks
    // poll non-blocking messages and termination waves, the bulk ones wait in collectives.
    for (const std::string mode : {"async", "bulk"}) {
        const std::string log = tmp("kill_" + mode + ".log");
        // A render long enough to be killed in the middle; rank 1 (a child of mpirun) gets SIGKILL.
        const std::string script =
            mpirun(2) + "render " + partition_dir() + " --width 200 --height 150 --spp 512 -q --threads 1 --exchange " +
            mode + " -o " + tmp("killed.exr") + " >" + log +
            " 2>&1 & MP=$!; sleep 2; "
            "K=$(pgrep -P $MP | while read p; do pgrep -P $p; echo $p; done | xargs -r ps -o pid=,comm= -p | "
            "awk '$2==\"vitrail\"{print $1}' | tail -1); "
            "[ -n \"$K\" ] || { echo no-rank-found >>" +
            log +
            "; kill $MP; exit 3; }; "
            "kill -9 $K; T0=$(date +%s%N); wait $MP; RC=$?; T1=$(date +%s%N); "
            "echo \"rc=$RC ms=$(( (T1 - T0) / 1000000 ))\" >>" +
            log;
        const int rc = test::bash(script);
        const std::string text = slurp(log);
        ASSERT_EQ(rc, 0) << mode << "\n" << text;
        const auto pos = text.find("rc=");
        ASSERT_NE(pos, std::string::npos) << mode << "\n" << text;
        int job_rc = -1, ms = -1;
        std::sscanf(text.c_str() + pos, "rc=%d ms=%d", &job_rc, &ms);
        EXPECT_NE(job_rc, 0) << mode << "\n" << text;
        EXPECT_LT(ms, 10000) << mode << "\n" << text;
        EXPECT_NE(text.find("signal 9"), std::string::npos) << mode << "\n" << text;  // mpirun names the dead rank
    }
}

}  // namespace
}  // namespace vitrail
