#include "vitrail/color/illuminants.h"

#include <cctype>
#include <cmath>
#include <filesystem>

#include "vitrail/color/xyz.h"
#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::color {

using spectral::PiecewiseLinearSpectrum;

namespace {
PiecewiseLinearSpectrum load(const char* file) {
    return spectral::read_spectrum_csv(data_file(std::string("illuminants/") + file).string());
}
const spectral::CsvTable& daylight_basis() {
    static const spectral::CsvTable t =
        spectral::read_csv_table(data_file("illuminants/cie_daylight_basis_S0_S1_S2_5nm.csv").string(), true);
    return t;
}
}  // namespace

const PiecewiseLinearSpectrum& illuminant_a() {
    static const PiecewiseLinearSpectrum s = load("cie_illuminant_A_1nm.csv");
    return s;
}
const PiecewiseLinearSpectrum& illuminant_d65() {
    static const PiecewiseLinearSpectrum s = load("cie_illuminant_D65_5nm.csv");
    return s;
}
const PiecewiseLinearSpectrum& illuminant_d50() {
    static const PiecewiseLinearSpectrum s = load("cie_illuminant_D50_5nm.csv");
    return s;
}
const PiecewiseLinearSpectrum& illuminant_e() {
    static const PiecewiseLinearSpectrum s = PiecewiseLinearSpectrum::constant(100.0f);
    return s;
}

DaylightChromaticity daylight_chromaticity(double T) {
    if (!(T >= 4000.0 && T <= 25000.0))
        input_error("daylight CCT {} K is outside the CIE daylight locus range 4000-25000 K", T);
    // CIE 015:2018 eq. 4.7 (4000-7000 K) and 4.8 (7000-25000 K).
    double x;
    if (T <= 7000.0)
        x = -4.6070e9 / (T * T * T) + 2.9678e6 / (T * T) + 0.09911e3 / T + 0.244063;
    else
        x = -2.0064e9 / (T * T * T) + 1.9018e6 / (T * T) + 0.24748e3 / T + 0.237040;
    // eq. 4.9
    const double y = -3.000 * x * x + 2.870 * x - 0.275;
    return {x, y};
}

DaylightFactors daylight_factors(double T, bool round3) {
    const auto c = daylight_chromaticity(T);
    // CIE 015:2018 eq. 4.10
    const double m = 0.0241 + 0.2562 * c.x - 0.7341 * c.y;
    DaylightFactors f{(-1.3515 - 1.7703 * c.x + 5.9114 * c.y) / m, (0.0300 - 31.4424 * c.x + 30.0717 * c.y) / m};
    if (round3) {
        f.m1 = std::round(f.m1 * 1000.0) / 1000.0;
        f.m2 = std::round(f.m2 * 1000.0) / 1000.0;
    }
    return f;
}

PiecewiseLinearSpectrum cie_daylight(double T, bool round3) { return cie_daylight(daylight_factors(T, round3)); }

PiecewiseLinearSpectrum cie_daylight(DaylightFactors f) {
    const auto& t = daylight_basis();
    std::vector<float> l, v;
    for (const auto& r : t.rows) {
        l.push_back(static_cast<float>(r[0]));
        v.push_back(static_cast<float>(r[1] + f.m1 * r[2] + f.m2 * r[3]));
    }
    return PiecewiseLinearSpectrum(std::move(l), std::move(v));
}

double named_daylight_cct_K(double nominal_K) { return nominal_K * 1.4388 / 1.4380; }

double planck_W_m2_sr_nm(double lambda_nm, double T) {
    constexpr double h = 6.62607015e-34;  // J s (exact, CODATA 2018)
    constexpr double c = 299792458.0;     // m/s (exact)
    constexpr double kb = 1.380649e-23;   // J/K (exact)
    if (!(T > 0.0) || !(lambda_nm > 0.0)) return 0.0;
    const double l = lambda_nm * 1e-9;
    const double b = 2.0 * h * c * c / (l * l * l * l * l) / std::expm1(h * c / (l * kb * T));  // per m
    return b * 1e-9;                                                                            // per nm
}

PiecewiseLinearSpectrum blackbody(double T, bool normalise) {
    if (!(T > 0.0) || !std::isfinite(T)) input_error("blackbody temperature {} K must be positive", T);
    std::vector<float> l, v;
    const double k = normalise ? 100.0 / planck_W_m2_sr_nm(560.0, T) : 1.0;
    for (int nm = 200; nm <= 2500; ++nm) {
        l.push_back(static_cast<float>(nm));
        v.push_back(static_cast<float>(planck_W_m2_sr_nm(nm, T) * k));
    }
    return PiecewiseLinearSpectrum(std::move(l), std::move(v));
}

namespace {
bool all_digits(const std::string& s, bool allow_point) {
    if (s.empty()) return false;
    bool point = false;
    for (char ch : s) {
        if (ch == '.' && allow_point && !point) {
            point = true;
            continue;
        }
        if (!std::isdigit(static_cast<unsigned char>(ch))) return false;
    }
    return true;
}
}  // namespace

PiecewiseLinearSpectrum illuminant_by_name(const std::string& name) {
    std::string u = name;
    for (char& ch : u) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (u == "D65") return illuminant_d65();
    if (u == "D50") return illuminant_d50();
    if (u == "A") return illuminant_a();
    if (u == "E") return illuminant_e();
    if (u.size() >= 2 && u[0] == 'D' && all_digits(u.substr(1), false) && u.size() <= 4)
        return cie_daylight(named_daylight_cct_K(std::stod(u.substr(1)) * 100.0), true);
    if (u.size() >= 2 && u.back() == 'K' && all_digits(u.substr(0, u.size() - 1), true))
        return blackbody(std::stod(u.substr(0, u.size() - 1)), true);
    std::error_code ec;
    if (std::filesystem::is_regular_file(name, ec)) return spectral::read_spectrum_csv(name);
    if (name.find('/') != std::string::npos || name.find(".csv") != std::string::npos)
        input_error("{}: cannot open illuminant file", name);
    input_error(
        "unknown illuminant '{}' (expected D65, D50, A, E, D<nn> e.g. D75, <T>K e.g. 3000K, "
        "or the path of a CSV file)",
        name);
}

double luminous_integral(const PiecewiseLinearSpectrum& s) {
    return emission_xyz([&](float l) { return s(l); })[1];
}

PiecewiseLinearSpectrum scaled_to_luminance(PiecewiseLinearSpectrum s, double target) {
    const double y = luminous_integral(s);
    if (!(y > 0.0)) input_error("cannot scale a spectrum with no visible power to {} cd/m^2 (or lux)", target);
    s.scale(static_cast<float>(target / y));
    return s;
}

PiecewiseLinearSpectrum scaled_to_illuminance(PiecewiseLinearSpectrum s, double lux) {
    return scaled_to_luminance(std::move(s), lux);
}

Vec3d white_xyz(const PiecewiseLinearSpectrum& illum, const spectral::Observer& observer) {
    Vec3d w = cmf_sum([&](float l) { return illum(l); }, observer);
    const double y = w[1];
    for (double& v : w) v /= y;
    return w;
}

}  // namespace vitrail::color
