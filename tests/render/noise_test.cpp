// render/noise.h: the noise estimate of a camera render (two halves of each pixel's samples)
// against the true error of the image (a converged reference), and
// adaptive sampling (--noise-target): the image it stops at has about the target's error, and
// it reaches it with fewer samples than a uniform render of the same error.
#include <gtest/gtest.h>

#include <cmath>

#include "vitrail/render/noise.h"
#include "vitrail/render/renderer.h"
#include "support/scenes.h"

namespace vitrail::render {
namespace {

scene::Scene sphere_on_plane() { return test::sunlit_sphere_on_plane(); }

struct Rendered {
    std::vector<double> y;  // luminance per pixel
    double noise = NAN, mean_spp = 0;
};

Rendered render_scene(scene::Scene& s, int spp, uint64_t seed, double target) {
    s.settings.spp = spp;
    s.settings.seed = seed;
    s.settings.photon.noise_target = target;
    RenderOptions opt;
    opt.threads = 2;
    RenderStats stats;
    const auto film = render_image(s, opt, stats);
    const ImageF xyz = film->xyz(spp);
    Rendered r;
    for (size_t i = 0; i < size_t(xyz.width) * xyz.height; ++i) r.y.push_back(xyz.data[3 * i + 1]);
    r.noise = stats.extra.value("noise_estimate", NAN);
    r.mean_spp = stats.extra.value("mean_spp", 0.0);
    return r;
}

// RMS(Y - Y_ref) / mean(Y_ref), with the reference's own (estimated) error taken out.
double true_error(const Rendered& img, const Rendered& ref) {
    double se = 0, m = 0;
    for (size_t i = 0; i < ref.y.size(); ++i) {
        se += (img.y[i] - ref.y[i]) * (img.y[i] - ref.y[i]);
        m += ref.y[i];
    }
    const double rel = std::sqrt(se / ref.y.size()) / (m / ref.y.size());
    return std::sqrt(std::max(0.0, rel * rel - ref.noise * ref.noise));
}

const Rendered& reference() {
    static const Rendered ref = [] {
        scene::Scene s = sphere_on_plane();
        return render_scene(s, 2048, 1, 0);
    }();
    return ref;
}

TEST(Noise, EstimatePredictsTheTrueErrorAgainstAConvergedReference) {
    const Rendered& ref = reference();
    ASSERT_LT(ref.noise, 0.01);
    scene::Scene s = sphere_on_plane();
    for (int spp : {8, 32}) {
        const Rendered img = render_scene(s, spp, 7, 0);
        const double truth = true_error(img, ref);
        EXPECT_GT(img.noise, truth / 1.4) << spp << " spp: true error " << truth;
        EXPECT_LT(img.noise, truth * 1.4) << spp << " spp: true error " << truth;
    }
}

TEST(Noise, AdaptiveReachesTheTargetWithFewerSamplesThanUniform) {
    const Rendered& ref = reference();
    scene::Scene s = sphere_on_plane();
    constexpr double kTarget = 0.03;
    const Rendered adaptive = render_scene(s, 512, 7, kTarget);
    const double achieved = true_error(adaptive, ref);
    EXPECT_LE(adaptive.noise, kTarget);
    EXPECT_LT(achieved, 1.25 * kTarget) << "estimated " << adaptive.noise;
    // A uniform render's error falls as 1/sqrt(spp): the samples it needs for the error the
    // adaptive render reached.
    const Rendered uniform = render_scene(s, 16, 7, 0);
    const double uniform_spp = 16 * std::pow(true_error(uniform, ref) / achieved, 2);
    EXPECT_LT(adaptive.mean_spp, 0.8 * uniform_spp) << "adaptive error " << achieved;
}

// Neyman's allocation: the samples a tile needs grow with its per-sample deviation; none for
// a noiseless tile; the estimate of a film whose halves agree is 0.
TEST(Noise, TileTargetsFollowEachTilesDeviation) {
    const NoiseTiles tiles(2 * kNoiseTile, kNoiseTile);  // two tiles
    NoiseEstimate e;
    e.relative_error = 0.5;
    e.mean_luminance = 1.0;
    e.tile_sigma = {2.0, 0.0};
    const auto n = tile_targets(e, tiles, 0.1);
    // lambda = (P_0 x 2) / (2 P_0 x 0.01) = 100: the first tile 200 samples, the second none.
    EXPECT_EQ(n[0], 200u);
    EXPECT_EQ(n[1], 0u);
    e.relative_error = NAN;
    EXPECT_EQ(tile_targets(e, tiles, 0.1)[1], UINT32_MAX);
}

}  // namespace
}  // namespace vitrail::render
