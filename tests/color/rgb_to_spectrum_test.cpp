// RGB -> spectrum (Jakob & Hanika 2019): round trips through the committed sRGB table, bounds,
// flat spectra for greys, the unbounded and illuminant forms, and the optimiser on a few entries.
#include <gtest/gtest.h>

#include <fstream>

#include "support/paths.h"
#include "vitrail/color/illuminants.h"
#include "vitrail/color/rgb_to_spectrum.h"
#include "vitrail/color/rgb_to_spectrum_fit.h"
#include "vitrail/color/xyz.h"
#include "vitrail/core/error.h"

using namespace vitrail;
using namespace vitrail::color;

namespace {
// Linear RGB (in the fit's space) of a reflectance under D65, by 1 nm summation.
template <typename F>
Vec3d rgb_under_d65(F&& refl) {
    const auto& r2s = RgbToSpectrum::srgb();
    const auto& d65 = r2s.illuminant();
    Vec3d xyz = reflectance_xyz(
        refl, [&](float l) { return d65(l); }, spectral::Observer::cie1931());
    for (double& v : xyz) v /= 100.0;
    return r2s.space().xyz_to_rgb() * xyz;
}
}  // namespace

TEST(RgbToSpectrum, RoundTripOnAnSrgbGridUnderD65) {
    const auto& r2s = RgbToSpectrum::srgb();
    double worst = 0;
    const int n = 10;  // 11^3 colours, the cube's faces included
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            for (int k = 0; k <= n; ++k) {
                const float rgb[3] = {float(i) / n, float(j) / n, float(k) / n};
                const SigmoidPolynomial p = r2s.fit(rgb[0], rgb[1], rgb[2]);
                const Vec3d out = rgb_under_d65([&](float l) { return p(l); });
                for (int c = 0; c < 3; ++c) {
                    worst = std::max(worst, std::abs(out[c] - rgb[c]));
                    ASSERT_NEAR(out[c], rgb[c], 1e-3) << rgb[0] << " " << rgb[1] << " " << rgb[2];
                }
            }
    RecordProperty("worst_abs_error", std::to_string(worst));
}

TEST(RgbToSpectrum, ReflectancesStayInUnitInterval) {
    const auto& r2s = RgbToSpectrum::srgb();
    for (int i = 0; i <= 6; ++i)
        for (int j = 0; j <= 6; ++j)
            for (int k = 0; k <= 6; ++k) {
                const SigmoidPolynomial p = r2s.fit(i / 6.0f, j / 6.0f, k / 6.0f);
                for (float l = 360; l <= 830; l += 2.5f) {
                    ASSERT_GE(p(l), 0.0f);
                    ASSERT_LE(p(l), 1.0f);
                }
                ASSERT_LE(p.max_value(), 1.0f);
            }
    // Out-of-range input is clamped, so the result is still a reflectance.
    const SigmoidPolynomial q = r2s.fit(1.5f, -0.2f, 0.5f);
    for (float l = 360; l <= 830; l += 10) EXPECT_TRUE(q(l) >= 0.0f && q(l) <= 1.0f);
}

TEST(RgbToSpectrum, BlackWhiteAndGreysAreFlat) {
    const auto& r2s = RgbToSpectrum::srgb();
    for (float l = 360; l <= 830; l += 10) {
        EXPECT_EQ(r2s.fit(0, 0, 0)(l), 0.0f);
        EXPECT_EQ(r2s.fit(1, 1, 1)(l), 1.0f);
        EXPECT_NEAR(r2s.fit(0.3f, 0.3f, 0.3f)(l), 0.3f, 1e-6f);
    }
    const auto d = rgb_reflectance(1, 1, 1);
    EXPECT_TRUE(d.is_constant());
    EXPECT_EQ(d(550), 1.0f);
}

TEST(RgbToSpectrum, UnboundedRoundTrip) {
    for (const Vec3d rgb : {Vec3d{2.0, 1.0, 0.5}, Vec3d{0.2, 5.0, 0.1}, Vec3d{0.4, 0.3, 0.2}}) {
        const auto s = rgb_unbounded(float(rgb[0]), float(rgb[1]), float(rgb[2]));
        const Vec3d out = rgb_under_d65([&](float l) { return s(l); });
        const double m = std::max({rgb[0], rgb[1], rgb[2]});
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], rgb[c], 1e-3 * 2 * m);
    }
    EXPECT_EQ(rgb_unbounded(0, 0, 0).max_value(), 0.0f);
}

