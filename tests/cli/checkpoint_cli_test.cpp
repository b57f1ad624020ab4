// End-to-end tests of checkpoints (docs/architecture.md, "Checkpoints"): a render with
// --checkpoint stopped by SIGTERM (at a round boundary: the batch in flight is finished) or
// killed with SIGKILL at a random moment after its first checkpoint, then resumed with
// --resume, ends with the image of an uninterrupted render byte for byte — for path, photon and
// sppm, in one domain, with --domains 3 and under mpirun -np 2. The interrupted renders use
// camera rounds of one sample (--round-samples 1) and the references the automatic rounds, so
// the comparison also shows that round boundaries do not change the image. Bad checkpoints and
// conflicting options: one line naming them, exit 2, nothing left behind.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "support/cli.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;
using test::bash;
using test::have_mpirun;
using test::slurp;

std::string tmp(const std::string& name) { return test::scratch("ckpt", name); }

// What starts the executable in the scripts below: `prefix` (mpirun, under its timeout) or,
// for one process (""), timeout 120.
std::string launcher(const std::string& prefix) { return prefix.empty() ? "timeout 120" : prefix; }

// Small renders of the built-in nave, one thread per process. Long enough (rounds of one
// sample, over 0.5 s on an idle machine of this kind) that a kill up to 150 ms after the first
// checkpoint lands inside the render (at 24 spp an idle machine finished path and sppm first);
// the adaptive cases reach their targets after several rounds, below --spp.
const std::string kFrame = "--bays 1 --width 64 --height 48 --threads 1 -q";
const std::map<std::string, std::string> kIntegrators = {
    {"path", "--integrator path --spp 96"},
    {"photon", "--integrator photon --photons 3000 --final-gather 2 --spp 96"},
    {"sppm", "--integrator sppm --photons 1000 --spp 192"},
    // Adaptive sampling (docs/architecture.md, "Noise and adaptive sampling"): the decisions
    // depend on the round size, so the reference has the interrupted renders' rounds of one.
    {"path_adaptive", "--integrator path --spp 128 --noise-target 0.07"},
    {"photon_adaptive", "--integrator photon --photons 3000 --final-gather 2 --spp 256 --noise-target 0.055"},
};

// The uninterrupted image of an integrator (one domain, automatic rounds), made once.
std::string reference(const std::string& integrator) {
    static std::map<std::string, std::string> made;
    if (auto it = made.find(integrator); it != made.end()) return it->second;
    const std::string out = tmp("ref_" + integrator + ".exr");
    const std::string rounds = integrator.find("adaptive") != std::string::npos ? " --round-samples 1" : "";
    const auto r = test::run_vitrail("render " + kFrame + " " + kIntegrators.at(integrator) + rounds + " -o " + out);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return made[integrator] = out;
}

bool same_bytes(const std::string& a, const std::string& b) {
    const std::string x = slurp(a), y = slurp(b);
    return !x.empty() && x == y;
}

struct Stopped {
    int exit_code = -1;
    std::string err;
};

// Starts `prefix vitrail render ARGS` with --checkpoint `ckpt` at every round in the background,
// waits for the first checkpoint (at most 60 s), waits `delay_ms` more, sends `signal` to every
// vitrail process of the render (found by its output path: under mpirun, every rank, as a batch
// system's cancel does) and waits for the render to end (under timeout 120).
Stopped start_and_signal(const std::string& prefix, const std::string& args, const std::string& out,
                         const std::string& ckpt, const std::string& signal, int delay_ms) {
    const std::string log = out + ".log", rc = out + ".rc";
    fs::remove(ckpt);
    fs::remove(out);
    fs::remove(rc);
    const std::string script = fmt::format(
        "{} '{}' render {} --round-samples 1 --checkpoint '{}' --checkpoint-every 0 -o '{}' "
        "2>'{}' >/dev/null & P=$!; "
        "for i in $(seq 3000); do [ -e '{}' ] && break; sleep 0.02; done; sleep {}; "
        "K=$(pgrep -f -- '{}' | while read p; do [ \"$(ps -o comm= -p $p)\" = vitrail ] && echo $p; done); "
        "[ -n \"$K\" ] && kill -{} $K; wait $P; echo $? >'{}'",
        launcher(prefix), test::vitrail_exe(), args, ckpt, out, log, ckpt, delay_ms / 1000.0, out, signal, rc);
    bash(script);
    return {std::atoi(slurp(rc).c_str()), slurp(log)};
}

test::RunResult resume(const std::string& prefix, const std::string& ckpt) {
    if (prefix.empty()) return test::run_vitrail("render --resume " + ckpt);
    const std::string err = ckpt + ".resume.log";
    const int code = bash(fmt::format("{} '{}' render --resume '{}' >/dev/null 2>'{}'", launcher(prefix),
                                      test::vitrail_exe(), ckpt, err));
    return {code, "", slurp(err)};
}

