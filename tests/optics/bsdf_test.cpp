// BSDFs in the local frame: sampling vs pdf (chi-square), reciprocity, furnace tests,
// delta-lobe weights, dispersion through a BK7 prism face.
#include <gtest/gtest.h>

#include <cmath>

#include "support/chi2.h"
#include "vitrail/core/rng.h"
#include "vitrail/optics/conductor.h"
#include "vitrail/optics/dielectric.h"
#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/lambertian.h"
#include "vitrail/optics/thin_glass.h"
#include "vitrail/optics/thin_slab.h"

namespace vitrail::optics {
namespace {

using spectral::SampledWavelengths;

Vec3f spherical(double theta, double phi) {
    return {static_cast<float>(std::sin(theta) * std::cos(phi)), static_cast<float>(std::sin(theta) * std::sin(phi)),
            static_cast<float>(std::cos(theta))};
}

SampledWavelengths wavelengths(float u = 0.3f) { return SampledWavelengths::sample_uniform(u, {360.0f, 830.0f}); }

// Chi-square of a BSDF's sample() against its pdf() for one wo.
template <typename Bsdf>
test::Chi2Result chi2_bsdf(const Bsdf& bsdf, Vec3f wo, const SampledWavelengths& lambdas) {
    return test::chi2_sphere_test(
        [&](int64_t i, Vec3f* w) {
            KeyedRng rng{KeyedRng::make_stream(11, static_cast<uint64_t>(i), 0)};
            const float ul = rng.next(), u0 = rng.next(), u1 = rng.next();
            const BsdfSample s = bsdf.sample(wo, ul, {u0, u1}, lambdas);
            if (!(s.pdf > 0.0f)) return false;
            *w = s.wi;
            return true;
        },
        [&](Vec3f wi) { return static_cast<double>(bsdf.pdf(wo, wi, lambdas)); });
}

// Directional albedo E[f |cos| / pdf] at wavelength lane 0.
template <typename Bsdf>
double albedo(const Bsdf& bsdf, Vec3f wo, const SampledWavelengths& lambdas, int n = 200000) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        KeyedRng rng{KeyedRng::make_stream(5, static_cast<uint64_t>(i), 1)};
        const float ul = rng.next(), u0 = rng.next(), u1 = rng.next();
        const BsdfSample s = bsdf.sample(wo, ul, {u0, u1}, lambdas);
        if (!(s.pdf > 0.0f)) continue;
        sum += s.f[0] * abs_cos_theta(s.wi) / s.pdf;
    }
    return sum / n;
}

TEST(ConductorBsdf, SamplingMatchesPdf) {
    const ComplexIor& au = named_material("gold");
    const auto lambdas = wavelengths();
    for (auto [alpha_x, alpha_y, theta] :
         {std::tuple{0.3f, 0.3f, 0.4}, std::tuple{0.5f, 0.5f, 1.2}, std::tuple{0.2f, 0.5f, 0.9}}) {
        const ConductorBsdf b(&au, TrowbridgeReitz(alpha_x, alpha_y));
        const auto r = chi2_bsdf(b, spherical(theta, 0.8), lambdas);
        EXPECT_TRUE(r.passed) << r.to_string();
        EXPECT_NEAR(r.valid_fraction, r.pdf_integral, 3e-3) << r.to_string();
    }
}

TEST(ConductorBsdf, SampleAgreesWithEvalAndIsReciprocal) {
    const ComplexIor& al = named_material("aluminium");
    const auto lambdas = wavelengths(0.7f);
    const ConductorBsdf b = ConductorBsdf::from_roughness(al, 0.5f);
    for (int i = 0; i < 200; ++i) {
        KeyedRng rng{KeyedRng::make_stream(3, i, 0)};
        const Vec3f wo = spherical(rng.next() * 1.5, rng.next() * 6.28);
        const BsdfSample s = b.sample(wo, rng.next(), {rng.next(), rng.next()}, lambdas);
        if (!s.valid()) continue;
        const auto f = b.eval(wo, s.wi, lambdas);
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(s.f[j], f[j], 1e-4f * f[j] + 1e-6f);
        EXPECT_NEAR(s.pdf, b.pdf(wo, s.wi, lambdas), 1e-4f * s.pdf);
        const auto g = b.eval(s.wi, wo, lambdas);
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(f[j], g[j], 1e-4f * f[j] + 1e-6f);
    }
}