TEST(RgbToSpectrum, IlluminantWhiteHasUnitLuminanceAndTheSpaceWhite) {
    const auto s = rgb_illuminant(1, 1, 1);
    const auto& obs = spectral::Observer::cie1931();
    Vec3d xyz = cmf_sum([&](float l) { return s(l); }, obs);
    for (double& v : xyz) v /= obs.ybar_sum();
    const Vec3d w = RgbToSpectrum::srgb().space().white_xyz();
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(xyz[c], w[c], 2e-4);
    // A coloured emitter: relative XYZ through the matrix gives back its RGB.
    const auto red = rgb_illuminant(3.0f, 0.5f, 0.25f);
    Vec3d x2 = cmf_sum([&](float l) { return red(l); }, obs);
    for (double& v : x2) v /= obs.ybar_sum();
    const Vec3d rgb = RgbToSpectrum::srgb().space().xyz_to_rgb() * x2;
    // sigmoid x D65 integrated with the CMFs is exactly what the table was fitted for, so the
    // reflectance tolerance applies, scaled by 2 max(rgb).
    EXPECT_NEAR(rgb[0], 3.0, 6e-3);
    EXPECT_NEAR(rgb[1], 0.5, 6e-3);
    EXPECT_NEAR(rgb[2], 0.25, 6e-3);
}

TEST(RgbToSpectrumFit, OptimiserConvergesOnAFewEntries) {
    const RgbToSpectrumFitter f(RgbColorSpace::srgb(), illuminant_d65());
    for (const Vec3d rgb : {Vec3d{0.2, 0.5, 0.7}, Vec3d{0.9, 0.1, 0.1}, Vec3d{0.05, 0.04, 0.02}}) {
        const auto r = f.fit(rgb, {0, 0, 0});
        EXPECT_LT(r.residual, 1e-4);
        const Vec3d out = f.rgb_of(r.coeffs);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], rgb[c], 1e-5);
        // The nm form evaluates to the same spectrum.
        const SigmoidPolynomial p = RgbToSpectrumFitter::to_nm(r.coeffs);
        const Vec3d out_nm = rgb_under_d65([&](float l) { return p(l); });
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(out_nm[c], rgb[c], 1e-4);
    }
}

TEST(RgbToSpectrumFit, SmallTableSavesAndLoads) {
    const RgbToSpectrumFitter f(RgbColorSpace::srgb(), illuminant_d65());
    const RgbToSpectrumTable t = f.build(6, 6, 1);
    const std::string path = test::temp_dir() + "/rgb2spec_small.bin";
    t.save(path);
    const RgbToSpectrumTable u = RgbToSpectrumTable::load(path);
    EXPECT_EQ(u.res_xy, 6);
    EXPECT_EQ(u.res_z, 6);
    EXPECT_EQ(u.coeffs, t.coeffs);
    EXPECT_EQ(u.z_nodes, t.z_nodes);
    // A node of the table reproduces its colour exactly (no interpolation there).
    const RgbToSpectrum r2s(u, RgbColorSpace::srgb(), illuminant_d65());
    const float z = u.z_nodes[4], x = u.xy_nodes[2], y = u.xy_nodes[3];
    const SigmoidPolynomial p = r2s.fit(z, x * z, y * z);
    const Vec3d out = rgb_under_d65([&](float l) { return p(l); });
    EXPECT_NEAR(out[0], z, 1e-4);
    EXPECT_NEAR(out[1], x * z, 1e-4);
    EXPECT_NEAR(out[2], y * z, 1e-4);
}

TEST(RgbToSpectrumFit, MalformedTableIsAnInputError) {
    const std::string bad = test::write_temp("bad_rgb2spec.bin", "not a table");
    EXPECT_THROW(RgbToSpectrumTable::load(bad), InputError);
    EXPECT_THROW(RgbToSpectrumTable::load(test::temp_dir() + "/no_such_table.bin"), InputError);
}
