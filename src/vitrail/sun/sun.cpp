// compute_sun: one call per frame bundling position, spectra and sky.
#include "vitrail/sun/sun.h"

#include "vitrail/spectral/observer.h"

namespace vitrail::sun {

SunState compute_sun(const SunInput& in) {
    validate(in.observer);
    validate(in.atmosphere);
    SunState s;
    s.jd_ut = julian_day_ut(in.time, in.calendar);
    s.position = solar_position(s.jd_ut, in.observer, in.delta_t_s);
    s.delta_t_s = s.position.delta_t_s;
    s.angular_radius_deg = 959.63 / 3600.0 / s.position.earth_sun_distance_au;
    const double r = s.position.earth_sun_distance_au, p = in.observer.pressure_hPa;
    s.irradiance = spctral2(s.position.zenith_deg, r, p, in.atmosphere, in.grid);
    s.above_horizon = s.irradiance.sun_up;
    s.air_mass = s.irradiance.air_mass;

    // The renderer's copies at 1 nm over 300-2500 nm (the dense grid's useful span).
    const SpectralIrradiance dense =
        spctral2(s.position.zenith_deg, r, p, in.atmosphere, SpectralGrid{300.0, 2500.0, 1.0});
    s.direct_normal = dense.direct_normal_spectrum();
    const float lo = s.direct_normal.min_nm(), hi = s.direct_normal.max_nm();
    s.direct_normal_dense =
        spectral::DenseSpectrum::from_function([&](float l) { return (l < lo || l > hi) ? 0.0f : s.direct_normal(l); });
    // The sky kind (sun/sky.h): the clear sky as SPCTRAL2 gives it, other kinds with its
    // spectral shape at their own level; a sky that hides the sun has no direct beam.
    spectral::PiecewiseLinearSpectrum diffuse = dense.diffuse_horizontal_spectrum();
    std::optional<double> target_lux = in.sky.horizontal_illuminance_lux;
    if (!target_lux && !in.sky.sun_out())
        target_lux = overcast_horizontal_illuminance_lux(90.0 - s.position.zenith_deg);
    if (target_lux) {
        const auto& obs = spectral::Observer::cie1931();
        double y = 0;
        for (int l = spectral::Observer::kFirstNm; l <= spectral::Observer::kLastNm; ++l)
            y += diffuse(float(l)) * obs.table()[l - spectral::Observer::kFirstNm][1];
        const double lux = spectral::kMaxLuminousEfficacy * y;
        diffuse.scale(lux > 0 ? static_cast<float>(*target_lux / lux) : 0.0f);
    }
    if (!in.sky.sun_out()) {
        for (auto& v : s.irradiance.direct_normal) v = 0.0;
        s.direct_normal.scale(0.0f);
        s.direct_normal_dense = spectral::DenseSpectrum(0.0f);
    }
    s.sky = SkyModel(s.position.direction_enu, diffuse, in.sky.parameters());
    return s;
}

}  // namespace vitrail::sun
