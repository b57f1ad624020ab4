// Fresnel reflectance: closed forms, special angles, published metal values.
#include "vitrail/optics/fresnel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vitrail/optics/ior.h"

namespace vitrail::optics {
namespace {

double deg(double d) { return d * 3.14159265358979323846 / 180.0; }

// Independent real-arithmetic form of the conductor reflectances (pbrt-v3 FrConductor,
// PBR 3rd ed. §8.2.1; a^2, b^2 as in Born & Wolf §14.2): used to check the complex one.
void conductor_real_form(double cos_i, double n, double k, double* rs, double* rp) {
    const double cos2 = cos_i * cos_i, sin2 = 1.0 - cos2;
    const double t0 = n * n - k * k - sin2;
    const double a2b2 = std::sqrt(t0 * t0 + 4.0 * n * n * k * k);
    const double t1 = a2b2 + cos2;
    const double a = std::sqrt(0.5 * (a2b2 + t0));
    const double t2 = 2.0 * cos_i * a;
    *rs = (t1 - t2) / (t1 + t2);
    const double t3 = cos2 * a2b2 + sin2 * sin2;
    const double t4 = t2 * sin2;
    *rp = *rs * (t3 - t4) / (t3 + t4);
}

TEST(Fresnel, NormalIncidenceMatchesClosedForm) {
    struct Case {
        double n1, n, k;
    };
    for (const Case c : {Case{1.0, 1.5, 0.0}, Case{1.0, 0.43, 2.455}, Case{1.0, 1.2, 7.0}, Case{1.33, 1.5, 0.0},
                         Case{1.5, 2.5, 4.0}}) {
        const auto f = fresnel_exact(1.0, c.n1, {c.n, c.k});
        const double expect = ((c.n - c.n1) * (c.n - c.n1) + c.k * c.k) / ((c.n + c.n1) * (c.n + c.n1) + c.k * c.k);
        EXPECT_NEAR(f.rs, expect, 1e-14);
        EXPECT_NEAR(f.rp, expect, 1e-14);
        EXPECT_NEAR(f.r(), expect, 1e-14);
    }
}

TEST(Fresnel, BrewsterAngleHasNoPReflection) {
    for (double n : {1.33, 1.5, 1.7}) {
        const auto f = fresnel_exact(std::cos(brewster_angle_rad(1.0, n)), 1.0, {n, 0.0});
        EXPECT_LT(f.rp, 1e-12) << n;
        EXPECT_GT(f.rs, 0.01) << n;
    }
    // From inside glass towards air too (tan(theta_B) = 1 / 1.5).
    const auto g = fresnel_exact(std::cos(brewster_angle_rad(1.5, 1.0)), 1.5, {1.0, 0.0});
    EXPECT_LT(g.rp, 1e-12);
}

TEST(Fresnel, TotalInternalReflectionIsOne) {
    const double crit = critical_angle_rad(1.5, 1.0);  // 41.81 deg
    EXPECT_NEAR(crit, std::asin(1.0 / 1.5), 1e-15);
    for (double a : {crit + 1e-6, deg(50), deg(70), deg(89.9)}) {
        const auto f = fresnel_exact(std::cos(a), 1.5, {1.0, 0.0});
        EXPECT_TRUE(f.total_internal_reflection);
        EXPECT_EQ(f.rs, 1.0);
        EXPECT_EQ(f.rp, 1.0);
        EXPECT_EQ(fr_dielectric(-static_cast<float>(std::cos(a)), 1.5f), 1.0f);
    }
    const auto below = fresnel_exact(std::cos(crit - deg(1)), 1.5, {1.0, 0.0});
    EXPECT_FALSE(below.total_internal_reflection);
    EXPECT_LT(below.r(), 1.0);
}

TEST(Fresnel, GrazingIncidenceTendsToOne) {
    for (auto n : {std::complex<double>(1.5, 0.0), std::complex<double>(0.32, 2.6), std::complex<double>(0.79, 5.85)}) {
        EXPECT_NEAR(fresnel_exact(0.0, 1.0, n).r(), 1.0, 1e-12);
        const double r89 = fresnel_exact(std::cos(deg(89.9)), 1.0, n).r();
        EXPECT_GT(r89, 0.95);
        EXPECT_LT(r89, 1.0);
        EXPECT_GT(r89, fresnel_exact(std::cos(deg(80)), 1.0, n).r());
    }
}

TEST(Fresnel, ComplexFormMatchesRealArithmeticForm) {
    // Gold (J&C 548.6 nm: n = 0.43, k = 2.455) and aluminium (McPeak 550 nm: 0.789, 5.852).
    for (auto [n, k] : {std::pair{0.43, 2.455}, std::pair{0.789405353, 5.851936501}, std::pair{2.5, 4.2}}) {
        for (double a = 0.0; a < 90.0; a += 7.5) {
            double rs, rp;
            conductor_real_form(std::cos(deg(a)), n, k, &rs, &rp);
            const auto f = fresnel_exact(std::cos(deg(a)), 1.0, {n, k});
            EXPECT_NEAR(f.rs, rs, 1e-12) << a;
            EXPECT_NEAR(f.rp, rp, 1e-12) << a;
        }
    }
    // Hand value: gold at 60 deg (computed with the real form above): Rs 0.89282, Rp 0.68344.
    const auto f = fresnel_exact(0.5, 1.0, {0.43, 2.455});
    EXPECT_NEAR(f.rs, 0.8928204, 1e-6);
    EXPECT_NEAR(f.rp, 0.6834434, 1e-6);
}

TEST(Fresnel, PublishedMetalReflectances) {
    // Normal-incidence reflectance at 550 nm from the bundled datasets, against the values
    // computed independently (numpy) in ../shared/data/README.md "Spot checks": gold McPeak 0.848,
    // aluminium McPeak 0.916, silver McPeak 0.988, lead Mathewson 0.661 (3 decimals printed).
    struct Case {
        const char* name;
        double r;
    };
    for (const Case c : {Case{"gold", 0.848}, Case{"metal/Al", 0.916}, Case{"silver", 0.988}, Case{"lead", 0.661}}) {
        const ComplexIor& m = named_material(c.name);
        const double r = fresnel_exact(1.0, 1.0, {m.n(550.0f), m.k(550.0f)}).r();
        EXPECT_NEAR(r, c.r, 6e-4) << c.name;
    }
    // Johnson & Christy gold interpolated at 550 nm (README: 0.792).
    const ComplexIor& jc = named_material("metal/Au-Johnson");
    EXPECT_NEAR(fresnel_exact(1.0, 1.0, {jc.n(550.0f), jc.k(550.0f)}).r(), 0.792, 6e-4);
}

TEST(Fresnel, FloatFastPathsMatchExact) {
    for (double a = 0.0; a < 90.0; a += 5.0) {
        const double c = std::cos(deg(a));
        EXPECT_NEAR(fr_dielectric(static_cast<float>(c), 1.5f), fresnel_exact(c, 1.0, {1.5, 0.0}).r(), 2e-6);
        // From inside (cos < 0): glass to air.
        EXPECT_NEAR(fr_dielectric(-static_cast<float>(c), 1.5f), fresnel_exact(c, 1.5, {1.0, 0.0}).r(), 2e-6);
        EXPECT_NEAR(fr_conductor(static_cast<float>(c), 0.43f, 2.455f), fresnel_exact(c, 1.0, {0.43, 2.455}).r(), 2e-6);
    }
    spectral::SampledSpectrum eta(1.5f), k(0.0f);
    eta[1] = 0.5f;
    k[1] = 3.0f;
    const auto r = fr_conductor(0.7f, eta, k);
    EXPECT_FLOAT_EQ(r[0], fr_conductor(0.7f, 1.5f, 0.0f));
    EXPECT_FLOAT_EQ(r[1], fr_conductor(0.7f, 0.5f, 3.0f));
    // k = 0: the conductor path is the dielectric one.
    EXPECT_NEAR(fr_conductor(0.7f, 1.5f, 0.0f), fr_dielectric(0.7f, 1.5f), 1e-6);
}

TEST(Fresnel, DielectricIsReciprocal) {
    // R(theta_i; 1 -> n) = R(theta_t; n -> 1) (Stokes relations).
    for (double a = 0.0; a < 89.0; a += 11.0) {
        const double sin_t = std::sin(deg(a)) / 1.5;
        const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
        const auto out = fresnel_exact(std::cos(deg(a)), 1.0, {1.5, 0.0});
        const auto in = fresnel_exact(cos_t, 1.5, {1.0, 0.0});
        EXPECT_NEAR(out.rs, in.rs, 1e-12);
        EXPECT_NEAR(out.rp, in.rp, 1e-12);
    }
}

}  // namespace
}  // namespace vitrail::optics
