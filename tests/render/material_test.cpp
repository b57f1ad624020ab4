// Materials: sampling weights never exceed the albedo (energy never grows along a path),
// sampled directions agree with pdf(), Lambertian eval is rho/pi, a legacy thin glass picks its
// lobes by max R and max T over the wavelengths (optics/thin_glass.h).
#include <gtest/gtest.h>

#include "vitrail/core/rng.h"
#include "vitrail/scene/material.h"

using namespace vitrail;
using namespace vitrail::scene;

TEST(Material, LambertianEvalPdfAndWeight) {
    Material m;
    m.model = make_diffuse(DenseSpectrum(0.7f));
    const auto w = SampledWavelengths::sample_uniform(0.3f, {360, 830});
    KeyedRng rng{KeyedRng::make_stream(1, 2, 3)};
    const Vec3f wo = normalize(Vec3f{0.3f, -0.2f, 0.8f});
    for (int i = 0; i < 1000; ++i) {
        const auto s = m.sample(wo, rng.next(), {rng.next(), rng.next()}, w);
        ASSERT_TRUE(s.valid());
        EXPECT_NEAR(s.f[0], 0.7f / kPi, 1e-6f);
        EXPECT_NEAR(s.pdf, m.pdf(wo, s.wi, w), 1e-5f);
        const float weight = s.f[0] * std::fabs(s.wi.z) / s.pdf;
        EXPECT_NEAR(weight, 0.7f, 1e-4f);
    }
    EXPECT_TRUE(m.eval(wo, {0, 0, -1}, w).is_black()) << "no transmission";
    // One-sided: a wo below the shading horizon sees black and samples nothing.
    EXPECT_TRUE(m.eval({0.3f, 0, -0.9f}, {0, 0, 1}, w).is_black());
    EXPECT_FALSE(m.sample({0.3f, 0, -0.9f}, 0.5f, {0.5f, 0.5f}, w).valid());
}

TEST(Material, ThinGlassConservesEnergyAndPassesStraightThrough) {
    Material m;
    m.model = make_thin_glass(DenseSpectrum(0.85f), DenseSpectrum(0.08f));
    const auto w = SampledWavelengths::sample_uniform(0.6f, {360, 830});
    KeyedRng rng{KeyedRng::make_stream(4, 5, 6)};
    const Vec3f wo = normalize(Vec3f{0.5f, 0.1f, 0.4f});
    double mean_weight = 0;
    int transmitted = 0, absorbed = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const auto s = m.sample(wo, rng.next(), {rng.next(), rng.next()}, w);
        if (!s.valid()) {
            ++absorbed;  // probability 1 - max R - max T
            continue;
        }
        const float weight = s.f[0] * std::fabs(s.wi.z) / s.pdf;
        EXPECT_LE(weight, 1.0f);
        mean_weight += weight / n;
        if (s.is_transmission()) {
            ++transmitted;
            EXPECT_EQ(s.wi, -wo);
        }
    }
    EXPECT_NEAR(mean_weight, 0.93, 0.005);  // R + T
    EXPECT_NEAR(transmitted / double(n), 0.85, 0.01);
    EXPECT_NEAR(absorbed / double(n), 0.07, 0.005);
    EXPECT_NEAR(m.pass_through_probability(0.4f, w), 0.85f, 1e-6f);
    EXPECT_NEAR(m.shadow_transmittance(0.4f, w)[0], 0.85f, 1e-6f);
}
