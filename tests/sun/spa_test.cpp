// NREL SPA against the report's worked example and published rise/transit/set times.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "vitrail/core/error.h"
#include "vitrail/sun/spa.h"
#include "vitrail/sun/tables.h"
#include "vitrail/sun/time.h"

using namespace vitrail;
using namespace vitrail::sun;

namespace {

// Reda & Andreas (2008) section A.5: Golden, Colorado.
Observer golden() {
    Observer o;
    o.latitude_deg = 39.742476;
    o.longitude_deg = -105.1786;
    o.altitude_m = 1830.14;
    o.pressure_hPa = 820.0;
    o.temperature_C = 11.0;
    return o;
}
double example_jd() { return julian_day_ut(parse_iso8601("2003-10-17T12:30:30-07:00")); }

std::map<std::string, double> example_values() {
    const auto t = detail::read_text_table("sun/spa/spa_report_example_2003_10_17.csv");
    std::map<std::string, double> m;
    for (size_t i = 0; i < t.rows.size(); ++i) m[t.rows[i][0]] = t.number(i, 1);
    return m;
}

}  // namespace

TEST(Spa, ReportExampleZenithAzimuth) {
    const SolarPosition p = solar_position(example_jd(), golden(), 67.0);
    // Table A5.1: zenith 50.11162 deg, azimuth 194.34024 deg (printed to 1e-5 deg).
    EXPECT_NEAR(p.zenith_deg, 50.11162, 1e-5);
    EXPECT_NEAR(p.azimuth_deg, 194.34024, 1e-5);
    EXPECT_NEAR(p.elevation_deg, 90.0 - 50.11162, 1e-5);
    EXPECT_NEAR(p.earth_sun_distance_au, 0.9965422974, 1e-9);
    EXPECT_NEAR(p.equation_of_time_min, 14.641503, 2e-5);
    // The ENU vector: azimuth 194 deg is a little west of south, sun 39.9 deg up.
    const double el = p.elevation_deg * kPiD / 180.0, az = p.azimuth_deg * kPiD / 180.0;
    EXPECT_NEAR(p.direction_enu.x, std::sin(az) * std::cos(el), 1e-6);
    EXPECT_NEAR(p.direction_enu.y, std::cos(az) * std::cos(el), 1e-6);
    EXPECT_NEAR(p.direction_enu.z, std::sin(el), 1e-6);
    EXPECT_LT(p.direction_enu.x, 0.0f);  // west
    EXPECT_LT(p.direction_enu.y, 0.0f);  // south
    EXPECT_NEAR(length(p.direction_enu), 1.0f, 1e-6f);
}

TEST(Spa, ReportExampleIntermediates) {
    SpaIntermediates s;
    solar_position(example_jd(), golden(), 67.0, &s);
    auto v = example_values();
    // Tolerances: half a unit of the last printed digit plus a little (the data README's
    // verification run found all within 2.2e-6 deg).
    struct Check {
        const char* name;
        double value, tol;
    };
    const Check checks[] = {
        {"JD", s.jd, 1e-6},
        {"JDE", s.jde, 1e-9},
        {"JCE", s.jce, 1e-12},
        {"JME", s.jme, 1e-13},
        {"L0_sum", s.l_sum[0], 1e-3},
        {"L1_sum", s.l_sum[1], 1e-3},
        {"L2_sum", s.l_sum[2], 1e-3},
        {"R0_sum", s.r_sum[0], 1e-3},
        {"L", s.L, 1e-9},
        {"B", s.B, 1e-9},
        {"R", s.R_au, 1e-9},
        {"theta", s.theta, 1e-9},
        {"beta", s.beta, 1e-9},
        {"X0", s.x[0], 1e-6},
        {"X1", s.x[1], 1e-6},
        {"X2", s.x[2], 1e-6},
        {"X3", s.x[3], 1e-6},
        {"X4", s.x[4], 1e-6},
        {"delta_psi", s.delta_psi, 1e-8},
        {"delta_epsilon", s.delta_epsilon, 1e-8},
        {"epsilon0", s.epsilon0_arcsec, 1e-6},
        {"epsilon", s.epsilon, 1e-6},
        {"delta_tau", s.delta_tau, 1e-6},
        {"lambda", s.lambda, 1e-9},
        {"nu0", s.nu0, 1e-7},
        {"nu", s.nu, 1e-6},
        {"alpha", s.alpha, 1e-5},
        {"delta", s.delta, 1e-5},
        {"H", s.H, 1e-5},
        {"xi", s.xi, 1e-6},
        {"delta_alpha", s.delta_alpha, 1e-6},
        {"alpha_prime", s.alpha_prime, 1e-5},
        {"delta_prime", s.delta_prime, 1e-6},
        {"H_prime", s.H_prime, 1e-5},
        {"e0", s.e0, 1e-6},
        {"delta_e", s.delta_e, 1e-6},
        {"e", s.e, 1e-6},
        {"zenith", s.zenith, 1e-5},
        {"Gamma", s.gamma, 1e-6},
        {"azimuth", s.azimuth, 1e-5},
        {"M", s.M, 1e-9},
    };
    for (const auto& c : checks) {
        ASSERT_TRUE(v.count(c.name)) << c.name;
        EXPECT_NEAR(c.value, v[c.name], c.tol) << c.name;
    }
}

