// Owners of the sub-domains under MPI (ddm/owners.h, docs/ddm.md "Owners"): the greedy LPT map
// (known costs give known owners, ties by index and rank, the mean + largest-cost bound, the
// same map on every call), and end to end under mpirun with 2 and 4 ranks: owners chosen by cost
// (they do change; a hot sub-domain gets two owners) give the one-domain image byte for byte
// for path, photon and sppm, with a partition folder (a new owner reads the sub-model) and with
// --domains K (every rank keeps every sub-model), records conserved, the pilot's records too.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>

#include <nlohmann/json.hpp>

#include "vitrail/ddm/owners.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;

TEST(Owners, RoundRobinIsKModuloRanks) {
    EXPECT_EQ(ddm::round_robin_owners(5, 3).first, (std::vector<int>{0, 1, 2, 0, 1}));
    EXPECT_EQ(ddm::round_robin_owners(5, 3).second, (std::vector<int>(5, -1)));
    EXPECT_EQ(ddm::round_robin_owners(2, 4).first, (std::vector<int>{0, 1}));
}

TEST(Owners, LptGivesKnownOwners) {
    // 10 -> r0; 9 -> r1; 8 -> r1 (9 < 10); 7 -> r0 (10 < 17); 6 -> r0 (17 = 17: lower rank);
    // 5 -> r1 (17 < 23). Loads 23 and 22.
    const std::vector<double> c{10, 9, 8, 7, 6, 5};
    const ddm::OwnerMap o = ddm::balanced_owners(c, 2);
    EXPECT_EQ(o.first, (std::vector<int>{0, 1, 1, 0, 0, 1}));
    EXPECT_EQ(o.second, (std::vector<int>(6, -1)));  // none costlier than a rank's share
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(c, o, 2), 23.0 / 22.5);
    // Round-robin on the same costs: 10 + 8 + 6 = 24 against 21.
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(c, ddm::round_robin_owners(6, 2), 2), 24.0 / 22.5);
    // Equal costs: by index, to the least-loaded rank with fewest sub-domains, lowest first.
    EXPECT_EQ(ddm::balanced_owners(std::vector<double>{1, 1, 1, 1, 1}, 2).first, (std::vector<int>{0, 1, 0, 1, 0}));
    // A sub-domain costlier than all others together: without split alone on its rank; split,
    // its halves (50 each) on ranks 0 and 1, then 1 -> r0 (50 = 50, one sub-domain each: lower
    // rank), 1 -> r1, 1 -> r0.
    const std::vector<double> hot{1, 1, 100, 1};
    EXPECT_EQ(ddm::balanced_owners(hot, 2, false).first, (std::vector<int>{1, 1, 0, 1}));
    const ddm::OwnerMap h = ddm::balanced_owners(hot, 2);
    EXPECT_EQ(h.first, (std::vector<int>{0, 1, 0, 0}));
    EXPECT_EQ(h.second, (std::vector<int>{-1, -1, 1, -1}));
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(hot, h, 2), 52.0 / 51.5);
    EXPECT_TRUE(h.owns(2, 0) && h.owns(2, 1) && !h.owns(0, 1));
    EXPECT_EQ(h.owned(0), 3);
    EXPECT_EQ(h.owned(1), 2);
    // The records handed to the split sub-domain go to both owners, half each, the same way
    // whoever asks.
    int to_second = 0;
    for (uint32_t p = 0; p < 4000; ++p) {
        const int r = h.pick(2, p, p % 7, 0);
        ASSERT_TRUE(r == 0 || r == 1);
        ASSERT_EQ(r, h.pick(2, p, p % 7, 0));
        to_second += r;
        ASSERT_EQ(h.pick(0, p, 0, 0), 0);  // one owner: always it
    }
    EXPECT_NEAR(to_second, 2000, 200);
    // No cost known: round-robin, imbalance reads 1.
    const ddm::OwnerMap z = ddm::balanced_owners(std::vector<double>{0, 0, 0}, 4);
    EXPECT_EQ(z.first, (std::vector<int>{0, 1, 2}));
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(std::vector<double>{0, 0, 0}, z, 4), 1.0);
}

