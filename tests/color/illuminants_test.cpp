// Illuminants: published chromaticities of D65 and A, the daylight series against the CIE's
// tables, Planck's law against Wien's and Stefan-Boltzmann's laws, the name lookup.
#include <gtest/gtest.h>

#include <cmath>

#include "support/paths.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/color/illuminants.h"
#include "vitrail/color/xyz.h"
#include "vitrail/core/error.h"

using namespace vitrail;
using namespace vitrail::color;

namespace {
Chromaticity xy_of(const spectral::PiecewiseLinearSpectrum& s) {
    return xyz_to_xy(emission_xyz([&](float l) { return s(l); }));
}
}  // namespace

TEST(Illuminants, D65ChromaticityIsPublishedValue) {
    // CIE 015:2018 Table 5: D65 (0.31272, 0.32903); IEC 61966-2-1 white (0.3127, 0.3290).
    const auto c = xy_of(illuminant_d65());
    EXPECT_NEAR(c.x, 0.3127, 1e-4);
    EXPECT_NEAR(c.y, 0.3290, 1e-4);
}

TEST(Illuminants, AChromaticityIsPublishedValue) {
    // CIE 015:2018 Table 5: A (0.44757, 0.40745).
    const auto c = xy_of(illuminant_a());
    EXPECT_NEAR(c.x, 0.4476, 1e-4);
    EXPECT_NEAR(c.y, 0.4074, 1e-4);
}

TEST(Illuminants, D50AndEChromaticities) {
    const auto d50 = xy_of(illuminant_d50());  // CIE 015:2018 Table 5: (0.34567, 0.35851)
    EXPECT_NEAR(d50.x, 0.3457, 2e-4);
    EXPECT_NEAR(d50.y, 0.3585, 2e-4);
    const auto e = xy_of(illuminant_e());
    EXPECT_NEAR(e.x, 1.0 / 3.0, 2e-4);
    EXPECT_NEAR(e.y, 1.0 / 3.0, 2e-4);
}

TEST(Illuminants, DaylightFactorsOfD65AreTheCiesRoundedOnes) {
    const auto f = daylight_factors(named_daylight_cct_K(6500), true);
    EXPECT_DOUBLE_EQ(f.m1, -0.295);
    EXPECT_DOUBLE_EQ(f.m2, -0.689);
    // D50's published factors (-1.040, 0.367) predate eq. 4.10, which gives (-1.039, 0.363).
    const auto g = daylight_factors(named_daylight_cct_K(5000), true);
    EXPECT_NEAR(g.m1, -1.040, 0.0015);
    EXPECT_NEAR(g.m2, 0.367, 0.005);
    EXPECT_NEAR(named_daylight_cct_K(6500), 6503.6, 0.1);
}

TEST(Illuminants, DaylightSeriesReproducesTheD65AndD50Tables) {
    // With the CIE's rounded M the series gives the tables within 1e-3 (of ~100): the printed
    // tables were computed from a finer basis and rounded, the 5 nm basis has 2 decimals.
    const auto d65 = cie_daylight(named_daylight_cct_K(6500), true);
    for (float l = 300; l <= 830; l += 5) EXPECT_NEAR(d65(l), illuminant_d65()(l), 1e-3) << l << " nm";
    // D50 (3 printed decimals) agrees to 0.2 % only: the CIE derived it before today's basis.
    const auto d50 = cie_daylight(DaylightFactors{-1.040, 0.367});
    for (float l = 300; l <= 780; l += 5)
        EXPECT_NEAR(d50(l), illuminant_d50()(l), 0.002 * illuminant_d50()(l) + 0.01) << l << " nm";
    // Unrounded M at 6504 K: still D65 within the effect of the rounding (< 0.1 units).
    const auto raw = cie_daylight(6504.0, false);
    for (float l = 300; l <= 830; l += 5) EXPECT_NEAR(raw(l), illuminant_d65()(l), 0.1) << l << " nm";
    EXPECT_FLOAT_EQ(d65(560), 100.0f);
}

TEST(Illuminants, DaylightOutsideTheLocusIsAnInputError) {
    EXPECT_THROW(cie_daylight(3000), InputError);
    EXPECT_THROW(cie_daylight(30000), InputError);
}

TEST(Illuminants, PlanckPeakFollowsWien) {
    // Wien's displacement law, b = 2.897771955e-3 m K (CODATA 2018).
    for (double T : {3000.0, 5000.0, 6500.0}) {
        const double peak = 2.897771955e6 / T;  // nm
        EXPECT_GT(planck_W_m2_sr_nm(peak, T), planck_W_m2_sr_nm(peak - 0.5, T));
        EXPECT_GT(planck_W_m2_sr_nm(peak, T), planck_W_m2_sr_nm(peak + 0.5, T));
    }
}