struct Case {
    std::string integrator;
    std::string mode;  // one, domains3, mpi2
};

std::string prefix_of(const Case& c) { return c.mode == "mpi2" ? test::mpirun(2, 120) : ""; }
std::string args_of(const Case& c) {
    return kFrame + " " + kIntegrators.at(c.integrator) + (c.mode == "domains3" ? " --domains 3" : "");
}

class CheckpointCli : public ::testing::TestWithParam<Case> {
protected:
    void SetUp() override {
        if (GetParam().mode == "mpi2" && !have_mpirun()) GTEST_SKIP() << "mpirun not found: MPI tests skipped";
    }
    std::string name(const std::string& what) const {
        return tmp(GetParam().integrator + "_" + GetParam().mode + "_" + what);
    }
};

TEST_P(CheckpointCli, SigtermWritesTheImageAndACheckpointAndResumeFinishesBitIdentical) {
    const Case c = GetParam();
    const std::string ref = reference(c.integrator);
    const std::string out = name("term.exr"), ckpt = name("term.ckpt");
    const Stopped s = start_and_signal(prefix_of(c), args_of(c), out, ckpt, "TERM", 0);
    ASSERT_EQ(s.exit_code, 143) << s.err;  // 128 + SIGTERM
    // One line naming the image so far and the checkpoint.
    EXPECT_NE(s.err.find("interrupted by signal 15: wrote the image of"), std::string::npos) << s.err;
    EXPECT_NE(s.err.find(out + " and a checkpoint to " + ckpt), std::string::npos) << s.err;
    ASSERT_TRUE(fs::exists(ckpt)) << s.err;
    ASSERT_TRUE(fs::exists(out)) << s.err;
    EXPECT_FALSE(same_bytes(out, ref)) << "the render was not interrupted";
    const auto r = resume(prefix_of(c), ckpt);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(same_bytes(out, ref)) << "resumed image differs from the uninterrupted render\n" << r.err;
    EXPECT_FALSE(fs::exists(ckpt)) << "a complete render removes its checkpoint";
}

TEST_P(CheckpointCli, KillDashNineAtARandomMomentThenResumeFinishesBitIdentical) {
    const Case c = GetParam();
    const std::string ref = reference(c.integrator);
    const std::string out = name("kill.exr"), ckpt = name("kill.ckpt");
    const int delay_ms = static_cast<int>(std::random_device{}() % 150);
    const Stopped s = start_and_signal(prefix_of(c), args_of(c), out, ckpt, "KILL", delay_ms);
    ASSERT_NE(s.exit_code, 0) << "the render ended before it was killed (" << delay_ms << " ms)\n" << s.err;
    ASSERT_NE(s.exit_code, 124) << "timed out\n" << s.err;
    ASSERT_TRUE(fs::exists(ckpt)) << s.err;
    EXPECT_FALSE(fs::exists(out)) << "a killed render leaves no image";
    // Nothing but the checkpoint beside it: no temporary of an interrupted write, but for the one
    // a kill between its link and its rename leaves (core/paths.h: two system calls), which the
    // resumed render removes.
    auto temporaries = [&] {
        int n = 0;
        for (const auto& e : fs::directory_iterator(fs::path(ckpt).parent_path()))
            n += e.path().filename().string().find(fs::path(ckpt).filename().string() + ".") == 0 &&
                 e.path().extension() != ".log";
        return n;
    };
    EXPECT_LE(temporaries(), 1);
    const auto r = resume(prefix_of(c), ckpt);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(same_bytes(out, ref)) << "resumed image differs (killed after " << delay_ms << " ms)\n" << r.err;
    EXPECT_EQ(temporaries(), 0);
}

INSTANTIATE_TEST_SUITE_P(Modes, CheckpointCli,
                         ::testing::Values(Case{"path", "one"}, Case{"photon", "one"}, Case{"sppm", "one"},
                                           Case{"path", "domains3"}, Case{"photon", "domains3"},
                                           Case{"sppm", "domains3"}, Case{"path", "mpi2"}, Case{"photon", "mpi2"},
                                           Case{"sppm", "mpi2"}, Case{"path_adaptive", "one"},
                                           Case{"photon_adaptive", "one"}, Case{"path_adaptive", "domains3"},
                                           Case{"path_adaptive", "mpi2"}),
                         [](const auto& info) { return info.param.integrator + "_" + info.param.mode; });

// Round boundaries do not change the image: 1, 5 and the automatic samples per round.
TEST(CheckpointCliRounds, TheImageDoesNotDependOnTheRoundSize) {
    const std::string ref = reference("path");
    for (int n : {1, 5}) {
        const std::string out = tmp(fmt::format("rounds{}.exr", n));
        const auto r = test::run_vitrail(
            fmt::format("render {} {} --round-samples {} -o {}", kFrame, kIntegrators.at("path"), n, out));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(same_bytes(out, ref)) << n << " samples per round";
    }
}

