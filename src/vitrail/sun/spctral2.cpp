// SPCTRAL2 (Bird & Riordan 1986); equation numbers are the report's (SERI TR-215-2436).
#include "vitrail/sun/spctral2.h"

#include <cmath>

#include "vitrail/core/error.h"
#include "vitrail/sun/tables.h"

namespace vitrail::sun {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

void check_range(const char* name, double v, double lo, double hi) {
    if (!std::isfinite(v) || v < lo || v > hi) input_error("{} = {} is outside [{}, {}]", name, v, lo, hi);
}

// The transmittances of section 2 for one wavelength and air mass (pvlib's
// _spectrl2_transmittances, which follows spectrl2_2.c).
struct Transmittances {
    double rayleigh, aerosol, water, ozone, mixed, aerosol_scattering, aerosol_absorption;
};

struct Coefficients {
    double ozone, water, mixed;
};

Transmittances transmittances(double lambda_nm, double air_mass, double ozone_mass, double pressure_hPa,
                              const Atmosphere& atm, const Coefficients& k, double tau_a, double omega) {
    Transmittances t{};
    const double l_um = lambda_nm / 1000.0;
    // Eq. 2-4 with spectrl2_2.c's 1.3366; pressure-corrected air mass M' = M p / 1013 hPa
    // (Bird uses 101300 Pa, kept for consistency with the reference code).
    const double mp = air_mass * pressure_hPa / 1013.0;
    t.rayleigh = std::exp(-mp / (std::pow(l_um, 4) * (115.6406 - 1.3366 / (l_um * l_um))));
    t.aerosol = std::exp(-tau_a * air_mass);  // eq. 2-6
    const double awm = k.water * atm.water_cm * air_mass;
    t.water = std::exp(-0.2385 * awm / std::pow(1.0 + 20.07 * awm, 0.45));  // eq. 2-8
    t.ozone = std::exp(-k.ozone * atm.ozone_atm_cm * ozone_mass);           // eq. 2-9
    const double am = k.mixed * mp;
    t.mixed = std::exp(-1.41 * am / std::pow(1.0 + 118.3 * am, 0.45));   // eq. 2-11, 118.3 as spectrl2_2.c
    t.aerosol_scattering = std::exp(-omega * tau_a * air_mass);          // eq. 3-9
    t.aerosol_absorption = std::exp(-(1.0 - omega) * tau_a * air_mass);  // eq. 3-10
    return t;
}
}  // namespace

void validate(const Atmosphere& a) {
    check_range("ozone_atm_cm", a.ozone_atm_cm, 0.0, 10.0);
    check_range("water_cm", a.water_cm, 0.0, 20.0);
    check_range("aod500", a.aod500, 0.0, 10.0);
    check_range("angstrom_alpha", a.angstrom_alpha, -1.0, 5.0);
    check_range("ground_albedo", a.ground_albedo, 0.0, 1.0);
    check_range("scattering_albedo_400nm", a.scattering_albedo_400nm, 0.0, 1.0);
    check_range("wavelength_variation", a.wavelength_variation, 0.0, 10.0);
    check_range("asymmetry", a.asymmetry, -0.99, 0.99);
}

std::vector<double> SpectralGrid::wavelengths() const {
    if (!(min_nm >= 300.0 && max_nm <= 4000.0 && max_nm >= min_nm))
        input_error("wavelength grid {}-{} nm must lie inside the model's 300-4000 nm", min_nm, max_nm);
    if (!(step_nm > 0.0) || (max_nm - min_nm) / step_nm > 1e6)
        input_error("wavelength step {} nm must be positive (and not absurdly small)", step_nm);
    std::vector<double> w;
    const long n = static_cast<long>(std::floor((max_nm - min_nm) / step_nm + 1e-9));
    for (long i = 0; i <= n; ++i) w.push_back(min_nm + static_cast<double>(i) * step_nm);
    return w;
}

double relative_air_mass(double apparent_zenith_deg) {
    if (!(apparent_zenith_deg <= 90.0)) return std::numeric_limits<double>::infinity();
    const double z = std::max(apparent_zenith_deg, 0.0);
    return 1.0 / (std::cos(z * kDeg) + 0.50572 * std::pow(96.07995 - z, -1.6364));
}

double standard_pressure_hPa(double altitude_m) {
    return 1013.25 * std::pow(std::max(1.0 - 2.25577e-5 * altitude_m, 0.0), 5.25588);
}

double extraterrestrial_W_m2_nm(double wavelength_nm, ExtraterrestrialSpectrum which) {
    if (which == ExtraterrestrialSpectrum::Spctral2) {
        const auto& t = detail::spctral2_table();
        return detail::lerp_table(t.wavelength_nm, t.et_W_m2_nm, wavelength_nm);
    }
    const auto& g = detail::astm_g173();
    return detail::lerp_table(g.wavelength_nm, g.extraterrestrial, wavelength_nm);
}

