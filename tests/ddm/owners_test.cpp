// Owners of the sub-domains under MPI (ddm/owners.h, docs/ddm.md "Owners"): the greedy LPT map
// (known costs give known owners, ties by index and rank, the mean + largest-cost bound, the
// same map on every call), and end to end under mpirun with 2 and 4 ranks: owners chosen by cost
// (they do change) give the one-domain image byte for byte for path, photon and sppm, with
// a partition folder (a new owner reads the sub-model) and with --domains K (every rank keeps
// every sub-model), records conserved, the pilot's records too.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <nlohmann/json.hpp>

#include "vitrail/ddm/owners.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;

TEST(Owners, RoundRobinIsKModuloRanks) {
    EXPECT_EQ(ddm::round_robin_owners(5, 3), (std::vector<int>{0, 1, 2, 0, 1}));
    EXPECT_EQ(ddm::round_robin_owners(2, 4), (std::vector<int>{0, 1}));
}

TEST(Owners, LptGivesKnownOwners) {
    // 10 -> r0; 9 -> r1; 8 -> r1 (9 < 10); 7 -> r0 (10 < 17); 6 -> r0 (17 = 17: lower rank);
    // 5 -> r1 (17 < 23). Loads 23 and 22.
    const std::vector<double> c{10, 9, 8, 7, 6, 5};
    const std::vector<int> o = ddm::balanced_owners(c, 2);
    EXPECT_EQ(o, (std::vector<int>{0, 1, 1, 0, 0, 1}));
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(c, o, 2), 23.0 / 22.5);
    // Round-robin on the same costs: 10 + 8 + 6 = 24 against 21.
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(c, ddm::round_robin_owners(6, 2), 2), 24.0 / 22.5);
    // Equal costs: by index, to the least-loaded rank with fewest sub-domains, lowest first.
    EXPECT_EQ(ddm::balanced_owners(std::vector<double>{1, 1, 1, 1, 1}, 2), (std::vector<int>{0, 1, 0, 1, 0}));
    // A sub-domain costlier than all others together: alone on its rank.
    EXPECT_EQ(ddm::balanced_owners(std::vector<double>{1, 1, 100, 1}, 2), (std::vector<int>{1, 1, 0, 1}));
    // No cost known: round-robin, imbalance reads 1.
    EXPECT_EQ(ddm::balanced_owners(std::vector<double>{0, 0, 0}, 4), (std::vector<int>{0, 1, 2}));
    EXPECT_DOUBLE_EQ(ddm::owner_imbalance(std::vector<double>{0, 0, 0}, std::vector<int>{0, 1, 2}, 4), 1.0);
}

TEST(Owners, LptIsWithinItsBoundAndDeterministic) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const int K = 1 + static_cast<int>(rng() % 40), R = 1 + static_cast<int>(rng() % 8);
        std::vector<double> c(K);
        // Skewed costs as on the nave (a hot end, a cheap far end), some equal.
        for (int k = 0; k < K; ++k) c[k] = std::floor(std::exp(std::uniform_real_distribution<double>(0, 6)(rng)));
        const std::vector<int> o = ddm::balanced_owners(c, R);
        ASSERT_EQ(o, ddm::balanced_owners(c, R));  // the same map on every rank
        std::vector<double> load(R, 0.0);
        double sum = 0;
        for (int k = 0; k < K; ++k) {
            ASSERT_GE(o[k], 0);
            ASSERT_LT(o[k], R);
            load[o[k]] += c[k];
            sum += c[k];
        }
        const double max_load = *std::max_element(load.begin(), load.end());
        const double max_cost = *std::max_element(c.begin(), c.end());
        EXPECT_LE(max_load, sum / R + max_cost + 1e-9) << "K=" << K << " R=" << R;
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
    for (const std::string integ : {"path", "photon", "sppm"}) {
        const std::string opts = base + " --integrator " + integ +
                                 (integ == "path" ? " --spp 4" : " --spp 2 --photons 20000 --passes 2 --final-gather 2");
        const std::string ref = tmp("ref_" + integ + ".exr");
        r = test::run_vitrail("render " + opts + " --threads 2 -o " + ref);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        for (int R : {2, 4}) {
            for (const std::string scene : {part, std::string("--domains 8")}) {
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
                EXPECT_EQ(d["records_created"], d["records_retired"]) << what;
                EXPECT_GT(d["pilot"]["records_created"].get<double>(), 0) << what;
                EXPECT_EQ(d["pilot"]["records_created"], d["pilot"]["records_retired"]) << what;
                int owned = 0;
                for (const auto& pr : d["per_rank"]) owned += pr["sub_domains"].get<int>();
                EXPECT_EQ(owned, 8) << what;  // each sub-domain has one owner
            }
        }
    }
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
