// Kubelka-Munk layers (optics/kubelka_munk.h) against the closed forms: R_inf, a layer over a
// black and over a white background in the exponential form (Kubelka 1948 eq. 9 written with
// R_inf), the limits S = 0 and K = 0, the composition of two layers, the transmittance of a
// lossless layer, and Saunderson's coefficients for n = 1.5.
#include <gtest/gtest.h>

#include <cmath>

#include "vitrail/optics/kubelka_munk.h"

namespace vitrail::optics {
namespace {

// The exponential form: R = ((R_g - R_inf)/R_inf - R_inf (R_g - 1/R_inf) e^{Sx(1/R_inf - R_inf)})
//                         / (R_g - R_inf - (R_g - 1/R_inf) e^{Sx(1/R_inf - R_inf)}).
double exponential_form(double k, double s, double x, double rg) {
    const double ri = 1 + k / s - std::sqrt((k / s) * (k / s) + 2 * k / s);
    const double e = std::exp(s * x * (1 / ri - ri));
    return ((rg - ri) / ri - ri * (rg - 1 / ri) * e) / (rg - ri - (rg - 1 / ri) * e);
}

TEST(KubelkaMunk, RInfinity) {
    for (const double q : {0.001, 0.05, 0.5, 2.0, 30.0}) {
        const double s = 1e4;
        EXPECT_NEAR(km_r_infinity(q * s, s), 1 + q - std::sqrt(q * q + 2 * q), 1e-12) << q;
    }
    EXPECT_EQ(km_r_infinity(0, 1e4), 1.0);
    EXPECT_EQ(km_r_infinity(1e3, 0), 0.0);
    // An opaque layer: R(x -> inf) = R_inf whatever the background.
    EXPECT_NEAR(km_layer_reflectance(2e3, 1e4, 0.1, 0.0), km_r_infinity(2e3, 1e4), 1e-12);
    EXPECT_NEAR(km_layer_reflectance(2e3, 1e4, 0.1, 1.0), km_r_infinity(2e3, 1e4), 1e-12);
    EXPECT_EQ(km_layer_reflectance(2e3, 1e4, INFINITY, 0.3), km_r_infinity(2e3, 1e4));
}

TEST(KubelkaMunk, LayerOverBlackAndWhite) {
    // Vermilion-like K and S (per metre), layers of 2 to 200 um.
    for (const double k : {5.5e4, 3e3}) {
        for (const double s : {1.2e4, 9e4}) {
            for (const double x : {2e-6, 2e-5, 2e-4}) {
                for (const double rg : {0.0, 1.0, 0.35}) {
                    EXPECT_NEAR(km_layer_reflectance(k, s, x, rg), exponential_form(k, s, x, rg), 1e-10)
                        << k << " " << s << " " << x << " " << rg;
                }
                // Over black: R = 1 / (a + b coth(bSx)) (Kubelka 1948 eq. 10).
                const double a = 1 + k / s, b = std::sqrt(a * a - 1);
                EXPECT_NEAR(km_layer_reflectance(k, s, x, 0.0), 1 / (a + b / std::tanh(b * s * x)), 1e-12);
                // The layer lies between its background and R_inf.
                const double r_black = km_layer_reflectance(k, s, x, 0.0), r_white = km_layer_reflectance(k, s, x, 1.0);
                EXPECT_LE(r_black, km_r_infinity(k, s) + 1e-12);
                EXPECT_GE(r_white, km_r_infinity(k, s) - 1e-12);
                if (k * x < 1.0) {  // not yet opaque
                    EXPECT_LT(r_black, km_r_infinity(k, s) - 1e-6);
                    EXPECT_GT(r_white, km_r_infinity(k, s) + 1e-6);
                }
                // Over a background R_g from R, T of the layer: R + T^2 R_g / (1 - R R_g).
                const double t = km_layer_transmittance(k, s, x);
                EXPECT_NEAR(km_layer_reflectance(k, s, x, 0.6), r_black + t * t * 0.6 / (1 - r_black * 0.6), 1e-12);
            }
        }
    }
    EXPECT_EQ(km_layer_reflectance(1e4, 1e4, 0.0, 0.42), 0.42);
}

TEST(KubelkaMunk, LimitsAndComposition) {
    // S = 0: a clear absorbing layer, light crosses it twice.
    EXPECT_NEAR(km_layer_reflectance(1e4, 0, 5e-5, 0.8), 0.8 * std::exp(-2 * 1e4 * 5e-5), 1e-14);
    // K = 0 and the continuity of K -> 0.
    const double s = 2e4, x = 3e-5, rg = 0.2;
    const double k0 = km_layer_reflectance(0, s, x, rg);
    EXPECT_NEAR(k0, (rg + s * x * (1 - rg)) / (1 + s * x * (1 - rg)), 1e-14);
    EXPECT_NEAR(km_layer_reflectance(1e-3, s, x, rg), k0, 1e-7);
    // A lossless layer over black: R + T = 1.
    EXPECT_NEAR(km_layer_reflectance(0, s, x, 0) + km_layer_transmittance(0, s, x), 1.0, 1e-14);
    // Two layers of the same paint compose: x1 over (x2 over R_g) = (x1 + x2) over R_g.
    const double k = 4e3;
    const double inner = km_layer_reflectance(k, s, 2e-5, rg);
    EXPECT_NEAR(km_layer_reflectance(k, s, 1e-5, inner), km_layer_reflectance(k, s, 3e-5, rg), 1e-12);
}

TEST(KubelkaMunk, SaundersonForIndexOnePointFive) {
    const SaundersonCoefficients c = saunderson_from_ior(1.5);
    EXPECT_NEAR(c.k1, 0.04, 1e-12);
    // The internal diffuse reflectance: 1 - r_i = (1 - r_e) / n^2 with r_e = 0.0918 for n = 1.5
    // (the two hemispherical averages of the Fresnel reflectance), r_i = 0.596.
    EXPECT_NEAR(c.k2, 0.596, 1.5e-3);
    // R' of a perfect white: k1 + (1 - k1)(1 - k2) / (1 - k2) = 1.
    EXPECT_NEAR(saunderson(1.0, c), 1.0, 1e-12);
    EXPECT_NEAR(saunderson(0.0, c), c.k1, 1e-15);
    EXPECT_LT(saunderson(0.5, c), 0.5);  // the binder's surface darkens a mid grey
}

}  // namespace
}  // namespace vitrail::optics