TEST(Spa, NoRefractionAtZeroPressure) {
    Observer o = golden();
    o.pressure_hPa = 0.0;
    SpaIntermediates s;
    const SolarPosition p = solar_position(example_jd(), o, 67.0, &s);
    EXPECT_EQ(s.delta_e, 0.0);
    EXPECT_DOUBLE_EQ(p.elevation_deg, p.elevation_true_deg);
    // With air, refraction lifts the sun (by ~0.016 deg at 40 deg elevation and 820 hPa).
    const SolarPosition q = solar_position(example_jd(), golden(), 67.0);
    EXPECT_NEAR(q.elevation_deg - q.elevation_true_deg, 0.016332, 1e-6);
}

TEST(Spa, RejectsOutOfRangeObserver) {
    Observer o = golden();
    o.latitude_deg = 91;
    EXPECT_THROW(solar_position(example_jd(), o), InputError);
    o = golden();
    o.longitude_deg = -180.5;
    EXPECT_THROW(solar_position(example_jd(), o), InputError);
    o = golden();
    o.pressure_hPa = -1;
    EXPECT_THROW(solar_position(example_jd(), o), InputError);
}

// Rise/transit/set of the report (Table A5.1, in UT seconds after 2003-10-17 0h): sunrise
// 13:12:43.46, transit 18:46:04.97, sunset 00:20:19.19. The report's algorithm (A.2) works on
// the UT day and limits m to 0..1, so its "sunset" is the one at 00:20 UT on 17 October, i.e.
// the evening of 16 October local time (sunsets move ~1.4 min/day in October, which is how
// this shows: the evening of the 17th is 88 s earlier). The report interpolates geocentric
// positions; ours are topocentric and root-found, so about a second apart (parallax 8.8").
TEST(SunTimes, ReportExampleGolden) {
    const double ut0 = julian_day(2003, 10, 17.0, true);
    auto sec = [&](double jd) { return (jd - ut0) * 86400.0; };
    const SunTimes t = sun_times(julian_day_ut(parse_iso8601("2003-10-17T00:00:00-07:00")), golden(), 67.0);
    ASSERT_TRUE(t.transit_jd && t.sunrise_jd && t.sunset_jd);
    EXPECT_NEAR(sec(*t.transit_jd), 67564.97, 2.0);
    EXPECT_NEAR(sec(*t.sunrise_jd), 47563.46, 2.0);
    const SunTimes before = sun_times(julian_day_ut(parse_iso8601("2003-10-16T00:00:00-07:00")), golden(), 67.0);
    ASSERT_TRUE(before.sunset_jd);
    EXPECT_NEAR(sec(*before.sunset_jd), 87619.19 - 86400.0, 2.0);
    // The transit is the highest point of the day: a minute either side is lower.
    auto el = [&](double jd) { return solar_position(jd, golden(), 67.0).elevation_deg; };
    EXPECT_GT(el(*t.transit_jd), el(*t.transit_jd - 60.0 / 86400.0));
    EXPECT_GT(el(*t.transit_jd), el(*t.transit_jd + 60.0 / 86400.0));
    EXPECT_NEAR(solar_position(*t.transit_jd, golden(), 67.0).azimuth_deg, 180.0, 1e-3);
}

