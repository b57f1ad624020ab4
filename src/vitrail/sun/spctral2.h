#pragma once
// Spectral direct normal and diffuse horizontal irradiance at the ground under a cloudless
// sky: the Bird & Riordan SPCTRAL2 model (R. E. Bird and C. Riordan, J. Climate Appl.
// Meteorol. 25, 87-97, 1986; SERI TR-215-2436, 1984) in the form of NREL's spectrl2_2.c as
// pvlib implements it (pvlib/spectrum/spectrl2.py): Rayleigh 1.3366, mixed gas 118.3, Kasten &
// Young (1989) air mass, single Cs factor, Tu' in eq. 3-8.
//
// Parameters (struct Atmosphere)
// | key                       | unit   | default | meaning                                          |
// |---------------------------|--------|---------|--------------------------------------------------|
// | ozone_atm_cm              | atm-cm | 0.34    | ozone column (G173: 0.3438)                      |
// | water_cm                  | cm     | 1.42    | precipitable water (G173: 1.4164)                |
// | aod500                    | 1      | 0.084   | aerosol optical depth at 500 nm (G173 value)     |
// | angstrom_alpha            | 1      | 1.14    | Angstrom exponent, tau = aod500 (l/500nm)^-alpha |
// | ground_albedo             | 1      | 0.2     | for the multiple-reflection diffuse term         |
// | scattering_albedo_400nm   | 1      | 0.945   | aerosol single-scattering albedo (rural, B&R)    |
// | wavelength_variation      | 1      | 0.095   | omega(l) = omega400 exp(-wvf ln(l/400)^2)        |
// | asymmetry                 | 1      | 0.65    | aerosol asymmetry factor <cos>                   |
// | extraterrestrial          | -      | G173    | AM0 spectrum: ASTM G173-03 column or B&R table   |
// The surface pressure (hPa) is passed separately: it is the observer's.
#include <limits>
#include <vector>

#include "vitrail/spectral/spectrum.h"

namespace vitrail::sun {

enum class ExtraterrestrialSpectrum {
    AstmG173,  // ASTM G173-03 AM0 column (0.5-1 nm, 280-4000 nm; the spectrum G173 was computed from)
    Spctral2,  // Bird & Riordan's own 122-point table (~10 nm), linearly interpolated
};

struct Atmosphere {
    double ozone_atm_cm = 0.34;
    double water_cm = 1.42;
    double aod500 = 0.084;
    double angstrom_alpha = 1.14;
    double ground_albedo = 0.2;
    double scattering_albedo_400nm = 0.945;
    double wavelength_variation = 0.095;
    double asymmetry = 0.65;
    ExtraterrestrialSpectrum extraterrestrial = ExtraterrestrialSpectrum::AstmG173;
};
void validate(const Atmosphere& a);  // InputError naming the field

// Output wavelengths: min_nm, min_nm + step_nm, ... <= max_nm, inside the model's 300-4000 nm.
struct SpectralGrid {
    double min_nm = 300.0, max_nm = 1000.0, step_nm = 1.0;
    std::vector<double> wavelengths() const;  // InputError if the grid is invalid
};

// Relative optical air mass, Kasten & Young (1989), Appl. Opt. 28, 4735, eq. 3:
// m = 1 / (cos z + 0.50572 (96.07995 - z)^-1.6364), z = apparent zenith in degrees.
// +infinity for z > 90 deg (the sun below the horizon).
double relative_air_mass(double apparent_zenith_deg);

// Standard-atmosphere pressure at an altitude (ICAO 1993 / ISO 2533 troposphere):
// p = 1013.25 (1 - 2.25577e-5 h)^5.25588 hPa.
double standard_pressure_hPa(double altitude_m);

struct SpectralIrradiance {
    std::vector<double> wavelength_nm;
    std::vector<double> extraterrestrial;                       // W m^-2 nm^-1 at the actual Earth-Sun distance
    std::vector<double> direct_normal;                          // W m^-2 nm^-1, normal to the beam
    std::vector<double> diffuse_horizontal;                     // W m^-2 nm^-1, on a horizontal plane
    double air_mass = std::numeric_limits<double>::infinity();  // relative (Kasten & Young)
    bool sun_up = false;
    spectral::PiecewiseLinearSpectrum direct_normal_spectrum() const;
    spectral::PiecewiseLinearSpectrum diffuse_horizontal_spectrum() const;
};

// Bird & Riordan (1986) eqs. 2-1..2-11 (direct) and 3-1..3-17 (diffuse). Sun below the
// horizon (apparent zenith >= 90 deg): direct and diffuse are all zero.
SpectralIrradiance spctral2(double apparent_zenith_deg, double earth_sun_distance_au, double pressure_hPa,
                            const Atmosphere& atm, const SpectralGrid& grid = {});

// The AM0 spectrum at 1 AU chosen by `which`, at one wavelength (0 outside its table).
double extraterrestrial_W_m2_nm(double wavelength_nm, ExtraterrestrialSpectrum which);

}  // namespace vitrail::sun