TEST(Owners, AMemoryCapKeepsEachRanksSubModelsWithinIt) {
    // Costs 8, 1 x 7 on 4 ranks, every sub-model 10 bytes. Uncapped, LPT gives r0 the 8 and
    // r1 three of the 1s (30 bytes); capped at 20 bytes, r1's third goes to r0 (load 8, one
    // sub-model), the only rank with room.
    const std::vector<double> c{8, 1, 1, 1, 1, 1, 1, 1};
    const std::vector<int64_t> b(8, 10);
    const ddm::OwnerMap free = ddm::balanced_owners(c, 4, false);
    EXPECT_EQ(free.first, (std::vector<int>{0, 1, 2, 3, 1, 2, 3, 1}));
    EXPECT_EQ(ddm::owner_max_bytes(b, free, 4), 30);
    const ddm::OwnerMap capped = ddm::balanced_owners(c, 4, false, b, 20);
    EXPECT_EQ(capped.first, (std::vector<int>{0, 1, 2, 3, 1, 2, 3, 0}));
    EXPECT_EQ(ddm::owner_max_bytes(b, capped, 4), 20);
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(c, capped, 4), 9.0 / 3.75);  // r0 had the 8 anyway
    // Without a cap the bytes change nothing.
    EXPECT_EQ(ddm::balanced_owners(c, 4, false, b, 0), free);
    // A cap below what the sub-models need: each goes to the rank holding fewest bytes, so
    // they spread two per rank, the least the largest can be (20).
    const ddm::OwnerMap tight = ddm::balanced_owners(c, 4, false, b, 15);
    EXPECT_EQ(ddm::owner_max_bytes(b, tight, 4), 20);
    for (int r = 0; r < 4; ++r) EXPECT_EQ(tight.owned(r), 2) << r;
    // A hot sub-domain is split only where its second copy fits: with room for one sub-model
    // per rank beyond the hot one's, its second half joins the first owner.
    const std::vector<double> hot{1, 1, 100, 1};
    const std::vector<int64_t> hb{10, 10, 10, 10};
    const ddm::OwnerMap split = ddm::balanced_owners(hot, 2, true, hb, 30);
    EXPECT_EQ(split.second, (std::vector<int>{-1, -1, 1, -1}));  // 10 + 10 + 10 fits 30 on each
    EXPECT_LE(ddm::owner_max_bytes(hb, split, 2), 30);
    const ddm::OwnerMap whole = ddm::balanced_owners(hot, 2, true, hb, 20);
    EXPECT_EQ(whole.second, (std::vector<int>(4, -1)));
    EXPECT_EQ(ddm::owner_max_bytes(hb, whole, 2), 20);
    EXPECT_THROW(ddm::balanced_owners(c, 4, false, std::vector<int64_t>{1, 2}, 20), std::invalid_argument);
}