// ---- Bad checkpoints and options: one line naming them, exit 2, nothing left behind.

// A checkpoint of an interrupted render of `scene_args` (SIGTERM after the first checkpoint;
// many samples, so that it is not done by then).
std::string interrupted_checkpoint(const std::string& tag, const std::string& scene_args) {
    const std::string out = tmp(tag + ".exr"), ckpt = tmp(tag + ".ckpt");
    const Stopped s = start_and_signal("", scene_args, out, ckpt, "TERM", 0);
    EXPECT_EQ(s.exit_code, 143) << s.err;
    EXPECT_TRUE(fs::exists(ckpt)) << s.err;
    fs::remove(out);
    return ckpt;
}

int lines(const std::string& text) {
    int n = 0;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) n += !l.empty();
    return n;
}

// `vitrail ARGS` must exit 2 with one line containing `needle`, and write no `out`.
void expect_refused(const std::string& args, const std::string& needle, const std::string& out) {
    fs::remove(out);
    const auto r = test::run_vitrail(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args << ": " << out << " left behind";
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

TEST(CheckpointCliMalformed, BadCheckpointsAreRefusedWithOneLine) {
    const std::string ckpt = interrupted_checkpoint("bad", kFrame + " --integrator path --spp 4096");
    const std::string good = slurp(ckpt);
    ASSERT_GT(good.size(), 100u);
    const std::string out = tmp("bad.exr");  // the output path stored in the checkpoint
    const std::string f = tmp("variant.ckpt");
    // Truncated anywhere: in the header, in the payload, by one byte.
    for (size_t keep : {size_t(0), size_t(4), size_t(12), size_t(40), good.size() / 2, good.size() - 1}) {
        write_bytes(f, good.substr(0, keep));
        expect_refused("render --resume " + f, f, out);
    }
    auto variant = [&](size_t at, char value) {
        std::string b = good;
        b[at] = value;
        write_bytes(f, b);
    };
    variant(8, 99);  // another version
    expect_refused("render --resume " + f, "version 99", out);
    variant(good.size() / 2, char(good[good.size() / 2] ^ 1));  // one bit of the film
    expect_refused("render --resume " + f, "corrupt", out);
    write_bytes(f, good + "x");
    expect_refused("render --resume " + f, f, out);
    write_bytes(f, "{\"not\": \"a checkpoint\"}\n");
    expect_refused("render --resume " + f, "not a vitrail checkpoint", out);
    expect_refused("render --resume " + tmp("missing.ckpt"), "missing.ckpt", out);
    expect_refused("render --resume " + tmp(""), tmp(""), out);  // a folder
    // Conflicting options: the checkpoint's options are the render's.
    expect_refused("render --resume " + ckpt + " --spp 64", "--spp", out);
    expect_refused("render " + kFrame + " --resume " + ckpt, "cannot be given with it", out);
    expect_refused("render scene.json --resume " + ckpt, "a scene", out);
    // The checkpoint is still good after all that.
    EXPECT_EQ(slurp(ckpt), good);
}

TEST(CheckpointCliMalformed, AChangedSceneIsRefused) {
    // A bare model (one quad under the default sky) that changes after the checkpoint.
    const std::string obj = tmp("quad.obj");
    write_bytes(obj, "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 2 3 4\n");
    const std::string ckpt = interrupted_checkpoint(
        "changed",
        obj + " --width 48 --height 32 --spp 100000 --threads 1 -q --camera-eye 0,2,3 --camera-look-at 0,0,0");
    write_bytes(obj, "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1.5\nf 1 2 3 4\n");
    expect_refused("render --resume " + ckpt, "changed since the checkpoint", tmp("changed.exr"));
    EXPECT_TRUE(fs::exists(ckpt));
}

TEST(CheckpointCliMalformed, BadCheckpointOptionsAreRefused) {
    const std::string out = tmp("opt.exr");
    const std::string base = "render " + kFrame + " --spp 2 -o " + out;
    expect_refused(base + " --checkpoint " + out, "--checkpoint", out);  // the output itself
    expect_refused(base + " --checkpoint " + tmp("c.ckpt") + " --checkpoint-every abc", "--checkpoint-every", out);
    expect_refused(base + " --checkpoint " + tmp("c.ckpt") + " --checkpoint-every -1m", "--checkpoint-every", out);
    expect_refused(base + " --checkpoint " + tmp("c.ckpt") + " --checkpoint-every 5y", "--checkpoint-every", out);
    expect_refused(base + " --checkpoint-every 5m", "--checkpoint-every", out);
    expect_refused(base + " --checkpoint " + tmp("nofolder/c.ckpt"), "--checkpoint", out);
    expect_refused(base + " --checkpoint " + tmp(""), "--checkpoint", out);
    EXPECT_FALSE(fs::exists(tmp("c.ckpt")));
}

}  // namespace
}  // namespace vitrail
