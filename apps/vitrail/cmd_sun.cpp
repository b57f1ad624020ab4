// vitrail sun: solar position (NREL SPA) and the clear-sky spectral irradiance at the ground
// (SPCTRAL2) for a place and a time. The JSON keys are a contract (users' scripts parse
// them): zenith_deg, azimuth_deg (from north, clockwise, east = 90), elevation_deg, air_mass,
// direction_to_sun_enu [east, north, up], wavelength_nm, extraterrestrial,
// direct_normal_irradiance (W m^-2 nm^-1). Extra keys may be added, never renamed. Below the
// horizon the irradiances are all zero, air_mass is null and the exit code is 0. See docs/sun.md.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "vitrail/core/error.h"
#include "vitrail/sun/sun.h"

namespace vitrail::app {

namespace {

struct SunArgs {
    double lat = 0, lon = 0;
    std::string time;
    double altitude_m = 0;
    std::optional<double> pressure_hPa;
    double temperature_C = 15.0;
    double ozone = 0.34, water = 1.42, aod500 = 0.084, alpha = 1.14, albedo = 0.2;
    std::string calendar = "auto";
    std::optional<double> delta_t_s;
    double min_nm = 300, max_nm = 1000, step_nm = 1;
    bool json = false;
};

// Six significant digits keep the JSON readable; nlohmann prints the shortest round trip.
double round6(double v) {
    if (v == 0.0 || !std::isfinite(v)) return v;
    return std::stod(fmt::format("{:.6g}", v));
}
nlohmann::json rounded(const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(round6(x));
    return a;
}

double integrate(const std::vector<double>& x, const std::vector<double>& y) {
    double s = 0.0;
    for (size_t i = 1; i < x.size(); ++i) s += 0.5 * (y[i] + y[i - 1]) * (x[i] - x[i - 1]);
    return s;
}

void run_sun(const SunArgs& a) {
    using namespace vitrail::sun;
    SunInput in;
    in.calendar = parse_calendar(a.calendar);
    in.time = parse_iso8601(a.time, in.calendar);
    in.observer.latitude_deg = a.lat;
    in.observer.longitude_deg = a.lon;
    in.observer.altitude_m = a.altitude_m;
    if (a.pressure_hPa && *a.pressure_hPa < 0) input_error("--pressure {} hPa must not be negative", *a.pressure_hPa);
    in.observer.pressure_hPa = a.pressure_hPa ? *a.pressure_hPa : standard_pressure_hPa(a.altitude_m);
    in.observer.temperature_C = a.temperature_C;
    in.delta_t_s = a.delta_t_s;
    in.atmosphere.ozone_atm_cm = a.ozone;
    in.atmosphere.water_cm = a.water;
    in.atmosphere.aod500 = a.aod500;
    in.atmosphere.angstrom_alpha = a.alpha;
    in.atmosphere.ground_albedo = a.albedo;
    in.grid = SpectralGrid{a.min_nm, a.max_nm, a.step_nm};
    const SunState s = compute_sun(in);
    const SolarPosition& p = s.position;
    const double el = p.elevation_deg * kPiD / 180.0, az = p.azimuth_deg * kPiD / 180.0;
    const double enu[3] = {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
    const bool greg = uses_gregorian(in.time.year, in.time.month, in.time.day, in.calendar);

    // Rise, noon and set of the local day of the given time.
    CivilTime midnight = in.time;
    midnight.hour = midnight.minute = 0;
    midnight.second = 0.0;
    const SunTimes times = sun_times(julian_day_ut(midnight, in.calendar), in.observer, in.delta_t_s);
    auto local = [&](const std::optional<double>& jd) -> nlohmann::json {
        if (!jd) return nullptr;
        return format_iso8601(*jd, in.time.utc_offset_min, in.calendar);
    };
    const auto& irr = s.irradiance;

    if (a.json) {
        nlohmann::json j;
        j["time"] = to_string(in.time);
        j["calendar"] = greg ? "gregorian" : "julian";
        j["julian_day"] = s.jd_ut;
        j["delta_t_s"] = s.delta_t_s;
        j["latitude_deg"] = a.lat;
        j["longitude_deg"] = a.lon;
        j["altitude_m"] = a.altitude_m;
        j["pressure_hPa"] = in.observer.pressure_hPa;
        j["temperature_C"] = a.temperature_C;
        j["zenith_deg"] = p.zenith_deg;
        j["azimuth_deg"] = p.azimuth_deg;
        j["elevation_deg"] = p.elevation_deg;
        j["elevation_without_refraction_deg"] = p.elevation_true_deg;
        j["air_mass"] = s.above_horizon ? nlohmann::json(s.air_mass) : nlohmann::json(nullptr);
        j["direction_to_sun_enu"] = {enu[0], enu[1], enu[2]};
        j["earth_sun_distance_au"] = p.earth_sun_distance_au;
        j["sun_angular_radius_deg"] = s.angular_radius_deg;
        j["equation_of_time_min"] = p.equation_of_time_min;
        j["sunrise"] = local(times.sunrise_jd);
        j["solar_noon"] = local(times.transit_jd);
        j["sunset"] = local(times.sunset_jd);
        j["irradiance_unit"] = "W m^-2 nm^-1";
        j["wavelength_nm"] = irr.wavelength_nm;
        j["extraterrestrial"] = rounded(irr.extraterrestrial);
        j["direct_normal_irradiance"] = rounded(irr.direct_normal);
        j["diffuse_horizontal_irradiance"] = rounded(irr.diffuse_horizontal);
        j["direct_normal_irradiance_integrated_W_m2"] = integrate(irr.wavelength_nm, irr.direct_normal);
        j["diffuse_horizontal_irradiance_integrated_W_m2"] = integrate(irr.wavelength_nm, irr.diffuse_horizontal);
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }

    auto opt = [](const nlohmann::json& v) { return v.is_null() ? std::string("none") : v.get<std::string>(); };
    std::printf("vitrail sun: %s (%s calendar), %.6f N, %.6f E, %.1f m, %.2f hPa, %.1f C\n", to_string(in.time).c_str(),
                greg ? "Gregorian" : "Julian", a.lat, a.lon, a.altitude_m, in.observer.pressure_hPa, a.temperature_C);
    std::printf("  julian day (UT)      %.6f\n", s.jd_ut);
    std::printf("  delta T              %.2f s%s\n", s.delta_t_s, a.delta_t_s ? " (given)" : " (Espenak-Meeus)");
    std::printf("  zenith               %.5f deg\n", p.zenith_deg);
    std::printf("  azimuth              %.5f deg (from north, clockwise)\n", p.azimuth_deg);
    std::printf("  elevation            %.5f deg (%.5f without refraction)\n", p.elevation_deg, p.elevation_true_deg);
    if (s.above_horizon)
        std::printf("  air mass             %.4f\n", s.air_mass);
    else
        std::printf("  air mass             none (sun below the horizon)\n");
    std::printf("  direction (E, N, U)  %.6f %.6f %.6f\n", enu[0], enu[1], enu[2]);
    std::printf("  earth-sun distance   %.8f AU\n", p.earth_sun_distance_au);
    std::printf("  sunrise              %s\n", opt(local(times.sunrise_jd)).c_str());
    std::printf("  solar noon           %s\n", opt(local(times.transit_jd)).c_str());
    std::printf("  sunset               %s\n", opt(local(times.sunset_jd)).c_str());
    std::printf("  direct normal        %.2f W/m2 over %g-%g nm\n", integrate(irr.wavelength_nm, irr.direct_normal),
                a.min_nm, a.max_nm);
    std::printf("  diffuse horizontal   %.2f W/m2 over %g-%g nm\n",
                integrate(irr.wavelength_nm, irr.diffuse_horizontal), a.min_nm, a.max_nm);
    std::printf(
        "\n  wavelength_nm  extraterrestrial  direct_normal  diffuse_horizontal   (W m^-2 nm^-1, every 10 nm; "
        "--json for all)\n");
    for (size_t i = 0; i < irr.wavelength_nm.size(); ++i) {
        const double l = irr.wavelength_nm[i];
        if (std::fmod(l, 10.0) != 0.0 && i + 1 != irr.wavelength_nm.size() && i != 0) continue;
        std::printf("  %13g  %16.5f  %13.5f  %18.5f\n", l, irr.extraterrestrial[i], irr.direct_normal[i],
                    irr.diffuse_horizontal[i]);
    }
}

}  // namespace

void add_sun_command(CLI::App& app) {
    auto a = std::make_shared<SunArgs>();
    auto* cmd = app.add_subcommand(
        "sun", "Solar position (NREL SPA) and clear-sky spectral irradiance (SPCTRAL2) for a place and time");
    cmd->add_option("--lat", a->lat, "Latitude, degrees north (-90..90)")->required();
    cmd->add_option("--lon", a->lon, "Longitude, degrees east (-180..180)")->required();
    cmd->add_option("--time", a->time, "Local time ISO 8601 with offset, e.g. 2003-10-17T12:30:30-07:00")->required();
    cmd->add_option("--altitude", a->altitude_m, "Altitude above sea level, m")->capture_default_str();
    cmd->add_option("--pressure", a->pressure_hPa,
                    "Surface pressure, hPa (default: standard atmosphere at --altitude; "
                    "0 = no refraction and no Rayleigh scattering)");
    cmd->add_option("--temperature", a->temperature_C, "Air temperature, C (refraction)")->capture_default_str();
    cmd->add_option("--ozone", a->ozone, "Ozone column, atm-cm")->capture_default_str();
    cmd->add_option("--water", a->water, "Precipitable water, cm")->capture_default_str();
    cmd->add_option("--aod500", a->aod500, "Aerosol optical depth at 500 nm")->capture_default_str();
    cmd->add_option("--alpha", a->alpha, "Angstrom exponent of the aerosol optical depth")->capture_default_str();
    cmd->add_option("--albedo", a->albedo, "Ground albedo (diffuse multiple reflections)")->capture_default_str();
    cmd->add_option("--calendar", a->calendar,
                    "Calendar of the date: auto (Julian before 1582-10-15), julian, gregorian")
        ->capture_default_str();
    cmd->add_option("--delta-t", a->delta_t_s, "TT - UT in seconds (default: Espenak-Meeus polynomials)");
    cmd->add_option("--min-nm", a->min_nm, "First output wavelength, nm (>= 300)")->capture_default_str();
    cmd->add_option("--max-nm", a->max_nm, "Last output wavelength, nm (<= 4000)")->capture_default_str();
    cmd->add_option("--step-nm", a->step_nm, "Output wavelength step, nm")->capture_default_str();
    cmd->add_flag("--json", a->json, "Machine-readable JSON on stdout");
    cmd->callback([a] { run_sun(*a); });
}

}  // namespace vitrail::app
