// CIE clear-sky radiance: normalisation to the diffuse horizontal irradiance, horizon, shape.
#include <gtest/gtest.h>

#include <cmath>

#include "vitrail/sun/sky.h"
#include "vitrail/sun/spa.h"
#include "vitrail/sun/spctral2.h"
#include "vitrail/sun/sun.h"

using namespace vitrail;
using namespace vitrail::sun;

namespace {
SkyModel sky_for_zenith(double zenith_deg, double azimuth_deg = 135.0) {
    const SpectralIrradiance s = spctral2(zenith_deg, 1.0, 1013.25, Atmosphere{}, SpectralGrid{300, 1000, 1});
    return SkyModel(enu_direction(azimuth_deg, 90.0 - zenith_deg), s.diffuse_horizontal_spectrum());
}

// Int L cos(theta) dw over the upper hemisphere with an independent rule: Gauss-free midpoint
// in (theta, absolute azimuth) with the sin(theta) Jacobian, finer than the model's own.
double horizontal_irradiance(const SkyModel& sky, float lambda_nm) {
    constexpr int kTheta = 360, kPhi = 720;
    double sum = 0.0;
    for (int i = 0; i < kTheta; ++i) {
        const double th = (i + 0.5) / kTheta * kPiD / 2.0;
        for (int j = 0; j < kPhi; ++j) {
            const double ph = (j + 0.5) / kPhi * 2.0 * kPiD;
            const Vec3f d(static_cast<float>(std::sin(th) * std::sin(ph)),
                          static_cast<float>(std::sin(th) * std::cos(ph)), static_cast<float>(std::cos(th)));
            sum += sky.radiance(d, lambda_nm) * std::cos(th) * std::sin(th);
        }
    }
    return sum * (kPiD / 2.0 / kTheta) * (2.0 * kPiD / kPhi);
}
}  // namespace

TEST(Sky, IntegratesToTheDiffuseHorizontalIrradiance) {
    for (double z : {10.0, 48.19, 75.0, 88.0}) {
        const SkyModel sky = sky_for_zenith(z);
        ASSERT_TRUE(sky.active());
        for (float l : {400.0f, 550.0f, 700.0f, 940.0f}) {
            const double dh = sky.diffuse_horizontal()(l);
            ASSERT_GT(dh, 0.0);
            EXPECT_NEAR(horizontal_irradiance(sky, l) / dh, 1.0, 2e-3) << "zenith " << z << " at " << l << " nm";
        }
    }
}

TEST(Sky, ZeroBelowHorizonAndAtNight) {
    const SkyModel sky = sky_for_zenith(40.0);
    EXPECT_EQ(sky.radiance(Vec3f(0, 1, -0.1f).operator/(length(Vec3f(0, 1, -0.1f))), 550.0f), 0.0f);
    EXPECT_EQ(sky.radiance(Vec3f(0, 0, -1), 550.0f), 0.0f);
    EXPECT_GT(sky.radiance(Vec3f(0, 0, 1), 550.0f), 0.0f);
    // Below 300 nm (outside SPCTRAL2) the sky is black, not extrapolated.
    EXPECT_EQ(sky.radiance(Vec3f(0, 0, 1), 250.0f), 0.0f);
    const SpectralIrradiance night = spctral2(100.0, 1.0, 1013.25, Atmosphere{});
    const SkyModel dark(enu_direction(0.0, -10.0), night.diffuse_horizontal_spectrum());
    EXPECT_FALSE(dark.active());
    EXPECT_EQ(dark.radiance(Vec3f(0, 0, 1), 550.0f), 0.0f);
    const SkyModel black;
    EXPECT_EQ(black.radiance(Vec3f(0, 0, 1), 550.0f), 0.0f);
}

