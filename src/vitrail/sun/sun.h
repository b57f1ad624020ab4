#pragma once
// Everything the renderer needs about the sun for one frame, computed once: position (SPA),
// the spectral direct normal irradiance and diffuse horizontal irradiance (SPCTRAL2) and the
// clear-sky radiance model (CIE type 12). See docs/sun.md.
//
// | SunInput field       | unit | default        | meaning                                    |
// |----------------------|------|----------------|--------------------------------------------|
// | time                 | -    | 2000-01-01 12h | civil time with its UTC offset             |
// | calendar             | -    | Auto           | Julian before 1582-10-15 unless told       |
// | observer             | -    | see spa.h      | latitude, longitude, altitude, P, T        |
// | delta_t_s            | s    | Espenak-Meeus  | TT - UT override                           |
// | atmosphere           | -    | see spctral2.h | ozone, water, aerosols, albedo             |
// | grid                 | nm   | 300-1000 by 1  | wavelengths of SunState::irradiance        |
// | sky                  | -    | clear          | sky kind and level (overcast: no beam)     |
#include <optional>

#include "vitrail/sun/sky.h"
#include "vitrail/sun/spa.h"
#include "vitrail/sun/spctral2.h"
#include "vitrail/sun/time.h"

namespace vitrail::sun {

struct SunInput {
    CivilTime time;
    Calendar calendar = Calendar::Auto;
    Observer observer;
    std::optional<double> delta_t_s;
    Atmosphere atmosphere;
    SpectralGrid grid;
    SkySpec sky;  // which sky, and its level (sun/sky.h); the default is the clear sky
};

struct SunState {
    double jd_ut = 0.0;
    double delta_t_s = 0.0;
    SolarPosition position;
    bool above_horizon = false;
    double air_mass = 0.0;  // relative (Kasten & Young 1989); +infinity below the horizon
    // Apparent angular radius of the disc: 959.63 arcsec / R (Meeus 1998, ch. 55).
    double angular_radius_deg = 0.0;
    SpectralIrradiance irradiance;  // on input.grid
    // Direct normal irradiance, W m^-2 nm^-1: tabulated over 300-2500 nm at 1 nm, and its
    // dense copy for lookups (zero outside 300-2500 nm).
    spectral::PiecewiseLinearSpectrum direct_normal;
    spectral::DenseSpectrum direct_normal_dense;
    SkyModel sky;
};

// Validates every field (InputError naming it), then computes the state.
SunState compute_sun(const SunInput& in);

}  // namespace vitrail::sun