// USNO Astronomical Applications "Sun and Moon data for one day", 20 March 2002, Eastern
// Standard Time (UTC-5), as quoted at http://stevekluge.com/astronomy/equinoxsunrise.html:
//   Washington DC (W77.0, N38.9): sunrise 6:12, transit 12:16, sunset 18:21
//   Cape May NJ   (W74.9, N38.9): sunrise 6:04, transit 12:07, sunset 18:12
// USNO rounds the times to the minute (+-0.5 min) and the page the coordinates to 0.1 deg
// (+-12 s), so the tolerance is 1 min + 0.5 min of rounding. Measured: rise and transit
// 0.3-0.7 min, sunset 0.5 (Cape May) and 1.1 (Washington) min earlier than USNO's figures.
TEST(SunTimes, UsnoEquinox2002) {
    struct Place {
        double lon, lat;
        int rise, transit, set;  // minutes after local midnight
    };
    const Place places[] = {{-77.0, 38.9, 6 * 60 + 12, 12 * 60 + 16, 18 * 60 + 21},
                            {-74.9, 38.9, 6 * 60 + 4, 12 * 60 + 7, 18 * 60 + 12}};
    const double day0 = julian_day_ut(parse_iso8601("2002-03-20T00:00:00-05:00"));
    for (const Place& pl : places) {
        Observer o;
        o.latitude_deg = pl.lat;
        o.longitude_deg = pl.lon;
        const SunTimes t = sun_times(day0, o);
        ASSERT_TRUE(t.transit_jd && t.sunrise_jd && t.sunset_jd);
        auto minutes = [&](double jd) { return (jd - day0) * 1440.0; };
        EXPECT_NEAR(minutes(*t.sunrise_jd), pl.rise, 1.5) << pl.lon;
        EXPECT_NEAR(minutes(*t.transit_jd), pl.transit, 1.0) << pl.lon;
        EXPECT_NEAR(minutes(*t.sunset_jd), pl.set, 1.5) << pl.lon;
    }
}

TEST(SunTimes, PolarNightAndMidnightSun) {
    Observer o;
    o.latitude_deg = 78.2;  // Longyearbyen
    o.longitude_deg = 15.6;
    const SunTimes winter = sun_times(julian_day_ut(parse_iso8601("2020-12-21T00:00:00+01:00")), o);
    EXPECT_TRUE(winter.transit_jd);
    EXPECT_FALSE(winter.sunrise_jd);
    EXPECT_FALSE(winter.sunset_jd);
    const SunTimes summer = sun_times(julian_day_ut(parse_iso8601("2020-06-21T00:00:00+01:00")), o);
    EXPECT_TRUE(summer.transit_jd);
    EXPECT_FALSE(summer.sunrise_jd);
}

// The Julian calendar had drifted by 7 days by 1250: the June solstice (greatest declination)
// fell on about 13-14 June (Julian), not the 21st.
TEST(Spa, MedievalSolsticeFallsOnJulianJune13or14) {
    Observer chartres;
    chartres.latitude_deg = 48.4478;
    chartres.longitude_deg = 1.4876;
    int best_day = 0;
    double best = -90.0;
    for (int d = 5; d <= 25; ++d) {
        const double jd = julian_day(1250, 6, d + 0.5, false);
        const double dec = solar_position(jd, chartres).declination_deg;
        if (dec > best) {
            best = dec;
            best_day = d;
        }
    }
    EXPECT_GE(best_day, 12);
    EXPECT_LE(best_day, 15);
    EXPECT_NEAR(best, 23.53, 0.03);  // obliquity in 1250 ~ 23.53 deg
}