TEST(Owners, LptIsWithinItsBoundAndDeterministic) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const int K = 1 + static_cast<int>(rng() % 40), R = 1 + static_cast<int>(rng() % 8);
        std::vector<double> c(K);
        // Skewed costs as on the nave (a hot end, a cheap far end), some equal.
        for (int k = 0; k < K; ++k) c[k] = std::floor(std::exp(std::uniform_real_distribution<double>(0, 6)(rng)));
        const double sum = std::accumulate(c.begin(), c.end(), 0.0);
        for (bool split : {false, true}) {
            const ddm::OwnerMap o = ddm::balanced_owners(c, R, split);
            ASSERT_EQ(o, ddm::balanced_owners(c, R, split));  // the same map on every rank
            std::vector<double> load(R, 0.0);
            double max_item = 0;
            for (int k = 0; k < K; ++k) {
                ASSERT_GE(o.first[k], 0);
                ASSERT_LT(o.first[k], R);
                ASSERT_LT(o.second[k], R);
                ASSERT_NE(o.first[k], o.second[k]);
                if (!split) {
                    ASSERT_EQ(o.second[k], -1);
                }
                // Split exactly the sub-domains costlier than a rank's share.
                ASSERT_EQ(o.second[k] >= 0, split && R > 1 && c[k] > sum / R) << k;
                const double item = o.second[k] >= 0 ? c[k] / 2 : c[k];
                load[o.first[k]] += item;
                if (o.second[k] >= 0) load[o.second[k]] += item;
                max_item = std::max(max_item, item);
            }
            const double max_load = *std::max_element(load.begin(), load.end());
            EXPECT_LE(max_load, sum / R + max_item + 1e-9) << "K=" << K << " R=" << R;
            EXPECT_NEAR(ddm::owner_imbalance(c, o, R), sum > 0 ? max_load / (sum / R) : 1.0, 1e-9);
        }
        const ddm::OwnerMap o = ddm::balanced_owners(c, R, false);
        // LPT <= 4/3 of the best assignment, which is no worse than round-robin.
        EXPECT_LE(ddm::owner_imbalance(c, o, R), ddm::owner_imbalance(c, ddm::round_robin_owners(K, R), R) * (4.0 / 3.0) + 1e-9);
    }
}

// ---------------------------------------------------------------- under mpirun

bool have_mpirun() { return std::system("command -v mpirun >/dev/null 2>&1") == 0; }

int shell(const std::string& cmd) {
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string tmp(const std::string& name) {
    return test::temp_dir() + "/owners_" + std::to_string(::getpid()) + "_" + name;
}

std::string mpirun(int ranks) {
    return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
           "timeout 120 mpirun --allow-run-as-root --oversubscribe --bind-to none -np " +
           std::to_string(ranks) + " '" + test::vitrail_exe() + "' ";
}

TEST(Owners, CostOwnersGiveTheOneDomainImageUnderMpi) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    if (!fs::exists(test::vitrail_exe())) GTEST_SKIP() << "vitrail executable not built";
    const std::string part = tmp("part8");
    fs::remove_all(part);
    auto r = test::run_vitrail("partition --bays 3 --domains 8 -o " + part);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string base = "--bays 3 --width 48 --height 32 -q";
    int split_runs = 0;  // runs where a hot sub-domain had two owners
    for (const std::string& integ : {"path", "photon", "sppm"}) {
        const std::string opts = base + " --integrator " + integ +
                                 (integ == "path" ? " --spp 4" : " --spp 2 --photons 20000 --passes 2 --final-gather 2");
        const std::string ref = tmp("ref_" + integ + ".exr");
        r = test::run_vitrail("render " + opts + " --threads 2 -o " + ref);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        for (int R : {2, 4}) {
            for (const std::string& scene : {part, std::string("--domains 8")}) {
                const std::string out = tmp("mpi.exr"), stats = tmp("mpi.json"), log = tmp("mpi.log");
                fs::remove(out);
                const int rc = shell(mpirun(R) + "render " + (scene == part ? part : std::string()) + " " + opts +
                                     (scene == part ? "" : " " + scene) + " --threads 1 --stats " + stats + " -o " +
                                     out + " >" + log + " 2>&1");
                const std::string what = integ + " R=" + std::to_string(R) + " " + scene;
                ASSERT_EQ(rc, 0) << what << "\n" << test::slurp(log);
                EXPECT_TRUE(test::slurp(out) == test::slurp(ref)) << what;
                const auto d = nlohmann::json::parse(test::slurp(stats))["ddm"];
                EXPECT_EQ(d["owner_policy"], "cost") << what;
                EXPECT_GE(d["owner_changes"].get<int>(), 1) << what;  // the owners did move
                EXPECT_EQ(d["owners"].size(), 8u) << what;
                EXPECT_EQ(d["second_owners"].size(), 8u) << what;
                EXPECT_EQ(d["records_created"], d["records_retired"]) << what;
                EXPECT_GT(d["pilot"]["records_created"].get<double>(), 0) << what;
                EXPECT_EQ(d["pilot"]["records_created"], d["pilot"]["records_retired"]) << what;
                int owned = 0, split = 0;
                for (const auto& pr : d["per_rank"]) owned += pr["sub_domains"].get<int>();
                for (const auto& s : d["second_owners"]) split += s.get<int>() >= 0 ? 1 : 0;
                EXPECT_EQ(owned, 8 + split) << what;  // one owner each, two for a split one
                split_runs += split > 0 ? 1 : 0;
            }
        }
    }
    // The costs are counts (deterministic): at R = 4 the camera's sub-domain is split for path
    // and photon on this nave, so the two-owner routing and maps are part of the check.
    EXPECT_GE(split_runs, 2);
}

