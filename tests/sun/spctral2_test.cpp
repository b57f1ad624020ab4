// SPCTRAL2 direct and diffuse spectra against ASTM G173-03 and physical laws.
#include <gtest/gtest.h>

#include <cmath>

#include "vitrail/core/error.h"
#include "vitrail/sun/spctral2.h"
#include "vitrail/sun/tables.h"

using namespace vitrail;
using namespace vitrail::sun;

namespace {

// The ASTM G173-03 atmosphere (SMARTS 2.9.2 inputs as the standard lists them): US Standard
// Atmosphere 1976 at sea level (1013.25 hPa), precipitable water 1.4164 cm, ozone 0.3438
// atm-cm, rural aerosol with AOD 0.084 at 500 nm, sun at 48.19 deg (air mass 1.5), spectra at
// the mean Earth-Sun distance. The project defaults round water and ozone to 1.42 and 0.34.
Atmosphere g173_atmosphere() {
    Atmosphere a;
    a.water_cm = 1.4164;
    a.ozone_atm_cm = 0.3438;
    a.aod500 = 0.084;
    return a;
}
constexpr double kG173Zenith = 48.19;

double integrate(const std::vector<double>& x, const std::vector<double>& y, double a, double b) {
    double s = 0.0;
    for (size_t i = 1; i < x.size(); ++i)
        if (x[i - 1] >= a && x[i] <= b) s += 0.5 * (y[i] + y[i - 1]) * (x[i] - x[i - 1]);
    return s;
}

}  // namespace

// Kasten & Young (1989): m(0) = 1/(1 + 0.50572 * 96.07995^-1.6364) = 0.99971, m(60 deg) = 1.9943,
// m(90 deg) = 37.92 (computed from their eq. 3 by hand).
TEST(AirMass, KastenYoung) {
    EXPECT_NEAR(relative_air_mass(0.0), 0.99971, 2e-5);
    EXPECT_NEAR(relative_air_mass(60.0), 1.9943, 2e-4);
    EXPECT_NEAR(relative_air_mass(90.0), 37.92, 0.02);
    EXPECT_NEAR(relative_air_mass(kG173Zenith), 1.498, 1e-3);  // G173's 1.5 is sec(48.19 deg)
    EXPECT_TRUE(std::isinf(relative_air_mass(90.5)));
    EXPECT_NEAR(standard_pressure_hPa(0.0), 1013.25, 1e-9);
    EXPECT_NEAR(standard_pressure_hPa(1500.0), 845.6, 0.1);  // ISA table: 845.6 hPa at 1500 m
}

// G173's direct+circumsolar column is SMARTS run on G173's AM0 column, so with that AM0 the
// comparison isolates SPCTRAL2's transmittances. SPCTRAL2's coefficients are ~10 nm apart and
// G173 resolves lines at 0.5-1 nm, hence the per-point tolerance of 10%.
TEST(Spctral2, MatchesAstmG173DirectCircumsolar) {
    const auto& g = detail::astm_g173();
    const SpectralIrradiance s = spctral2(kG173Zenith, 1.0, 1013.25, g173_atmosphere(), SpectralGrid{400, 700, 1});
    ASSERT_TRUE(s.sun_up);
    double worst = 0.0;
    for (double l = 400; l <= 700; l += 10) {
        const double ref = detail::lerp_table(g.wavelength_nm, g.direct_circumsolar, l);
        const double ours = s.direct_normal[static_cast<size_t>(l - 400)];
        EXPECT_NEAR(ours / ref, 1.0, 0.10) << l << " nm: " << ours << " vs G173 " << ref;
        worst = std::max(worst, std::abs(ours / ref - 1.0));
    }
    std::vector<double> ref_y;
    for (double l : s.wavelength_nm) ref_y.push_back(detail::lerp_table(g.wavelength_nm, g.direct_circumsolar, l));
    const double ours_int = integrate(s.wavelength_nm, s.direct_normal, 400, 700);
    const double ref_int = integrate(s.wavelength_nm, ref_y, 400, 700);
    EXPECT_NEAR(ours_int / ref_int, 1.0, 0.05) << ours_int << " vs " << ref_int;
    std::printf("G173 400-700 nm: ours %.2f W/m2, G173 %.2f W/m2 (ratio %.4f); worst 10 nm point %.1f%%\n", ours_int,
                ref_int, ours_int / ref_int, 100 * worst);
}

TEST(Spctral2, BirdTableAm0AgreesWithG173Am0) {
    // Both AM0 spectra integrate to within 2% over 400-700 nm (they differ line by line).
    const SpectralGrid grid{400, 700, 1};
    const auto w = grid.wavelengths();
    std::vector<double> a, b;
    for (double l : w) {
        a.push_back(extraterrestrial_W_m2_nm(l, ExtraterrestrialSpectrum::AstmG173));
        b.push_back(extraterrestrial_W_m2_nm(l, ExtraterrestrialSpectrum::Spctral2));
    }
    EXPECT_NEAR(integrate(w, b, 400, 700) / integrate(w, a, 400, 700), 1.0, 0.02);
}

TEST(Spctral2, RedderWithAirMass) {
    double prev = 0.0;
    for (double m : {1.0, 2.0, 3.0, 4.0, 5.0}) {
        // Zenith for a given Kasten-Young air mass, by bisection.
        double lo = 0, hi = 89.9;
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (lo + hi);
            (relative_air_mass(mid) < m ? lo : hi) = mid;
        }
        const SpectralIrradiance s = spctral2(lo, 1.0, 1013.25, Atmosphere{}, SpectralGrid{450, 650, 200});
        EXPECT_NEAR(s.air_mass, std::max(m, 0.99971), 1e-3);
        const double ratio = s.direct_normal[1] / s.direct_normal[0];
        EXPECT_GT(ratio, prev) << "AM" << m;
        prev = ratio;
    }
}