TEST(ConductorBsdf, FurnaceLosesOnlySingleScatteringEnergy) {
    // F = 1: the albedo is E[G(wo, wi) / G1(wo)] <= 1; what is missing is the multiple
    // scattering that single-scattering microfacet models ignore, which grows with roughness.
    const auto lambdas = wavelengths();
    const Vec3f wo = spherical(0.8, 0.3);
    double previous = 1.0;
    for (float roughness : {0.05f, 0.3f, 0.6f, 1.0f}) {
        const double a = albedo(ConductorBsdf::perfect_reflector(roughness), wo, lambdas);
        EXPECT_LE(a, 1.0 + 1e-6) << roughness;
        EXPECT_LT(a, previous + 1e-6) << roughness;
        if (roughness == 0.05f) {
            EXPECT_GT(a, 0.995);
        }
        if (roughness == 1.0f) {
            // alpha = 1 loses most: 0.38 at 46 deg, matching a quadrature of eval() (single
            // scattering loses up to ~60 % at alpha = 1: Heitz et al. 2016, "Multiple-Scattering
            // Microfacet BSDFs with the Smith Model", ACM TOG 35(4)).
            EXPECT_GT(a, 0.3);
        }
        previous = a;
    }
}

TEST(ConductorBsdf, SmoothMirrorReflectsFresnel) {
    const ComplexIor& au = named_material("gold");
    const auto lambdas = wavelengths();
    const ConductorBsdf b = ConductorBsdf::from_roughness(au, 0.0f);
    const Vec3f wo = spherical(0.0, 0.0);
    const BsdfSample s = b.sample(wo, 0.5f, {0.5f, 0.5f}, lambdas);
    ASSERT_TRUE(s.is_specular());
    EXPECT_FLOAT_EQ(s.pdf, 1.0f);
    EXPECT_EQ(s.wi, Vec3f(0, 0, 1));
    for (int j = 0; j < 4; ++j) {
        const double n = au.n(lambdas.lambda[j]), k = au.k(lambdas.lambda[j]);
        const double r = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
        EXPECT_NEAR(s.f[j] * abs_cos_theta(s.wi) / s.pdf, r, 2e-6);
    }
    EXPECT_EQ(b.eval(wo, s.wi, lambdas)[0], 0.0f);
    EXPECT_EQ(b.pdf(wo, s.wi, lambdas), 0.0f);
}

TEST(DielectricBsdf, RoughSamplingMatchesPdf) {
    const ComplexIor glass = ComplexIor::constant(1.5f);
    const auto lambdas = wavelengths();
    for (auto [roughness, theta] : {std::pair{0.6f, 0.5}, std::pair{0.7f, 1.2}, std::pair{0.6f, 2.5}}) {
        // theta > pi/2: wo inside the glass (TIR lobes included).
        const DielectricBsdf b = DielectricBsdf::from_roughness(glass, roughness);
        const auto r = chi2_bsdf(b, spherical(theta, 0.4), lambdas);
        EXPECT_TRUE(r.passed) << theta << ": " << r.to_string();
        EXPECT_NEAR(r.valid_fraction, r.pdf_integral, 5e-3) << r.to_string();
    }
}

TEST(DielectricBsdf, ReflectionIsReciprocalAndSampleMatchesEval) {
    const ComplexIor glass = ComplexIor::constant(1.5f);
    const auto lambdas = wavelengths();
    const DielectricBsdf b = DielectricBsdf::from_roughness(glass, 0.5f);
    int transmissions = 0;
    for (int i = 0; i < 300; ++i) {
        KeyedRng rng{KeyedRng::make_stream(9, i, 0)};
        const Vec3f wo = spherical(rng.next() * 3.1, rng.next() * 6.28);
        const BsdfSample s = b.sample(wo, rng.next(), {rng.next(), rng.next()}, lambdas);
        if (!s.valid()) continue;
        const float f = b.eval(wo, s.wi, lambdas)[0];
        EXPECT_NEAR(s.f[0], f, 1e-3f * f + 1e-6f);
        EXPECT_NEAR(s.pdf, b.pdf(wo, s.wi, lambdas), 1e-3f * s.pdf + 1e-6f);
        if (s.is_transmission()) {
            ++transmissions;
            // The importance-mode BSDF is the adjoint of the radiance one (Veach 1997 §3.7.6,
            // §5.2): f_radiance(wo, wi) = f_importance(wi, wo), and the two differ by 1/etap^2.
            const DielectricBsdf imp = DielectricBsdf::from_roughness(glass, 0.5f, 1.0f, TransportMode::kImportance);
            const float adj = imp.eval(s.wi, wo, lambdas)[0];
            EXPECT_NEAR(f, adj, 2e-3f * f + 1e-6f);
            EXPECT_NEAR(f, imp.eval(wo, s.wi, lambdas)[0] / (s.eta * s.eta), 1e-3f * f + 1e-6f);
        } else {
            EXPECT_NEAR(f, b.eval(s.wi, wo, lambdas)[0], 1e-3f * f + 1e-6f);
        }
    }
    EXPECT_GT(transmissions, 50);
}

