// End-to-end tests of "the same options give the same image in every mode": the observer
// (--observer 2 or 10) crossed with every integrator (direct, path, photon, sppm), one domain
// or K sub-domains, and 2 MPI ranks. The 10 degree image must differ from the 2 degree one, and
// each must be byte-identical (EXR) in every mode: the one render driver builds the film, with
// the observer, whatever the backend (docs/architecture.md).
#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using test::have_mpirun;
using test::run_vitrail;
using test::slurp;

const std::string kImage = "--bays 2 --width 32 --height 24 --spp 2 -q --photons 4000 --passes 2 --final-gather 2";

std::string tmp(const std::string& name) { return test::scratch("modes", name); }

// The image of `integrator` with `observer` rendered with `mode` ("" one domain, "--domains 3",
// or "mpi": --domains 3 over 2 ranks).
std::string render(const std::string& integrator, int observer, const std::string& mode) {
    const std::string out =
        tmp(integrator + "_" + std::to_string(observer) + "_" + std::to_string(mode.size()) + ".exr");
    fs::remove(out);
    const std::string args =
        "render " + kImage + " --integrator " + integrator + " --observer " + std::to_string(observer) + " -o " + out;
    if (mode == "mpi") {
        const std::string log = tmp("mpi.log");
        const int rc = test::shell(test::mpirun_vitrail(2, 120) + args + " --domains 3 --threads 1 >" + log + " 2>&1");
        EXPECT_EQ(rc, 0) << slurp(log);
    } else {
        const auto r = run_vitrail(args + " --threads 2 " + mode);
        EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    const std::string img = slurp(out);
    EXPECT_FALSE(img.empty()) << integrator << " observer " << observer << " " << mode;
    return img;
}

void observer_holds_in_every_mode(const std::string& integrator) {
    const std::string two = render(integrator, 2, ""), ten = render(integrator, 10, "");
    EXPECT_NE(two, ten) << integrator << ": --observer 10 gave the --observer 2 image";
    EXPECT_TRUE(render(integrator, 2, "--domains 3") == two) << integrator << " --observer 2 --domains 3";
    EXPECT_TRUE(render(integrator, 10, "--domains 3") == ten) << integrator << " --observer 10 --domains 3";
    if (!have_mpirun()) return;  // the MPI column needs mpirun (installed with the build's MPI)
    EXPECT_TRUE(render(integrator, 2, "mpi") == two) << integrator << " --observer 2 under mpirun";
    EXPECT_TRUE(render(integrator, 10, "mpi") == ten) << integrator << " --observer 10 under mpirun";
}

TEST(ModesCli, ObserverHoldsForDirectInEveryMode) { observer_holds_in_every_mode("direct"); }
TEST(ModesCli, ObserverHoldsForPathInEveryMode) { observer_holds_in_every_mode("path"); }
TEST(ModesCli, ObserverHoldsForPhotonInEveryMode) { observer_holds_in_every_mode("photon"); }
TEST(ModesCli, ObserverHoldsForSppmInEveryMode) { observer_holds_in_every_mode("sppm"); }

TEST(ModesCli, IntegratorHelpListsTheFour) {
    const auto r = run_vitrail("render --help");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("direct | path | photon | sppm"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vitrail
