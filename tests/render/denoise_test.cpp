// render/denoise.h: the display filter (non-local means over the film's halves) against a
// converged reference: it lowers the error of a noisy render, keeps its mean, does not spread
// the lit ground into the noise-free black sky above the horizon, and is the same image for
// any thread count; a film it cannot filter (no halves) comes back unfiltered.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>

#include "support/scenes.h"
#include "vitrail/render/denoise.h"
#include "vitrail/render/renderer.h"

namespace vitrail::render {
namespace {

scene::Scene sphere_on_plane(int spp, uint64_t seed) {
    scene::Scene s = test::sunlit_sphere_on_plane();
    s.settings.spp = spp;
    s.settings.seed = seed;
    return s;
}

std::unique_ptr<Film> render_film(int spp, uint64_t seed, int threads = 2) {
    const scene::Scene s = sphere_on_plane(spp, seed);
    RenderOptions opt;
    opt.threads = threads;
    RenderStats stats;
    return render_image(s, opt, stats);
}

double rel_rmse_y(const ImageF& a, const ImageF& ref) {
    double se = 0, m = 0;
    const size_t n = size_t(ref.width) * ref.height;
    for (size_t i = 0; i < n; ++i) {
        const double d = a.data[3 * i + 1] - ref.data[3 * i + 1];
        se += d * d;
        m += ref.data[3 * i + 1];
    }
    return std::sqrt(se / n) / (m / n);
}

double mean_y(const ImageF& a) {
    double m = 0;
    const size_t n = size_t(a.width) * a.height;
    for (size_t i = 0; i < n; ++i) m += a.data[3 * i + 1] / n;
    return m;
}

TEST(Denoise, LowersTheErrorKeepsTheMeanAndTheNoiseFreeSky) {
    const auto ref_film = render_film(512, 1);  // its own error: 0.142 x sqrt(4 / 512) = 0.013
    const ImageF ref = ref_film->xyz(512);
    const auto film = render_film(4, 2);
    ASSERT_TRUE(can_denoise(*film, 4));
    const ImageF raw = film->xyz(4), dn = denoise_xyz(*film, 4);
    const double e_raw = rel_rmse_y(raw, ref), e_dn = rel_rmse_y(dn, ref);
    // 0.142 -> 0.119 here: most of this small image's error is at the sphere's edge and in the
    // penumbra, which the filter keeps; the built-in nave gains a third (docs/color.md §10).
    EXPECT_LT(e_dn, 0.9 * e_raw) << "raw " << e_raw << ", denoised " << e_dn;
    EXPECT_NEAR(mean_y(dn) / mean_y(raw), 1.0, 0.01);
    // The sky above the horizon is black in every sample: it stays black (no lit pixel is
    // within its zero noise of it) but for what noisy horizon pixels lend it, within their
    // noise: under a part in 10^3 of the image's mean.
    const double m = mean_y(ref);
    int sky = 0;
    for (int y = 0; y < raw.height; ++y)
        for (int x = 0; x < raw.width; ++x)
            if (ref.pixel(x, y)[1] == 0.0f) {
                ++sky;
                EXPECT_LT(dn.pixel(x, y)[1], 1e-3 * m) << x << ", " << y;
            }
    EXPECT_GT(sky, 100);
}

TEST(Denoise, IsTheSameImageForAnyThreadCount) {
    const auto film = render_film(4, 3);
    ImageF one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = denoise_xyz(*film, 4);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = denoise_xyz(*film, 4);
    }
    EXPECT_EQ(one.data, two.data);
}

TEST(Denoise, AFilmWithoutHalvesOrWithOneSampleComesBackUnfiltered) {
    Film no_halves(8, 8, 1.0, spectral::Observer::cie1931(), {}, 0, false);
    EXPECT_FALSE(can_denoise(no_halves, 4));
    EXPECT_EQ(denoise_xyz(no_halves, 4).data, no_halves.xyz(4).data);
    const auto one = render_film(1, 4);
    EXPECT_FALSE(can_denoise(*one, 1));
    EXPECT_EQ(denoise_xyz(*one, 1).data, one->xyz(1).data);
}

}  // namespace
}  // namespace vitrail::render