TEST(Illuminants, PlanckIntegratesToStefanBoltzmann) {
    // integral B dlambda = sigma T^4 / pi, sigma = 5.670374419e-8 W m^-2 K^-4.
    const double T = 5000.0;
    double sum = 0;
    // Trapezoid on a geometric grid 10 nm .. 1 mm.
    const int n = 200000;
    const double a = std::log(10.0), b = std::log(1e6);
    double prev_l = 10.0, prev_v = planck_W_m2_sr_nm(10.0, T);
    for (int i = 1; i <= n; ++i) {
        const double l = std::exp(a + (b - a) * i / n), v = planck_W_m2_sr_nm(l, T);
        sum += 0.5 * (v + prev_v) * (l - prev_l);
        prev_l = l;
        prev_v = v;
    }
    EXPECT_NEAR(sum / (5.670374419e-8 * std::pow(T, 4) / 3.14159265358979), 1.0, 1e-5);
}

TEST(Illuminants, BlackbodyChromaticityNearIlluminantA) {
    // Illuminant A is a 2856 K Planckian radiator (with the 1968 c2); the 2856 K locus point
    // with today's c2 is within 2e-4 in xy.
    const auto c = xy_of(blackbody(2856.0));
    EXPECT_NEAR(c.x, 0.4476, 3e-4);
    EXPECT_NEAR(c.y, 0.4074, 3e-4);
}

TEST(Illuminants, LookupByName) {
    EXPECT_FLOAT_EQ(illuminant_by_name("D65")(555), illuminant_d65()(555));
    EXPECT_FLOAT_EQ(illuminant_by_name("d50")(555), illuminant_d50()(555));
    EXPECT_FLOAT_EQ(illuminant_by_name("A")(555), illuminant_a()(555));
    EXPECT_FLOAT_EQ(illuminant_by_name("E")(555), 100.0f);
    const auto d75 = illuminant_by_name("D75");
    const auto ref = cie_daylight(7500.0 * 1.4388 / 1.4380, true);
    for (float l = 300; l <= 830; l += 50) EXPECT_FLOAT_EQ(d75(l), ref(l));
    const auto bb = illuminant_by_name("3000K");
    EXPECT_NEAR(bb(560), 100.0f, 1e-3f);
    EXPECT_NEAR(bb(700) / bb(560), planck_W_m2_sr_nm(700, 3000) / planck_W_m2_sr_nm(560, 3000), 1e-5);
    const std::string csv = test::write_temp("illum.csv", "wavelength_nm,value\n380,1\n780,2\n");
    EXPECT_FLOAT_EQ(illuminant_by_name(csv)(580), 1.5f);
}

TEST(Illuminants, UnknownNameListsTheValidForms) {
    try {
        illuminant_by_name("F11");
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'F11'"), std::string::npos) << m;
        EXPECT_NE(m.find("D65"), std::string::npos) << m;
        EXPECT_NE(m.find("<T>K"), std::string::npos) << m;
        EXPECT_NE(m.find("CSV"), std::string::npos) << m;
    }
    EXPECT_THROW(illuminant_by_name("D1"), InputError);  // 100 K: outside the locus
    EXPECT_THROW(illuminant_by_name("0K"), InputError);
    EXPECT_THROW(illuminant_by_name("missing/file.csv"), InputError);
}

TEST(Illuminants, ScaleToLuminance) {
    const auto s = scaled_to_luminance(illuminant_d65(), 250.0);
    EXPECT_NEAR(luminous_integral(s), 250.0, 250.0 * 1e-6);
    // luminance of 1 W m^-2 sr^-1 nm^-1 at every wavelength is 683 * sum(ybar) cd/m^2.
    EXPECT_NEAR(luminous_integral(spectral::PiecewiseLinearSpectrum::constant(1.0f)),
                683.0 * spectral::Observer::cie1931().ybar_sum(), 1e-6 * 683 * 106.9);
    const auto lux = scaled_to_illuminance(illuminant_a(), 500.0);
    EXPECT_NEAR(luminous_integral(lux), 500.0, 500.0 * 1e-6);
    EXPECT_THROW(scaled_to_luminance(spectral::PiecewiseLinearSpectrum::constant(0.0f), 1.0), InputError);
}