TEST(DielectricBsdf, FurnaceAlbedoAtMostOne) {
    const ComplexIor glass = ComplexIor::constant(1.5f);
    const auto lambdas = wavelengths();
    for (float roughness : {0.1f, 0.5f, 1.0f})
        for (double theta : {0.3, 1.2, 2.0, 2.8}) {
            const DielectricBsdf b = DielectricBsdf::from_roughness(glass, roughness, 1.0f, TransportMode::kImportance);
            const double a = albedo(b, spherical(theta, 1.0), lambdas, 100000);
            EXPECT_LE(a, 1.0 + 2e-3) << roughness << " " << theta;
            // Lower bounds: single scattering loses little at low roughness, much at alpha = 1.
            EXPECT_GT(a, roughness == 0.1f ? 0.97 : (roughness == 0.5f ? 0.7 : 0.35)) << roughness << " " << theta;
        }
}

TEST(DielectricBsdf, SmoothWeightsAreOne) {
    const ComplexIor glass = ComplexIor::constant(1.5f);
    const auto lambdas = wavelengths();
    const Vec3f wo = spherical(0.6, 0.2);
    const float fr = fr_dielectric(wo.z, 1.5f);
    for (TransportMode mode : {TransportMode::kImportance, TransportMode::kRadiance}) {
        const DielectricBsdf b = DielectricBsdf::from_roughness(glass, 0.0f, 1.0f, mode);
        const BsdfSample r = b.sample(wo, 0.5f * fr, {0.5f, 0.5f}, lambdas);
        ASSERT_TRUE(r.valid());
        EXPECT_FALSE(r.is_transmission());
        EXPECT_NEAR(r.pdf, fr, 1e-6f);
        EXPECT_NEAR(r.f[0] * abs_cos_theta(r.wi) / r.pdf, 1.0f, 1e-5f);
        const BsdfSample t = b.sample(wo, 0.99f, {0.5f, 0.5f}, lambdas);
        ASSERT_TRUE(t.valid());
        EXPECT_TRUE(t.is_transmission());
        EXPECT_FALSE(t.flags & kBsdfDispersive);
        EXPECT_NEAR(t.eta, 1.5f, 1e-6f);
        const float expect = mode == TransportMode::kRadiance ? 1.0f / (1.5f * 1.5f) : 1.0f;
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(t.f[j] * abs_cos_theta(t.wi) / t.pdf, expect, 1e-5f);
        // Snell: sin(t) = sin(i) / 1.5.
        EXPECT_NEAR(std::hypot(t.wi.x, t.wi.y), std::sin(0.6) / 1.5, 1e-6);
    }
}

