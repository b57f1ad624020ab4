#pragma once
// Solar position: the NREL Solar Position Algorithm (I. Reda and A. Andreas, "Solar Position
// Algorithm for Solar Radiation Applications", NREL/TP-560-34302, 2003, revised January 2008),
// stated valid from -2000 to 6000 with +-0.0003 deg uncertainty given the right Delta T.
// Periodic terms (Tables A4.2, A4.3) are read from data/sun/spa/ at first use.
//
// Axes: azimuth from north, clockwise (east = 90 deg); ENU direction = (east, north, up),
// which is also the scene's world frame (x east, y north, z up).
#include <optional>

#include "vitrail/core/math.h"

namespace vitrail::sun {

// Where the observer stands and the air around them (refraction only).
struct Observer {
    double latitude_deg = 0.0;      // north positive, [-90, 90]
    double longitude_deg = 0.0;     // east positive, [-180, 180]
    double altitude_m = 0.0;        // above the ellipsoid / sea level
    double pressure_hPa = 1013.25;  // 0 disables refraction
    double temperature_C = 15.0;
};
// Throws InputError naming the field if a value is out of range.
void validate(const Observer& obs);

// Every intermediate of the report's procedure (section 3), in its own symbols; degrees unless
// stated. Exposed so the tests can compare against Table A5.1.
struct SpaIntermediates {
    double jd = 0, jde = 0, jc = 0, jce = 0, jme = 0;
    double l_sum[6] = {}, b_sum[2] = {}, r_sum[5] = {};  // 1e-8 rad / 1e-8 AU
    double L = 0, B = 0, R_au = 0;                       // heliocentric longitude, latitude, radius
    double theta = 0, beta = 0;                          // geocentric longitude, latitude
    double x[5] = {};                                    // X0..X4
    double delta_psi = 0, delta_epsilon = 0, epsilon0_arcsec = 0, epsilon = 0;
    double delta_tau = 0, lambda = 0;                      // aberration, apparent sun longitude
    double nu0 = 0, nu = 0;                                // mean / apparent sidereal time at Greenwich
    double alpha = 0, delta = 0;                           // geocentric right ascension, declination
    double H = 0, xi = 0, delta_alpha = 0;                 // hour angle, parallax
    double alpha_prime = 0, delta_prime = 0, H_prime = 0;  // topocentric
    double e0 = 0, delta_e = 0, e = 0;                     // elevation without / refraction / with
    double zenith = 0, gamma = 0, azimuth = 0;             // gamma: astronomers' azimuth (from south)
    double M = 0, eot_min = 0;                             // sun mean longitude, equation of time
};

struct SolarPosition {
    double jd_ut = 0, delta_t_s = 0;
    double zenith_deg = 0;          // topocentric, refracted (apparent)
    double azimuth_deg = 0;         // from north, clockwise, [0, 360)
    double elevation_deg = 0;       // 90 - zenith
    double elevation_true_deg = 0;  // without refraction
    double earth_sun_distance_au = 1;
    double right_ascension_deg = 0, declination_deg = 0;  // topocentric
    double hour_angle_deg = 0;                            // topocentric, [0, 360)
    double equation_of_time_min = 0;
    Vec3f direction_enu;  // unit vector to the sun (apparent position)
};

// The report's default Delta T is the caller's; without one, delta_t_seconds_for_jd().
SolarPosition solar_position(double jd_ut, const Observer& obs, std::optional<double> delta_t_s = std::nullopt,
                             SpaIntermediates* details = nullptr);

// Unit ENU vector for an azimuth (from north, clockwise) and an elevation, in degrees.
Vec3f enu_direction(double azimuth_deg, double elevation_deg);

// The transit (solar noon) within [jd_start_ut, jd_start_ut + 1) and the sunrise and sunset
// around it (for a day in local time they fall in that day except very near the poles), found
// numerically with the full SPA: transit = the instant the topocentric hour angle crosses 0
// (the sun's highest point to within a second), rise/set = the geometric centre of the disc
// at `horizon_deg` (-0.8333 deg: 34' of standard refraction plus 16' of semi-diameter, the
// USNO / NOAA / report A.2 convention). Empty when there is none that day (polar day/night).
struct SunTimes {
    std::optional<double> sunrise_jd, transit_jd, sunset_jd;
};
SunTimes sun_times(double jd_start_ut, const Observer& obs, std::optional<double> delta_t_s = std::nullopt,
                   double horizon_deg = -0.8333);

}  // namespace vitrail::sun
