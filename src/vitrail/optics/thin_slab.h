#pragma once
// A thin absorbing slab (window glass, a stained-glass quarry) between two equal outside media:
// two parallel smooth interfaces with absorption inside and every internal reflection summed
// incoherently (the slab is many wavelengths thick, so no thin-film interference).
//
// Per polarisation j in {s, p}, with R1 the single-interface reflectance at the angle of
// incidence (fresnel.h; by Stokes' relations the inner face reflects the same R1), T1 = 1 - R1,
// and the one-pass internal transmittance
//   tau = exp(-alpha d / cos(theta_t)),  alpha = 4 pi k / lambda   (Beer-Lambert),
// the geometric series of internal reflections gives
//   R = R1 + T1^2 R1 tau^2 / (1 - R1^2 tau^2),   T = T1^2 tau / (1 - R1^2 tau^2)
// (Born & Wolf, "Principles of Optics", 7th ed., §7.6.1, incoherent limit; Heavens, "Optical
// Properties of Thin Solid Films", 1955, §4.8). The unpolarised values are the averages over s
// and p; absorptance A = 1 - R - T. For tau = 1 this reduces to pbrt-v4's ThinDielectricBxDF
// R' = R + T^2 R / (1 - R^2) (applied there to the unpolarised R).
// The interfaces use the real part n: for glass k ~ 1e-7 changes R1 by less than 1e-12.
#include <cmath>

#include "vitrail/spectral/sampled.h"

namespace vitrail::optics {

struct SlabResult {
    double r = 0.0;  // reflectance
    double t = 0.0;  // transmittance (straight through, wi = -wo)
    double a() const { return 1.0 - r - t; }
};

// cos_theta_i in [0, 1]; n, k of the slab, n_outside of the medium on both sides.
SlabResult thin_slab(double cos_theta_i, double n, double k, double thickness_m, double wavelength_nm,
                     double n_outside = 1.0);

// Float version per wavelength (hot path): writes R and T at each of the path's wavelengths.
void thin_slab(float cos_theta_i, const spectral::SampledSpectrum& n, const spectral::SampledSpectrum& k,
               const spectral::SampledWavelengths& lambdas, float thickness_m, float n_outside,
               spectral::SampledSpectrum* r, spectral::SampledSpectrum* t);

// Beer-Lambert internal transmittance of a path of length path_m in a medium of extinction k.
inline double internal_transmittance(double k, double path_m, double wavelength_nm) {
    return std::exp(-4.0 * 3.14159265358979323846 * k * path_m / (wavelength_nm * 1e-9));
}

}  // namespace vitrail::optics
