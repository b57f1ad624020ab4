// spectral/sampled.h: SampledWavelengths::terminate_secondary (Wilkie et al. 2014, §5) keeps
// the hero wavelength with the pdf of one sample in N, so the estimate stays unbiased.
#include <gtest/gtest.h>

#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/sampled.h"

namespace vitrail::spectral {
namespace {

TEST(SampledWavelengths, TerminateSecondaryKeepsTheHeroWithOneInNPdf) {
    const WavelengthRange range{360, 830};
    SampledWavelengths w = SampledWavelengths::sample_uniform(0.3f, range);
    const SampledWavelengths before = w;
    EXPECT_FALSE(w.secondary_terminated());
    w.terminate_secondary();
    EXPECT_TRUE(w.secondary_terminated());
    EXPECT_EQ(w.lambda, before.lambda);
    EXPECT_FLOAT_EQ(w.pdf[0], before.pdf[0] / kSpectrumSamples);
    for (int j = 1; j < kSpectrumSamples; ++j) EXPECT_EQ(w.pdf[j], 0.0f);
    // Idempotent: a second refraction does not divide again.
    w.terminate_secondary();
    EXPECT_FLOAT_EQ(w.pdf[0], before.pdf[0] / kSpectrumSamples);
}

TEST(SampledWavelengths, TerminatedEstimateIsUnbiased) {
    // The mean XYZ of a spectrum over hero wavelengths u on a fine grid, with all N
    // wavelengths and with the hero alone: both estimate the same integral.
    const WavelengthRange range{360, 830};
    const Observer& obs = Observer::cie1931();
    SampledSpectrum L;
    double full[3] = {}, hero[3] = {};
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        SampledWavelengths w = SampledWavelengths::sample_uniform((i + 0.5f) / n, range);
        for (int j = 0; j < kSpectrumSamples; ++j) L[j] = 1.0f + 0.002f * (w.lambda[j] - 360.0f);  // a ramp
        const Xyz a = obs.to_xyz(L, w);
        w.terminate_secondary();
        const Xyz b = obs.to_xyz(L, w);
        full[0] += a.x / n, full[1] += a.y / n, full[2] += a.z / n;
        hero[0] += b.x / n, hero[1] += b.y / n, hero[2] += b.z / n;
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_GT(full[c], 0.0);
        EXPECT_NEAR(hero[c] / full[c], 1.0, 1e-3) << "channel " << c;
    }
}

}  // namespace
}  // namespace vitrail::spectral