// CIE S 011 type 12: brightest around the sun, darkest roughly 90 deg away from it; at the
// zenith the ratio to the sun-side horizon follows the closed form f(chi) phi(Z).
TEST(Sky, ShapeFollowsCieType12) {
    const double zs = 50.0, az = 135.0;
    const SkyModel sky = sky_for_zenith(zs, az);
    const Vec3f near_sun = enu_direction(az, 90.0 - zs + 5.0);
    // On the solar vertical, 90 deg from the sun (elevation 50 deg on the far side): f = 1,
    // phi = 1 - e^{-0.32/cos 40deg} = 0.342, the dark region of a clear sky; the zenith has
    // g = 0.500 and the far horizon (chi = 140 deg) g = 1.18 (horizon brightening).
    const Vec3f dark = enu_direction(az + 180.0, 50.0);
    const Vec3f far_horizon = enu_direction(az + 180.0, 0.01);
    EXPECT_GT(sky.relative(near_sun), sky.relative(Vec3f(0, 0, 1)));
    EXPECT_GT(sky.relative(Vec3f(0, 0, 1)), sky.relative(dark));
    EXPECT_GT(sky.relative(far_horizon), sky.relative(dark));
    EXPECT_NEAR(sky.shape(dark), 1.0 - std::exp(-0.32 / std::cos(40.0 * kPiD / 180.0)), 1e-5);
    // Zenith: chi = zs, Z = 0: g = (1 + 10 (e^{-3 zs} - e^{-3 pi/2}) + 0.45 cos^2 zs)(1 - e^{-0.32}).
    const double chi = zs * kPiD / 180.0;
    const double g_zenith =
        (1 + 10 * (std::exp(-3 * chi) - std::exp(-3 * kPiD / 2)) + 0.45 * std::cos(chi) * std::cos(chi)) *
        (1 - std::exp(-0.32));
    EXPECT_NEAR(sky.shape(Vec3f(0, 0, 1)), g_zenith, 1e-6);
    EXPECT_NEAR(sky.relative(Vec3f(0, 0, 1)), g_zenith / sky.normalisation(), 1e-6);
    // The four-wavelength overload agrees with the scalar one.
    spectral::SampledWavelengths w;
    for (int i = 0; i < spectral::kSpectrumSamples; ++i) w.lambda[i] = 420.0f + 90.0f * i;
    const auto r = sky.radiance(near_sun, w);
    for (int i = 0; i < spectral::kSpectrumSamples; ++i) EXPECT_FLOAT_EQ(r.v[i], sky.radiance(near_sun, w.lambda[i]));
}

TEST(ComputeSun, BundlesPositionSpectraAndSky) {
    SunInput in;
    in.time = parse_iso8601("2003-10-17T12:30:30-07:00");
    in.observer.latitude_deg = 39.742476;
    in.observer.longitude_deg = -105.1786;
    in.observer.altitude_m = 1830.14;
    in.observer.pressure_hPa = 820.0;
    in.observer.temperature_C = 11.0;
    in.delta_t_s = 67.0;
    const SunState s = compute_sun(in);
    EXPECT_NEAR(s.position.zenith_deg, 50.11162, 1e-5);
    EXPECT_TRUE(s.above_horizon);
    EXPECT_NEAR(s.air_mass, relative_air_mass(s.position.zenith_deg), 1e-12);
    EXPECT_NEAR(s.angular_radius_deg, 959.63 / 3600.0 / 0.9965422974, 1e-9);
    EXPECT_EQ(s.irradiance.wavelength_nm.size(), 701u);
    EXPECT_NEAR(s.direct_normal_dense(550.0f), s.irradiance.direct_normal[250], 1e-5);
    EXPECT_NEAR(s.direct_normal(1500.0f), s.direct_normal_dense(1500.0f), 1e-6);
    EXPECT_EQ(s.direct_normal_dense(250.0f), 0.0f);
    EXPECT_TRUE(s.sky.active());
    EXPECT_NEAR(s.sky.diffuse_horizontal()(550.0f), s.irradiance.diffuse_horizontal[250], 1e-5);
    EXPECT_FLOAT_EQ(s.sky.sun_direction().z, s.position.direction_enu.z);

    in.time = parse_iso8601("2003-10-17T00:30:00-07:00");  // night
    const SunState n = compute_sun(in);
    EXPECT_FALSE(n.above_horizon);
    EXPECT_FALSE(n.sky.active());
    EXPECT_EQ(n.direct_normal_dense.max_value(), 0.0f);
}
