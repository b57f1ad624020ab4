// The record exchange between MPI ranks (docs/ddm.md "Exchange between ranks"), end to end
// under mpirun: the asynchronous mode (batches sent as they fill, the end found by waves of
// counters), the bulk-synchronous mode and one process give the same image byte for byte for
// every integrator at 2 and 4 ranks; every record generated is retired once, also when the
// window lets one record at a time be in flight to a rank (then every message is one record);
// ranks that own no sub-domain and generate no work still end; bad values are one line, exit 2.
#include <gtest/gtest.h>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;

using test::have_mpirun;

struct Job {
    int rc = -1;
    std::string image, log;
    nlohmann::json ddm;
};

// `vitrail render opts` under mpirun with R ranks, one thread each.
Job mpi_render(const std::string& dir, int R, const std::string& opts) {
    const std::string out = dir + "/mpi.exr", stats = dir + "/mpi.json", log = dir + "/mpi.log";
    fs::remove(out);
    fs::remove(stats);
    Job j;
    j.rc = test::shell(test::mpirun_vitrail(R, 120) + "render " + opts + " --threads 1 --stats " + stats + " -o " + out + " >" + log + " 2>&1");
    j.log = test::slurp(log);
    j.image = test::slurp(out);
    if (j.rc == 0) j.ddm = nlohmann::json::parse(test::slurp(stats))["ddm"];
    return j;
}

std::string one_domain(const std::string& dir, const std::string& opts) {
    const std::string ref = dir + "/ref.exr";
    const auto r = test::run_vitrail("render " + opts + " --threads 2 -o " + ref);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return test::slurp(ref);
}

double per_rank_sum(const nlohmann::json& d, const char* key) {
    double s = 0;
    for (const auto& r : d["per_rank"]) s += r[key].get<double>();
    return s;
}

TEST(ExchangeCli, AsyncBulkAndOneProcessGiveTheSameImageForEveryIntegrator) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string dir = test::test_case_dir("exchange");
    const std::string base = "--bays 3 --width 48 --height 32 -q";
    for (const std::string integ : {"direct", "path", "photon", "sppm"}) {
        const std::string opts =
            base + " --integrator " + integ +
            (integ == "photon" || integ == "sppm" ? " --spp 2 --photons 20000 --passes 2 --final-gather 2" : " --spp 4");
        const std::string ref = one_domain(dir, opts);
        ASSERT_FALSE(ref.empty());
        for (int R : {2, 4}) {
            for (const std::string mode : {"async", "bulk"}) {
                const std::string what = integ + " R=" + std::to_string(R) + " " + mode;
                const Job j = mpi_render(dir, R, opts + " --domains 6 --exchange " + mode);
                ASSERT_EQ(j.rc, 0) << what << "\n" << j.log;
                EXPECT_TRUE(j.image == ref) << what;
                EXPECT_EQ(j.ddm["mode"], mode == "async" ? "mpi-asynchronous" : "mpi-bulk-synchronous") << what;
                EXPECT_EQ(j.ddm["records_created"], j.ddm["records_retired"]) << what;
                EXPECT_GT(j.ddm["records_created"].get<double>(), 0) << what;
                EXPECT_EQ(j.ddm["stuck_rays"], 0) << what;
                // Records did cross between ranks, in messages only in the asynchronous mode.
                EXPECT_GT(per_rank_sum(j.ddm, "records_sent"), 0) << what;
                EXPECT_EQ(per_rank_sum(j.ddm, "records_sent"), per_rank_sum(j.ddm, "records_received")) << what;
                if (mode == "async") {
                    EXPECT_GT(per_rank_sum(j.ddm, "messages_sent"), 0) << what;
                    EXPECT_EQ(per_rank_sum(j.ddm, "messages_sent"), per_rank_sum(j.ddm, "messages_received")) << what;
                    EXPECT_GE(j.ddm["termination_waves"].get<int>(), 2) << what;  // the last two agree
                } else {
                    EXPECT_EQ(per_rank_sum(j.ddm, "messages_sent"), 0) << what;
                    EXPECT_GE(j.ddm["rounds"].get<int>(), 2) << what;
                }
            }
        }
    }
}

TEST(ExchangeCli, OneRecordInFlightPerRankConservesEveryRecord) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string dir = test::test_case_dir("exchange");
    for (const std::string integ : {"path", "sppm"}) {
        const std::string opts = "--bays 2 --width 32 --height 24 -q --integrator " + integ +
                                 (integ == "sppm" ? " --spp 1 --photons 4000 --passes 2" : " --spp 2");
        const std::string ref = one_domain(dir, opts);
        // 0.1 KiB: room for one 96-byte record, so every message carries one record and a
        // rank waits for each to be received before it sends the next to the same rank. Owners
        // round-robin: no pilot run, whose messages would count but not its records.
        for (const std::string window : {"0.1", "1"}) {
            const std::string what = integ + " window " + window + " KiB";
            const Job j = mpi_render(dir, 3, opts + " --domains 5 --owners round-robin --exchange-window " + window);
            ASSERT_EQ(j.rc, 0) << what << "\n" << j.log;
            EXPECT_TRUE(j.image == ref) << what;
            EXPECT_EQ(j.ddm["records_created"], j.ddm["records_retired"]) << what;
            const double records = per_rank_sum(j.ddm, "records_sent"), messages = per_rank_sum(j.ddm, "messages_sent");
            EXPECT_GT(records, 100) << what;
            if (window == "0.1")
                EXPECT_EQ(messages, records) << what;
            else
                EXPECT_GE(messages, records / 10) << what;  // ten records fit in 1 KiB
            EXPECT_EQ(per_rank_sum(j.ddm, "records_received"), records) << what;
        }
    }
}

TEST(ExchangeCli, RanksWithoutSubDomainsOrWorkEnd) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    const std::string dir = test::test_case_dir("exchange");
    // Two sub-domains round-robin over four ranks: ranks 2 and 3 own none. A 16 x 16 image is
    // one work item: only rank 0 generates camera paths.
    for (const std::string size : {"--width 48 --height 32", "--width 16 --height 16"}) {
        const std::string opts = "--bays 2 -q --spp 4 " + size;
        const std::string ref = one_domain(dir, opts);
        for (const std::string mode : {"async", "bulk"}) {
            const Job j = mpi_render(dir, 4, opts + " --domains 2 --owners round-robin --exchange " + mode);
            ASSERT_EQ(j.rc, 0) << size << " " << mode << "\n" << j.log;
            EXPECT_TRUE(j.image == ref) << size << " " << mode;
            EXPECT_EQ(j.ddm["records_created"], j.ddm["records_retired"]);
            ASSERT_EQ(j.ddm["per_rank"].size(), 4u);
            EXPECT_EQ(j.ddm["per_rank"][2]["sub_domains"], 0);
            EXPECT_EQ(j.ddm["per_rank"][3]["sub_domains"], 0);
        }
    }
}

TEST(ExchangeCli, BadExchangeOptionsAreOneLineAndExitTwo) {
    const std::string dir = test::test_case_dir("exchange");
    const std::string out = dir + "/bad.exr";
    for (const std::string bad : {"--exchange fastest", "--exchange-window 0", "--exchange-window -4",
                                  "--exchange-window nan"}) {
        const auto r = test::run_vitrail("render --bays 2 --width 16 --height 16 --spp 1 -q --domains 2 " + bad +
                                         " -o " + out);
        EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
        EXPECT_NE(r.err.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out)) << bad;
    }
}

}  // namespace
}  // namespace vitrail
