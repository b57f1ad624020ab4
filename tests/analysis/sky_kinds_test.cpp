// The CIE skies of sun/sky.h: the standard overcast sky against its closed forms, the general
// skies' table, Krochmann & Seidl's level and the sky-kind names.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vitrail/core/error.h"
#include "light_helpers.h"
#include "vitrail/spectral/observer.h"
#include "vitrail/sun/sun.h"

using namespace vitrail;

namespace {
constexpr double kPiT = std::numbers::pi;
sun::CieSkyParameters overcast() {
    sun::SkySpec s;
    s.kind = sun::SkySpec::Kind::Overcast;
    return s.parameters();
}
Vec3f from_elevation(double elev_deg, double az_deg) {
    const double e = elev_deg * kPiT / 180, a = az_deg * kPiT / 180;
    return {static_cast<float>(std::cos(e) * std::sin(a)), static_cast<float>(std::cos(e) * std::cos(a)),
            static_cast<float>(std::sin(e))};
}
sun::SunInput paris_noon(const std::string& sky) {
    sun::SunInput in;
    in.time = sun::parse_iso8601("2025-06-21T13:50:00+02:00");
    in.observer.latitude_deg = 48.85;
    in.observer.longitude_deg = 2.35;
    in.grid = {300.0, 2500.0, 1.0};
    in.sky = sun::parse_sky_kind(sky, "test");
    return in;
}
}  // namespace

TEST(CieOvercast, LuminanceFollowsMoonSpencer) {
    // L(gamma) / L_z = (1 + 2 sin gamma) / 3 at every elevation and azimuth, whatever the sun.
    const auto flat = spectral::PiecewiseLinearSpectrum::constant(1.0f);
    const sun::SkyModel sky(from_elevation(35, 120), flat, overcast());
    const double lz = sky.relative({0, 0, 1});
    for (double elev : {2.0, 10.0, 30.0, 45.0, 60.0, 80.0})
        for (double az : {0.0, 120.0, 250.0}) {
            const double expected = (1 + 2 * std::sin(elev * kPiT / 180)) / 3;
            EXPECT_NEAR(sky.relative(from_elevation(elev, az)) / lz, expected, 1e-5) << elev << " " << az;
        }
}

TEST(CieOvercast, HorizontalIlluminanceIsSevenPiNinthsOfTheZenith) {
    // E_h = Int L cos dw = 2 pi L_z Int_0^1 (1 + 2 mu) mu / 3 dmu = 7 pi / 9 L_z: the model's
    // normalisation, and the zenith radiance times 7 pi / 9 gives back the horizontal irradiance.
    const auto flat = spectral::PiecewiseLinearSpectrum::constant(2.5f);
    const sun::SkyModel sky(from_elevation(20, 0), flat, overcast());
    EXPECT_NEAR(sky.normalisation() / sky.shape({0, 0, 1}), 7 * kPiT / 9, 1e-4);
    EXPECT_NEAR(sky.radiance({0, 0, 1}, 555.0f) * 7 * kPiT / 9, 2.5, 2.5e-4);
}

TEST(CieGeneralSkies, TableAndUniformSky) {
    // Type 12 is the clear sky the renderer always had; type 5 is the uniform sky (L = E / pi).
    const auto p12 = sun::cie_general_sky(12);
    const sun::CieSkyParameters clear;
    EXPECT_EQ(p12.a, clear.a);
    EXPECT_EQ(p12.b, clear.b);
    EXPECT_EQ(p12.c, clear.c);
    EXPECT_EQ(p12.d, clear.d);
    EXPECT_EQ(p12.e, clear.e);
    const auto p1 = sun::cie_general_sky(1);
    EXPECT_EQ(p1.a, 4.0);
    EXPECT_EQ(p1.b, -0.7);
    const auto p15 = sun::cie_general_sky(15);
    EXPECT_EQ(p15.c, 24.0);
    EXPECT_EQ(p15.d, -2.8);
    const auto flat = spectral::PiecewiseLinearSpectrum::constant(1.0f);
    const sun::SkyModel uniform(from_elevation(40, 180), flat, sun::cie_general_sky(5));
    for (double elev : {5.0, 40.0, 85.0}) EXPECT_NEAR(uniform.relative(from_elevation(elev, 30)), 1 / kPiT, 1e-4);
    // The relative luminance L/L_z = f(chi) phi(Z) / (f(Z_s) phi(0)) of a sky with the sun (type 7),
    // against the formula written out (CIE S 011 eqs. 1-3).
    const auto p7 = sun::cie_general_sky(7);
    const Vec3f s = from_elevation(40, 180);
    const sun::SkyModel sky7(s, flat, p7);
    auto phi = [&](double z) { return 1 + p7.a * std::exp(p7.b / std::cos(z)); };
    auto f = [&](double chi) {
        return 1 + p7.c * (std::exp(p7.d * chi) - std::exp(p7.d * kPiT / 2)) + p7.e * std::cos(chi) * std::cos(chi);
    };
    const Vec3f d = from_elevation(25, 100);
    const double chi = std::acos(double(dot(d, s))), z = std::acos(double(d.z)), zs = std::acos(double(s.z));
    EXPECT_NEAR(sky7.relative(d) / sky7.relative({0, 0, 1}), f(chi) * phi(z) / (f(zs) * phi(0)), 1e-4);
    EXPECT_THROW(sun::cie_general_sky(0), InputError);
    EXPECT_THROW(sun::cie_general_sky(16), InputError);
}

TEST(SkyKinds, NamesParse) {
    EXPECT_EQ(sun::parse_sky_kind("clear", "x").name(), "clear");
    EXPECT_EQ(sun::parse_sky_kind("overcast", "x").name(), "overcast");
    EXPECT_EQ(sun::parse_sky_kind("cie:3", "x").name(), "cie:3");
    EXPECT_TRUE(sun::parse_sky_kind("overcast", "x").overcast());
    EXPECT_FALSE(sun::parse_sky_kind("cie:3", "x").sun_out());
    EXPECT_TRUE(sun::parse_sky_kind("cie:7", "x").sun_out());
    for (const char* bad : {"", "cloudy", "cie:", "cie:0", "cie:16", "cie:3x", "cie:-1", "CIE:3"})
        EXPECT_THROW(sun::parse_sky_kind(bad, "--sky"), InputError) << bad;
}

TEST(SkyKinds, OvercastLevelAndNoBeam) {
    // Krochmann & Seidl: 300 + 21000 sin(gamma_s) lux on the horizontal, no direct beam; a level
    // given in lux replaces it; the clear sky keeps SPCTRAL2's beam.
    const sun::SunState oc = sun::compute_sun(paris_noon("overcast"));
    const double elev = 90 - oc.position.zenith_deg;
    EXPECT_NEAR(test::lux_of(oc.sky.diffuse_horizontal()), 300 + 21000 * std::sin(elev * kPiT / 180), 1.0);
    EXPECT_EQ(oc.direct_normal_dense.max_value(), 0.0f);
    auto in = paris_noon("cie:1");
    in.sky.horizontal_illuminance_lux = 10000;
    EXPECT_NEAR(test::lux_of(sun::compute_sun(in).sky.diffuse_horizontal()), 10000, 0.5);
    const sun::SunState clear = sun::compute_sun(paris_noon("clear"));
    EXPECT_GT(clear.direct_normal_dense.max_value(), 0.5f);
}
