#pragma once
// CIE standard illuminants, the CIE daylight series, Planck's blackbody, a name lookup, and
// scaling of a spectrum to a photometric quantity.
//
// Tables (data/illuminants/, provenance in its README): A, D65 (300-830 nm, 5 nm), D50
// (300-780 nm, 5 nm; held constant beyond 780 nm like every PiecewiseLinearSpectrum), the
// daylight basis S0, S1, S2 (300-830 nm, 5 nm). E is 100 at every wavelength. All relative
// spectra are normalised to 100 at 560 nm.
#include <string>

#include "vitrail/color/matrix.h"
#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::color {

const spectral::PiecewiseLinearSpectrum& illuminant_a();
const spectral::PiecewiseLinearSpectrum& illuminant_d65();
const spectral::PiecewiseLinearSpectrum& illuminant_d50();
const spectral::PiecewiseLinearSpectrum& illuminant_e();

// CIE daylight locus, CIE 015:2018 eqs. 4.7-4.9: chromaticity (x_D, y_D) of daylight of
// correlated colour temperature T (4000 K <= T <= 25000 K, InputError outside).
struct DaylightChromaticity {
    double x = 0, y = 0;
};
DaylightChromaticity daylight_chromaticity(double cct_K);
// The factors of S1 and S2, CIE 015:2018 eq. 4.10 (M1, M2), optionally rounded to 3 decimals
// as the CIE did for its tabulated D50, D55, D65, D75.
struct DaylightFactors {
    double m1 = 0, m2 = 0;
};
DaylightFactors daylight_factors(double cct_K, bool round_to_3_decimals);
// Note: the CIE's own D50 factors (-1.040, 0.367) are not what eq. 4.10 gives at 5003 K
// (-1.039, 0.363): the D50 table predates the current formulae. D65's (-0.295, -0.689) are.
// S(lambda) = S0 + M1 S1 + M2 S2 on the basis' 5 nm grid 300-830 nm (100 at 560 nm).
spectral::PiecewiseLinearSpectrum cie_daylight(double cct_K, bool round_to_3_decimals = false);
spectral::PiecewiseLinearSpectrum cie_daylight(DaylightFactors m);
// The CCT the CIE uses for the named daylight illuminant "D<nn>": nn * 100 * 1.4388 / 1.4380
// (the change of c2 since 1931; CIE 015:2018 §4.1), e.g. 6504 K for D65.
double named_daylight_cct_K(double nominal_K);

// Planck's law, spectral radiance of a blackbody in W m^-2 sr^-1 nm^-1 at temperature T
// (CODATA 2018 exact h, c, k_B).
double planck_W_m2_sr_nm(double lambda_nm, double temperature_K);
// Blackbody on a 1 nm grid 200-2500 nm, absolute (W m^-2 sr^-1 nm^-1) or normalised to 100
// at 560 nm.
spectral::PiecewiseLinearSpectrum blackbody(double temperature_K, bool normalise_to_560 = true);

// "D65", "D50", "A", "E" (tables), "D<digits>" (daylight at named_daylight_cct_K(digits*100),
// M rounded to 3 decimals; e.g. D75), "<T>K" (blackbody at T kelvin, 100 at 560 nm, e.g.
// 3000K), or a CSV file path (header + wavelength_nm,value rows). InputError for anything
// else, listing the valid forms.
spectral::PiecewiseLinearSpectrum illuminant_by_name(const std::string& name);

// Luminance (cd/m^2) of a spectral radiance, or illuminance (lux) of a spectral irradiance:
// 683 lm/W * sum over 360-830 nm (1 nm) of S * ybar (CIE 1931).
double luminous_integral(const spectral::PiecewiseLinearSpectrum& s);
// The spectrum scaled so that luminous_integral equals cd_m2 (an emitter's radiance) or lux
// (an irradiance); InputError if the spectrum has no luminous content.
spectral::PiecewiseLinearSpectrum scaled_to_luminance(spectral::PiecewiseLinearSpectrum s, double cd_m2);
spectral::PiecewiseLinearSpectrum scaled_to_illuminance(spectral::PiecewiseLinearSpectrum s, double lux);

// XYZ of an illuminant's white with Y = 1, for the observer (CIE 1931 2 degree by default).
Vec3d white_xyz(const spectral::PiecewiseLinearSpectrum& illuminant,
                const spectral::Observer& observer = spectral::Observer::cie1931());

}  // namespace vitrail::color