TEST(DielectricBsdf, PrismDispersionFollowsHeroWavelength) {
    // BK7 face, light arriving at 50 deg: the refracted direction is Snell's at n(hero).
    const ComplexIor& bk7 = named_material("glass/BK7");
    const DielectricBsdf b = DielectricBsdf::from_roughness(bk7, 0.0f);
    const Vec3f wo = spherical(50.0 * kPiD / 180.0, 0.0);
    double sin_t[2];
    int idx = 0;
    for (float hero_nm : {450.0f, 650.0f}) {
        const spectral::WavelengthRange range{400.0f, 700.0f};
        const auto lambdas = SampledWavelengths::sample_uniform((hero_nm - 400.0f) / 300.0f, range);
        ASSERT_NEAR(lambdas.lambda[0], hero_nm, 1e-3f);
        const BsdfSample t = b.sample(wo, 0.999f, {0.5f, 0.5f}, lambdas);
        ASSERT_TRUE(t.valid());
        ASSERT_TRUE(t.is_transmission());
        EXPECT_TRUE(t.flags & kBsdfDispersive);
        EXPECT_GT(t.f[0], 0.0f);
        for (int j = 1; j < 4; ++j) EXPECT_EQ(t.f[j], 0.0f);
        const double n = bk7.n(hero_nm);
        sin_t[idx] = std::hypot(t.wi.x, t.wi.y);
        EXPECT_NEAR(sin_t[idx], std::sin(50.0 * kPiD / 180.0) / n, 2e-6) << hero_nm;
        EXPECT_LT(t.wi.z, 0.0f);
        // Reflection is not dispersive: every wavelength keeps its Fresnel value.
        const BsdfSample r = b.sample(wo, 0.0f, {0.5f, 0.5f}, lambdas);
        EXPECT_FALSE(r.flags & kBsdfDispersive);
        for (int j = 0; j < 4; ++j)
            EXPECT_NEAR(r.f[j] * abs_cos_theta(r.wi), fr_dielectric(wo.z, bk7.n(lambdas.lambda[j])), 1e-6f);
        ++idx;
    }
    // Blue bends more: n(450) = 1.5253 > n(650) = 1.5145 (SCHOTT N-BK7).
    EXPECT_NEAR(bk7.n(450.0f), 1.52531, 2e-5);
    EXPECT_NEAR(bk7.n(650.0f), 1.51452, 2e-5);
    EXPECT_LT(sin_t[0], sin_t[1]);
}

TEST(DielectricBsdf, RoughDispersiveKeepsEveryWavelength) {
    // Rough BK7: the direction follows the hero's n, f is evaluated per wavelength with its own
    // n (a density, so no termination), and equals eval().
    const ComplexIor& bk7 = named_material("glass/BK7");
    const DielectricBsdf b = DielectricBsdf::from_roughness(bk7, 0.4f);
    const auto lambdas = SampledWavelengths::sample_uniform(0.1f, {400.0f, 700.0f});
    int transmissions = 0;
    for (int i = 0; i < 100; ++i) {
        KeyedRng rng{KeyedRng::make_stream(21, i, 0)};
        const Vec3f wo = spherical(rng.next() * 1.4, rng.next() * 6.28);
        const BsdfSample s = b.sample(wo, rng.next(), {rng.next(), rng.next()}, lambdas);
        if (!s.valid() || !s.is_transmission()) continue;
        ++transmissions;
        EXPECT_FALSE(s.flags & kBsdfDispersive);
        const auto f = b.eval(wo, s.wi, lambdas);
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(s.f[j], f[j], 1e-4f * f[j] + 1e-7f);
        EXPECT_NE(f[0], f[3]);  // different n, different value
    }
    EXPECT_GT(transmissions, 30);
}

TEST(ThinGlassBsdf, LobesFollowTheSlabModel) {
    const ComplexIor& glass = named_material("glass/soda-lime-green");
    const ThinGlassBsdf b(&glass, 0.004f);
    const auto lambdas = wavelengths(0.42f);
    const Vec3f wo = spherical(0.9, 2.0);
    SampledSpectrum r, t;
    thin_slab(wo.z, glass.n(lambdas), glass.k(lambdas), lambdas, 0.004f, 1.0f, &r, &t);
    // The lobe rule: max R and max T over the wavelengths, the rest absorbed.
    const float pr = r.max_value(), pt = t.max_value();
    ASSERT_LT(pr + pt, 1.0f) << "green glass absorbs";
    const BsdfSample sr = b.sample(wo, 0.5f * pr, {0, 0}, lambdas);
    const BsdfSample st = b.sample(wo, pr + 0.5f * pt, {0, 0}, lambdas);
    const BsdfSample sa = b.sample(wo, 0.5f * (1.0f + pr + pt), {0, 0}, lambdas);
    ASSERT_TRUE(sr.valid() && st.valid());
    EXPECT_FALSE(sa.valid()) << "absorbed";
    EXPECT_EQ(sr.wi, Vec3f(-wo.x, -wo.y, wo.z));
    EXPECT_EQ(st.wi, -wo);
    for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(sr.f[j] * abs_cos_theta(sr.wi), r[j], 1e-6f);
        EXPECT_NEAR(st.f[j] * abs_cos_theta(st.wi), t[j], 1e-6f);
    }
    EXPECT_FLOAT_EQ(sr.pdf, pr);
    EXPECT_FLOAT_EQ(st.pdf, pt);
    EXPECT_FLOAT_EQ(b.pass_through_probability(wo.z, lambdas), pt);
    const auto shadow = b.shadow_transmittance(wo.z, lambdas);
    for (int j = 0; j < 4; ++j) EXPECT_FLOAT_EQ(shadow[j], t[j]);
    // From the other side the same.
    const BsdfSample back = b.sample(-wo, pr + 0.5f * pt, {0, 0}, lambdas);
    EXPECT_EQ(back.wi, wo);
    EXPECT_EQ(b.eval(wo, -wo, lambdas)[0], 0.0f);
    // The same pane with k given at the wavelengths reproduces it.
    const ThinGlassBsdf bk(&glass, glass.k(lambdas), 0.004f);
    SampledSpectrum rk, tk;
    bk.reflectance_transmittance(wo.z, lambdas, &rk, &tk);
    for (int j = 0; j < 4; ++j) EXPECT_EQ(tk[j], t[j]);
}