TEST(Owners, UnderAMemoryBudgetCostOwnersHoldNoMoreThanIt) {
    // 8 sub-models of about 0.95 MiB; 4 ranks with 2 MiB each hold two each, and the camera's
    // hot sub-domain, split without a budget, cannot get a second copy (4 x 2 MiB leaves less
    // than a sub-model of room). The image is the one-domain image all the same.
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    if (!fs::exists(test::vitrail_exe())) GTEST_SKIP() << "vitrail executable not built";
    const std::string part = tmp("part8_budget");
    fs::remove_all(part);
    auto r = test::run_vitrail("partition --bays 3 --domains 8 -o " + part);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string opts = "--bays 3 --width 48 --height 32 -q --spp 4";
    const std::string ref = tmp("budget_ref.exr"), out = tmp("budget.exr"), stats = tmp("budget.json"),
                      log = tmp("budget.log");
    r = test::run_vitrail("render " + opts + " --threads 2 -o " + ref);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const int rc = shell(mpirun(4) + "render " + part + " " + opts + " --memory-budget 2 --threads 1 --stats " + stats +
                         " -o " + out + " >" + log + " 2>&1");
    ASSERT_EQ(rc, 0) << test::slurp(log);
    EXPECT_TRUE(test::slurp(out) == test::slurp(ref));
    const auto d = nlohmann::json::parse(test::slurp(stats))["ddm"];
    EXPECT_GE(d["owner_changes"].get<int>(), 1);  // by cost, not round-robin
    EXPECT_LE(d["owner_max_resident_bytes"].get<double>(), 2.0 * 1048576);
    EXPECT_EQ(d["second_owners"], nlohmann::json(std::vector<int>(8, -1)));
    for (const auto& pr : d["per_rank"]) EXPECT_EQ(pr["sub_domains"].get<int>(), 2);
}

TEST(Owners, RoundRobinOwnersStayAndBadPolicyIsAnInputError) {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    if (!fs::exists(test::vitrail_exe())) GTEST_SKIP() << "vitrail executable not built";
    const std::string opts = "--bays 2 --width 40 --height 30 --spp 2 -q --domains 3";
    const std::string ref = tmp("rr_ref.exr"), out = tmp("rr.exr"), stats = tmp("rr.json"), log = tmp("rr.log");
    auto r = test::run_vitrail("render " + opts + " --threads 2 -o " + ref);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const int rc = shell(mpirun(2) + "render " + opts + " --owners round-robin --threads 1 --stats " + stats +
                         " -o " + out + " >" + log + " 2>&1");
    ASSERT_EQ(rc, 0) << test::slurp(log);
    EXPECT_TRUE(test::slurp(out) == test::slurp(ref));
    const auto d = nlohmann::json::parse(test::slurp(stats))["ddm"];
    EXPECT_EQ(d["owner_policy"], "round-robin");
    EXPECT_EQ(d["owner_changes"], 0);
    EXPECT_EQ(d["owners"], nlohmann::json::parse("[0, 1, 0]"));
    EXPECT_EQ(d["pilot"]["records_created"], 0);
    r = test::run_vitrail("render " + opts + " --owners fastest -o " + tmp("bad.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--owners"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp("bad.exr")));
}

}  // namespace
}  // namespace vitrail
