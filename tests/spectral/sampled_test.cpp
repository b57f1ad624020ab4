// spectral/sampled.h: SampledWavelengths::terminate_secondary (Wilkie et al. 2014, §5) keeps
// the hero wavelength with the pdf of one sample in N, so the estimate stays unbiased.
#include <gtest/gtest.h>

#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/sampled.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vitrail/core/rng.h"

namespace vitrail::spectral {
namespace {

float to_u(int i, int n) { return (i + 0.5f) / n; }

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

TEST(VisibleWavelengthPdf, IntegratesToOneAndItsCdfInvertsTheSampler) {
    for (const WavelengthRange r : {WavelengthRange{360, 830}, WavelengthRange{400, 700}, WavelengthRange{380, 780}}) {
        const VisibleWavelengthPdf vis(r);
        double integral = 0;
        const int n = 100000;
        for (int i = 0; i < n; ++i) integral += vis.pdf(r.min_nm + (i + 0.5) * r.width() / n) * r.width() / n;
        EXPECT_NEAR(integral, 1.0, 1e-4) << r.min_nm << "-" << r.max_nm;
        EXPECT_EQ(vis.pdf(r.min_nm - 1), 0.0f);
        EXPECT_EQ(vis.pdf(r.max_nm + 1), 0.0f);
        for (float u : {0.0f, 0.01f, 0.25f, 0.5f, 0.9f, 0.999f}) {
            const float l = vis.invert(u);
            EXPECT_GE(l, r.min_nm);
            EXPECT_LE(l, r.max_nm);
            EXPECT_NEAR(vis.cdf(l), u, 2e-4f) << "u " << u;
        }
    }
    // The pdf peaks at 538 nm and is ~40x smaller at the ends of 360-830 nm.
    const VisibleWavelengthPdf v(WavelengthRange{});
    EXPECT_GT(v.pdf(538), v.pdf(500));
    EXPECT_GT(v.pdf(538), v.pdf(600));
    EXPECT_NEAR(v.pdf(538) / v.pdf(360), std::cosh(0.0072 * 178) * std::cosh(0.0072 * 178), 1e-2);
}

TEST(VisibleWavelengthPdf, SamplesFollowThePdfChiSquare) {
    // 32 bins of equal width over 360-830 nm, heroes from a uniform grid of u: every one of the
    // N rotated wavelengths must be distributed as the pdf.
    const WavelengthRange r{};
    const VisibleWavelengthPdf vis(r);
    const int bins = 32, n = 64000;
    std::vector<double> count(bins, 0.0);
    for (int i = 0; i < n; ++i) {
        const float u = to_u(i, n);
        const SampledWavelengths w = SampledWavelengths::sample(u, r);
        for (int j = 0; j < kSpectrumSamples; ++j) {
            // The sampler's pdf (1 - t^2 form) is the pdf at the wavelength (cosh form).
            EXPECT_NEAR(w.pdf[j], vis.pdf(w.lambda[j]), 2e-6f * vis.pdf(w.lambda[j]));
            count[std::min(bins - 1, int((w.lambda[j] - r.min_nm) / r.width() * bins))] += 1;
        }
    }
    double chi2 = 0;
    for (int b = 0; b < bins; ++b) {
        const double lo = r.min_nm + b * r.width() / bins, hi = lo + r.width() / bins;
        const double expected = (vis.cdf(hi) - vis.cdf(lo)) * n * kSpectrumSamples;
        chi2 += (count[b] - expected) * (count[b] - expected) / expected;
    }
    EXPECT_LT(chi2, 61.1);  // chi^2 with 31 degrees of freedom, p = 0.001
}

TEST(VisibleWavelengthPdf, RotationsStratifyTheCdf) {
    // The N wavelengths of one sample sit in the N quarters of the CDF, one in each.
    const WavelengthRange r{};
    const VisibleWavelengthPdf vis(r);
    for (float u : {0.01f, 0.1f, 0.37f, 0.74f, 0.99f}) {
        const SampledWavelengths w = SampledWavelengths::sample(u, r);
        std::vector<int> quarter(kSpectrumSamples, 0);
        for (int j = 0; j < kSpectrumSamples; ++j)
            ++quarter[std::min(kSpectrumSamples - 1, int(vis.cdf(w.lambda[j]) * kSpectrumSamples + 1e-4f))];
        for (int q = 0; q < kSpectrumSamples; ++q) EXPECT_EQ(quarter[q], 1) << "u " << u << " quarter " << q;
    }
}

TEST(VisibleWavelengthPdf, FlatOutsideTheObserversRange) {
    // A range reaching beyond 360-830 nm (a glass study) keeps the flat pdf; inside, the visible one.
    EXPECT_TRUE((WavelengthRange{360, 830}.visible_pdf()));
    EXPECT_TRUE((WavelengthRange{400, 700}.visible_pdf()));
    EXPECT_FALSE((WavelengthRange{300, 1000}.visible_pdf()));
    EXPECT_FALSE((WavelengthRange{360, 900}.visible_pdf()));
    const WavelengthRange wide{300, 1000};
    const SampledWavelengths a = SampledWavelengths::sample(0.3f, wide), b = SampledWavelengths::sample_uniform(0.3f, wide);
    EXPECT_EQ(a.lambda, b.lambda);
    EXPECT_EQ(a.pdf, b.pdf);
}

TEST(VisibleWavelengthPdf, EstimateMatchesTheUniformOneAndHasLessColourNoise) {
    // XYZ of a ramp spectrum from 4000 random hero samples under both pdfs: same mean (the
    // integral, computed on a fine grid) and, for the visible pdf, a smaller variance of Y.
    const WavelengthRange range{};
    const Observer& obs = Observer::cie1931();
    auto ramp = [](float l) { return 1.0f + 0.002f * (l - 360.0f); };
    double exact_y = 0;
    for (int i = 0; i < 47000; ++i) {
        const float l = 360.0f + (i + 0.5f) * 0.01f;
        exact_y += kMaxLuminousEfficacy * obs.cmf(l)[1] * ramp(l) * 0.01;
    }
    double mean[2] = {}, var[2] = {};
    const int n = 4000;
    for (int k = 0; k < 2; ++k) {
        double s = 0, s2 = 0;
        for (int i = 0; i < n; ++i) {
            const float u = to_unit_float(mix64(uint64_t(i) + 977));
            const SampledWavelengths w = k == 0 ? SampledWavelengths::sample_uniform(u, range)
                                                : SampledWavelengths::sample_visible(u, range);
            SampledSpectrum L;
            for (int j = 0; j < kSpectrumSamples; ++j) L[j] = ramp(w.lambda[j]);
            const double y = obs.to_xyz(L, w).y;
            s += y, s2 += y * y;
        }
        mean[k] = s / n;
        var[k] = s2 / n - mean[k] * mean[k];
        EXPECT_NEAR(mean[k] / exact_y, 1.0, 4 * std::sqrt(var[k] / n) / exact_y) << (k ? "visible" : "uniform");
    }
    EXPECT_LT(var[1], 0.5 * var[0]);
}

}  // namespace
}  // namespace vitrail::spectral