TEST(ThinGlassBsdf, UnbiasedWithWeightsAtMostOne) {
    // A strongly coloured fixed sheet: E[f |cos| / pdf] = R_i + T_i at every wavelength, and no
    // single weight exceeds 1 (choosing by the averages would give T_0 (R + T) / T = 1.02 here).
    SampledSpectrum r(0.05f), t;
    t[0] = 0.9f, t[1] = 0.1f, t[2] = 0.02f, t[3] = 0.5f;
    const ThinGlassBsdf b = ThinGlassBsdf::fixed(r, t);
    const auto lambdas = wavelengths(0.7f);
    const Vec3f wo = spherical(0.6, 0.3);
    const int n = 10000;
    SampledSpectrum mean(0.0f);
    float worst = 0.0f;
    for (int i = 0; i < n; ++i) {
        const BsdfSample s = b.sample(wo, (i + 0.5f) / n, {0, 0}, lambdas);
        if (!s.valid()) continue;
        const SampledSpectrum weight = s.f * (abs_cos_theta(s.wi) / s.pdf);
        worst = std::max(worst, weight.max_value());
        mean += weight * (1.0f / n);
    }
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(mean[j], r[j] + t[j], 1e-3f) << j;
    EXPECT_LE(worst, 1.0f + 1e-6f);
    // A terminated secondary wavelength (pdf 0) no longer counts in the maxima.
    SampledWavelengths hero = lambdas;
    hero.terminate_secondary();
    float pr, pt;
    ThinGlassBsdf::lobe_probabilities(r, t, hero, &pr, &pt);
    EXPECT_FLOAT_EQ(pt, t[0]);
    t[0] = 0.1f;
    ThinGlassBsdf::lobe_probabilities(r, t, hero, &pr, &pt);
    EXPECT_FLOAT_EQ(pt, 0.1f);
    ThinGlassBsdf::lobe_probabilities(r, t, lambdas, &pr, &pt);
    EXPECT_FLOAT_EQ(pt, 0.5f);
}

TEST(LambertianBsdf, CosineSamplingAndAlbedo) {
    const LambertianBsdf b(0.6f);
    const auto lambdas = wavelengths();
    const auto r = chi2_bsdf(b, spherical(0.5, 0.1), lambdas);
    EXPECT_TRUE(r.passed) << r.to_string();
    EXPECT_NEAR(albedo(b, spherical(1.0, 0.1), lambdas, 50000), 0.6, 1e-5);
    EXPECT_EQ(albedo(b, spherical(2.5, 0.1), lambdas, 50000), 0.0);  // from below: one-sided, black
    EXPECT_FLOAT_EQ(b.eval(spherical(0.3, 0), spherical(0.6, 1), lambdas)[0], 0.6f * kInvPi);
    EXPECT_EQ(b.eval(spherical(0.3, 0), spherical(2.6, 1), lambdas)[0], 0.0f);
    EXPECT_EQ(b.eval(spherical(2.6, 0), spherical(2.8, 1), lambdas)[0], 0.0f);
    // rho given at the wavelengths (a spectrum or texture already looked up).
    SampledSpectrum rho;
    rho[0] = 0.1f, rho[1] = 0.2f, rho[2] = 0.3f, rho[3] = 0.4f;
    const LambertianBsdf bs(rho);
    const BsdfSample s = bs.sample(spherical(0.4, 0), 0.0f, {0.3f, 0.8f}, lambdas);
    ASSERT_TRUE(s.valid());
    for (int j = 0; j < 4; ++j) EXPECT_FLOAT_EQ(s.f[j] * abs_cos_theta(s.wi) / s.pdf, rho[j]);
}

}  // namespace
}  // namespace vitrail::optics