TEST(Spctral2, ZeroBelowHorizon) {
    const SpectralIrradiance s = spctral2(95.0, 1.0, 1013.25, Atmosphere{});
    EXPECT_FALSE(s.sun_up);
    EXPECT_TRUE(std::isinf(s.air_mass));
    for (size_t i = 0; i < s.wavelength_nm.size(); ++i) {
        EXPECT_EQ(s.direct_normal[i], 0.0);
        EXPECT_EQ(s.diffuse_horizontal[i], 0.0);
    }
    EXPECT_GT(s.extraterrestrial[200], 1.0);  // 500 nm, ~1.9 W/m2/nm
    EXPECT_EQ(s.wavelength_nm.size(), 701u);
}

// A vacuum (no air, no aerosols, no absorbers) transmits the AM0 spectrum, scaled by 1/R^2.
TEST(Spctral2, VacuumTransmitsTheExtraterrestrialSpectrum) {
    Atmosphere a;
    a.ozone_atm_cm = a.water_cm = a.aod500 = 0.0;
    const SpectralIrradiance s = spctral2(30.0, 0.98, 0.0, a);
    for (size_t i = 0; i < s.wavelength_nm.size(); i += 50) {
        const double et = extraterrestrial_W_m2_nm(s.wavelength_nm[i], a.extraterrestrial) / (0.98 * 0.98);
        EXPECT_NEAR(s.direct_normal[i], et, 1e-12 * et);
        EXPECT_NEAR(s.extraterrestrial[i], et, 1e-12 * et);
        EXPECT_NEAR(s.diffuse_horizontal[i], 0.0, 1e-12);
    }
}

// Bird's Rayleigh formula (eq. 2-4) against the independent fit of Hansen & Travis (1974),
// Space Sci. Rev. 16, 527, eq. 2.29, for 1013 hPa: tau = 0.008569 l^-4 (1 + 0.0113 l^-2 +
// 0.00013 l^-4), l in um (0.1436 at 500 nm). Within 2% (measured: ~1%).
TEST(Spctral2, RayleighOpticalDepthMatchesHansenTravis) {
    Atmosphere a;
    a.ozone_atm_cm = a.water_cm = a.aod500 = 0.0;
    const double m = relative_air_mass(0.0);
    // Up to 650 nm: the O2 band at 690 nm (mixed gases, not switchable) would add absorption.
    const SpectralIrradiance s = spctral2(0.0, 1.0, 1013.0, a, SpectralGrid{400, 650, 50});
    for (size_t i = 0; i < s.wavelength_nm.size(); ++i) {
        const double l = s.wavelength_nm[i] / 1000.0;
        const double ht = 0.008569 * std::pow(l, -4) * (1 + 0.0113 * std::pow(l, -2) + 0.00013 * std::pow(l, -4));
        const double tau = -std::log(s.direct_normal[i] / s.extraterrestrial[i]) / m;
        EXPECT_NEAR(tau / ht, 1.0, 0.02) << s.wavelength_nm[i];
    }
}

TEST(Spctral2, DiffuseIsBluerThanDirectAndPlausible) {
    const SpectralIrradiance s = spctral2(kG173Zenith, 1.0, 1013.25, g173_atmosphere(), SpectralGrid{300, 4000, 1});
    const size_t i450 = 150, i650 = 350;
    EXPECT_GT(s.diffuse_horizontal[i450] / s.diffuse_horizontal[i650], s.direct_normal[i450] / s.direct_normal[i650]);
    for (double v : s.diffuse_horizontal) EXPECT_GE(v, 0.0);
    // Broadband: G173's direct integrates to 900 W/m2; ours within 5%. The clear-sky diffuse
    // horizontal at AM1.5 with AOD 0.084 is of the order of 60-120 W/m2.
    const double dni = integrate(s.wavelength_nm, s.direct_normal, 300, 4000);
    const double dhi = integrate(s.wavelength_nm, s.diffuse_horizontal, 300, 4000);
    EXPECT_NEAR(dni / 900.1, 1.0, 0.05) << dni;
    EXPECT_GT(dhi, 50.0);
    EXPECT_LT(dhi, 130.0);
    std::printf("AM1.5 broadband: DNI %.1f W/m2 (G173 900.1), DHI %.1f W/m2\n", dni, dhi);
}

TEST(Spctral2, RejectsBadParameters) {
    Atmosphere a;
    a.water_cm = -1;
    EXPECT_THROW(spctral2(30, 1, 1013, a), InputError);
    EXPECT_THROW(spctral2(30, 1, -5, Atmosphere{}), InputError);
    EXPECT_THROW(spctral2(30, 1, 1013, Atmosphere{}, SpectralGrid{250, 1000, 1}), InputError);
    EXPECT_THROW(spctral2(30, 1, 1013, Atmosphere{}, SpectralGrid{300, 1000, 0}), InputError);
}

TEST(Spctral2, PiecewiseLinearSpectrumMatchesTable) {
    const SpectralIrradiance s = spctral2(30.0, 1.0, 1013.25, Atmosphere{});
    const auto pl = s.direct_normal_spectrum();
    EXPECT_EQ(pl.min_nm(), 300.0f);
    EXPECT_EQ(pl.max_nm(), 1000.0f);
    EXPECT_NEAR(pl(550.5f), 0.5 * (s.direct_normal[250] + s.direct_normal[251]), 1e-5);
}