static spectral::PiecewiseLinearSpectrum to_spectrum(const std::vector<double>& l, const std::vector<double>& v) {
    std::vector<float> lf(l.begin(), l.end()), vf(v.begin(), v.end());
    return spectral::PiecewiseLinearSpectrum(std::move(lf), std::move(vf));
}
spectral::PiecewiseLinearSpectrum SpectralIrradiance::direct_normal_spectrum() const {
    return to_spectrum(wavelength_nm, direct_normal);
}
spectral::PiecewiseLinearSpectrum SpectralIrradiance::diffuse_horizontal_spectrum() const {
    return to_spectrum(wavelength_nm, diffuse_horizontal);
}

SpectralIrradiance spctral2(double apparent_zenith_deg, double earth_sun_distance_au, double pressure_hPa,
                            const Atmosphere& atm, const SpectralGrid& grid) {
    validate(atm);
    check_range("pressure_hPa", pressure_hPa, 0.0, 2000.0);
    check_range("earth_sun_distance_au", earth_sun_distance_au, 0.9, 1.1);
    if (!std::isfinite(apparent_zenith_deg)) input_error("zenith angle is not finite");
    const auto& tab = detail::spctral2_table();

    SpectralIrradiance out;
    out.wavelength_nm = grid.wavelengths();
    const size_t n = out.wavelength_nm.size();
    out.extraterrestrial.resize(n);
    out.direct_normal.assign(n, 0.0);
    out.diffuse_horizontal.assign(n, 0.0);
    const double distance_factor = 1.0 / (earth_sun_distance_au * earth_sun_distance_au);  // eq. 2-2
    for (size_t i = 0; i < n; ++i)
        out.extraterrestrial[i] =
            extraterrestrial_W_m2_nm(out.wavelength_nm[i], atm.extraterrestrial) * distance_factor;

    out.sun_up = apparent_zenith_deg < 90.0;
    if (!out.sun_up) return out;
    const double m = relative_air_mass(apparent_zenith_deg);
    out.air_mass = m;
    const double cos_z = std::cos(apparent_zenith_deg * kDeg);
    // Eq. 2-10: ozone air mass for a layer at 22 km, Earth radius 6370 km.
    const double h0 = 22.0 / 6370.0;
    const double ozone_mass = (1.0 + h0) / std::sqrt(cos_z * cos_z + 2.0 * h0);

    // Eqs. 3-11..3-15: aerosol forward-scattering fractions.
    const double alg = std::log(1.0 - atm.asymmetry);
    const double afs = alg * (1.459 + alg * (0.1595 + alg * 0.4129));
    const double bfs = alg * (0.0783 + alg * (-0.3824 - alg * 0.5874));
    const double fs = 1.0 - 0.5 * std::exp((afs + bfs * cos_z) * cos_z);
    const double fsp = 1.0 - 0.5 * std::exp((afs + bfs / 1.8) / 1.8);

    for (size_t i = 0; i < n; ++i) {
        const double l = out.wavelength_nm[i];
        const Coefficients k{detail::lerp_table(tab.wavelength_nm, tab.ozone_abs_per_cm, l),
                             detail::lerp_table(tab.wavelength_nm, tab.water_abs_per_cm, l),
                             detail::lerp_table(tab.wavelength_nm, tab.mixed_gas_abs, l)};
        const double tau_a = atm.aod500 * std::pow(l / 500.0, -atm.angstrom_alpha);  // eq. 2-7
        const double omega = atm.scattering_albedo_400nm *
                             std::exp(-atm.wavelength_variation * std::pow(std::log(l / 400.0), 2));  // 3-16
        const Transmittances t = transmittances(l, m, ozone_mass, pressure_hPa, atm, k, tau_a, omega);
        const Transmittances tp = transmittances(l, 1.8, ozone_mass, pressure_hPa, atm, k, tau_a, omega);
        const double h = out.extraterrestrial[i];
        const double id = h * t.rayleigh * t.aerosol * t.water * t.ozone * t.mixed;  // eq. 2-1
        out.direct_normal[i] = id;

        const double cs = l <= 450.0 ? std::pow(l / 1000.0 + 0.55, 1.8) : 1.0;  // eq. 3-17
        // Eq. 3-8 (spectrl2_2.c: Tu' as first factor): sky reflectivity.
        const double rs = tp.mixed * tp.water * tp.aerosol_absorption *
                          (0.5 * (1.0 - tp.rayleigh) + (1.0 - fsp) * tp.rayleigh * (1.0 - tp.aerosol_scattering));
        const double common = h * cos_z * t.ozone * t.mixed * t.water * t.aerosol_absorption;
        const double ir = common * (1.0 - std::pow(t.rayleigh, 0.95)) * 0.5;                       // eq. 3-5
        const double ia = common * std::pow(t.rayleigh, 1.5) * (1.0 - t.aerosol_scattering) * fs;  // eq. 3-6
        const double rg = atm.ground_albedo;
        const double ig = (id * cos_z + ir + ia) * rs * rg / (1.0 - rs * rg);  // eq. 3-7
        out.diffuse_horizontal[i] = (ir + ia + ig) * cs;                       // eq. 3-1, single Cs
    }
    return out;
}

}  // namespace vitrail::sun
