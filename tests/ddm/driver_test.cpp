// The one render driver (render/renderer.h) over its two backends: the whole scene and the
// sub-domains. The observer reaches the film in every mode (library level; the CLI matrix is
// tests/cli/modes_cli_test.cpp), and an interrupted render returns the film of the samples
// (sppm: passes) it completed, normalised for them, with either backend.
#include <gtest/gtest.h>

#include <csignal>

#include "ddm_helpers.h"
#include "vitrail/core/interrupt.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/domain_backend.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/render/backend.h"
#include "vitrail/render/renderer.h"
#include "vitrail/render/scene_backend.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail {
namespace {

scene::Scene small_nave(scene::IntegratorKind integrator) {
    scene::Scene s = scene::load_builtin_nave(2);
    s.camera.width = 32;
    s.camera.height = 24;
    EXPECT_STREQ(s.camera.prepare(), "");
    s.settings.integrator = integrator;
    s.settings.spp = 2;
    s.settings.photon.photons = 4000;
    s.settings.photon.passes = 2;
    s.settings.photon.final_gather_rays = 2;
    return s;
}

// A render of `s` with one domain (K = 1: the whole-scene backend) or K sub-domains.
std::unique_ptr<render::Film> render_with(const scene::Scene& s, int K, const render::RenderOptions& ro,
                                          render::RenderStats& stats) {
    if (K == 1) return render::render_image(s, ro, stats);
    ddm::Partition p = ddm::partition_scene(s, K);
    ddm::SubModelSource src;
    src.directory = &p.directory;
    src.in_memory = &p.sub_models;
    ddm::DdmOptions o;
    o.chunk_rays = 256;
    return ddm::render_domains(s, src, ro, o, stats);
}

TEST(RenderDriver, ObserverReachesTheFilmForEveryIntegratorAndBackend) {
    using scene::IntegratorKind;
    for (IntegratorKind integ :
         {IntegratorKind::Direct, IntegratorKind::Path, IntegratorKind::Photon, IntegratorKind::Sppm}) {
        const scene::Scene s = small_nave(integ);
        uint64_t sum[2][2] = {};  // [observer][backend]
        for (int o = 0; o < 2; ++o) {
            render::RenderOptions ro;
            ro.threads = 2;
            ro.observer = o ? spectral::Observer::Kind::Cie1964_10deg : spectral::Observer::Kind::Cie1931_2deg;
            for (int b = 0; b < 2; ++b) {
                render::RenderStats st;
                sum[o][b] = render_with(s, b ? 3 : 1, ro, st)->checksum();
            }
        }
        const std::string name = scene::to_string(integ);
        EXPECT_NE(sum[0][0], sum[1][0]) << name << ": the 10 degree observer gave the 2 degree film";
        EXPECT_EQ(sum[0][0], sum[0][1]) << name << " 2 degrees, 3 sub-domains";
        EXPECT_EQ(sum[1][0], sum[1][1]) << name << " 10 degrees, 3 sub-domains";
    }
}

// The mean image of `a` read as `spp_a` samples equals that of `b` read as `spp_b`, pixel for pixel.
void expect_same_mean(const render::Film& a, int spp_a, const render::Film& b, int spp_b) {
    const ImageF x = a.xyz(spp_a), y = b.xyz(spp_b);
    ASSERT_EQ(x.data.size(), y.data.size());
    size_t differ = 0;
    for (size_t i = 0; i < x.data.size(); ++i) differ += x.data[i] != y.data[i];
    EXPECT_EQ(differ, 0u);
    EXPECT_GT(test::channel_mean(x, 1), 0.0);
}

TEST(RenderDriver, InterruptedPathRenderHoldsTheCompletedRounds) {
    scene::Scene s = small_nave(scene::IntegratorKind::Path);
    s.settings.spp = 16;
    const int round = render::round_samples(16);
    ASSERT_LT(round, 16);
    for (int K : {1, 3}) {
        render::RenderOptions ro;
        ro.threads = 2;
        // K = 1: asked from the progress callback in the first round; K = 3: before the render
        // (the first round is always completed).
        if (K == 1)
            ro.on_progress = [](const render::Progress&) { core::request_interrupt(SIGINT); };
        else
            core::request_interrupt(SIGTERM);
        render::RenderStats st;
        const auto film = render_with(s, K, ro, st);
        core::clear_interrupt();
        EXPECT_TRUE(st.interrupted) << "K=" << K;
        EXPECT_EQ(st.signal, K == 1 ? SIGINT : SIGTERM);
        EXPECT_EQ(st.samples_done, round) << "K=" << K;
        EXPECT_EQ(st.samples_planned, 16);
        EXPECT_EQ(st.samples, uint64_t(32 * 24 * round));
        // The film of the first round's samples (a camera pass of the same backend kind run
        // by hand; a pixel's samples are stratified over settings.spp, so a render of `round`
        // samples is not the reference), and read as 16 samples its mean is theirs.
        const auto ref = render::make_film(s, ro, s.reference_luminance());
        const render::Kernels kernels(s, *ref);
        if (K == 1) {
            render::SceneBackend backend(s, ro);
            backend.camera_pass(render::RecordKernels{&kernels}, 0, round, {});
        } else {
            ddm::Partition p = ddm::partition_scene(s, K);
            ddm::SubModelSource src;
            src.directory = &p.directory;
            src.in_memory = &p.sub_models;
            ddm::DomainBackend backend(s, src, ro, ddm::DdmOptions{});
            backend.camera_pass(render::RecordKernels{&kernels}, 0, round, {});
        }
        EXPECT_EQ(film->checksum(), ref->checksum()) << "K=" << K;
        expect_same_mean(*film, 16, *ref, round);
    }
}

TEST(RenderDriver, InterruptedSppmRenderHoldsTheCompletedPasses) {
    scene::Scene s = small_nave(scene::IntegratorKind::Sppm);
    s.settings.photon.passes = 5;
    for (int K : {1, 3}) {
        render::RenderOptions ro;
        ro.threads = 2;
        int reports = 0;
        // Asked while the second pass is reported: passes 1 and 2 are done.
        ro.on_progress = [&reports](const render::Progress& p) {
            ++reports;
            if (p.pass == 2) core::request_interrupt(SIGINT);
        };
        render::RenderStats st;
        const auto film = render_with(s, K, ro, st);
        core::clear_interrupt();
        EXPECT_TRUE(st.interrupted) << "K=" << K;
        EXPECT_EQ(st.samples_done, 2) << "K=" << K;
        EXPECT_EQ(st.extra["passes"], 2);
        EXPECT_GE(reports, 2);
        s.settings.photon.passes = 2;
        render::RenderStats st2;
        render::RenderOptions plain;
        plain.threads = 2;
        const auto ref = render_with(s, K, plain, st2);
        s.settings.photon.passes = 5;
        EXPECT_EQ(film->checksum(), ref->checksum()) << "K=" << K;
        expect_same_mean(*film, s.settings.spp, *ref, s.settings.spp);
    }
}

TEST(RenderDriver, UninterruptedRenderReportsEverySample) {
    const scene::Scene s = small_nave(scene::IntegratorKind::Direct);
    render::RenderStats st;
    render::render_image(s, {}, st);
    EXPECT_FALSE(st.interrupted);
    EXPECT_EQ(st.samples_done, 2);
    EXPECT_EQ(st.samples_planned, 2);
}

// Rounds after the first are sized by their measured time (render/renderer.h kRoundSeconds): a
// render of milliseconds takes the first round and then the rest in one or two. Fixed rounds
// (--round-samples, or a checkpoint at every round) stay fixed, but for the last, which takes a
// remainder smaller than half a round; out of core the first round is the whole of a render
// this small (its tail is a pass of loads). The image is the same.
TEST(RenderDriver, RoundsAreSizedByTimeAndOutOfCoreByTheirLoads) {
    scene::Scene s = small_nave(scene::IntegratorKind::Path);
    s.settings.spp = 64;
    const int first = render::round_samples(64);
    ASSERT_EQ(first, 8);
    auto rounds = [](const render::RenderStats& st) { return st.extra.value("camera_rounds", -1); };
    render::RenderOptions ro;
    ro.threads = 2;
    render::RenderStats timed;
    const uint64_t ref = render::render_image(s, ro, timed)->checksum();
    EXPECT_GE(rounds(timed), 2);
    EXPECT_LE(rounds(timed), 3) << "rounds of milliseconds did not grow";
    EXPECT_EQ(timed.samples_done, 64);

    render::RenderOptions fixed = ro;
    fixed.round_samples = first;
    render::RenderStats st;
    EXPECT_EQ(render::render_image(s, fixed, st)->checksum(), ref);
    EXPECT_EQ(rounds(st), 64 / first);

    render::RenderOptions every = ro;
    int written = 0;
    every.checkpoint_every_s = 0;
    every.on_checkpoint = [&](const render::CheckpointState&) { ++written; };
    st = {};
    EXPECT_EQ(render::render_image(s, every, st)->checksum(), ref);
    EXPECT_EQ(rounds(st), 64 / first);
    EXPECT_EQ(written, 64 / first - 1);

    for (bool budget : {false, true}) {
        ddm::Partition p = ddm::partition_scene(s, 4);
        ddm::SubModelSource src;
        src.directory = &p.directory;
        src.in_memory = &p.sub_models;
        ddm::DdmOptions o;
        if (budget) o.memory_budget_bytes = p.directory.largest_resident_bytes() * 2;
        st = {};
        EXPECT_EQ(ddm::render_domains(s, src, ro, o, st)->checksum(), ref) << "budget " << budget;
        if (budget)
            EXPECT_EQ(rounds(st), 1);
        else
            EXPECT_LE(rounds(st), 3);
    }

    // A round that would leave less than half its size takes the rest (its tail is a sweep out
    // of core): 66 spp in rounds of 9 (a checkpoint at every round keeps them at 9) is six of 9
    // and one of 12, not seven of 9 and one of 3; the same image as fixed rounds of 9.
    s.settings.spp = 66;
    ASSERT_EQ(render::round_samples(66), 9);
    fixed.round_samples = 9;
    st = {};
    const uint64_t ref66 = render::render_image(s, fixed, st)->checksum();
    EXPECT_EQ(rounds(st), 8);
    written = 0;
    st = {};
    EXPECT_EQ(render::render_image(s, every, st)->checksum(), ref66);
    EXPECT_EQ(rounds(st), 7);
    EXPECT_EQ(st.samples_done, 66);
}

}  // namespace
}  // namespace vitrail
