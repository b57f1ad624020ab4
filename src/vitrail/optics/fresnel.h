#pragma once
// Fresnel power reflectances at a smooth interface from a non-absorbing medium of index n1 onto
// a medium of complex index n2 = n + i k.
//
// Exact form (double, std::complex): Snell's law with a complex index, sin(t) = n1 sin(i) / n2,
// cos(t) = sqrt(1 - sin^2(t)) on the principal branch, and the amplitude coefficients
//   r_s = (n1 cos i - n2 cos t) / (n1 cos i + n2 cos t),
//   r_p = (n2 cos i - n1 cos t) / (n2 cos i + n1 cos t),
// R_s = |r_s|^2, R_p = |r_p|^2, unpolarised R = (R_s + R_p) / 2 (Born & Wolf, "Principles of
// Optics", 7th ed., §1.5.2 eqs. 20-21 and §14.2 for absorbing media). For k = 0 and
// n1 sin(i) >= n2 this is total internal reflection, R_s = R_p = 1 exactly.
//
// Float fast paths (one call per path vertex and wavelength): fr_dielectric (real relative
// index, handles rays from inside, as pbrt-v4's FrDielectric, PBR 4th ed. §9.3) and
// fr_conductor (complex relative index, real arithmetic).
#include <algorithm>
#include <cmath>
#include <complex>

#include "vitrail/spectral/sampled.h"

namespace vitrail::optics {

struct FresnelReflectance {
    double rs = 0.0;  // s (TE) polarised power reflectance
    double rp = 0.0;  // p (TM) polarised power reflectance
    double r() const { return 0.5 * (rs + rp); }
    double t() const { return 1.0 - r(); }  // transmitted power fraction (no absorption at the interface)
    bool total_internal_reflection = false;
};

// cos_theta_i in [0, 1] (angle of incidence in medium n1 > 0).
FresnelReflectance fresnel_exact(double cos_theta_i, double n1, std::complex<double> n2);

// Unpolarised dielectric reflectance for a relative index eta = n_inside / n_outside, where
// "inside" is the side the normal does not point to. cos_theta_i < 0 means the ray arrives from
// inside; the index is then inverted. Returns 1 under total internal reflection.
inline float fr_dielectric(float cos_theta_i, float eta) {
    cos_theta_i = cos_theta_i < -1.0f ? -1.0f : (cos_theta_i > 1.0f ? 1.0f : cos_theta_i);
    if (cos_theta_i < 0.0f) {
        eta = 1.0f / eta;
        cos_theta_i = -cos_theta_i;
    }
    const float sin2_t = (1.0f - cos_theta_i * cos_theta_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f;
    const float cos_t = std::sqrt(1.0f - sin2_t);
    const float r_p = (eta * cos_theta_i - cos_t) / (eta * cos_theta_i + cos_t);
    const float r_s = (cos_theta_i - eta * cos_t) / (cos_theta_i + eta * cos_t);
    return 0.5f * (r_p * r_p + r_s * r_s);
}

// Unpolarised reflectance onto an absorbing medium of relative index eta + i k (relative to
// the outside medium), cos_theta_i in [0, 1]. Real arithmetic: with a^2 + b^2 =
// |(eta + i k)^2 - sin^2 i| and a = Re sqrt((eta + i k)^2 - sin^2 i), the exact equations
// become two ratios (Lagarde 2013, "Memo on Fresnel equations", the form of pbrt-v3's
// FrConductor). Same values as fresnel_exact to float precision (tests/optics/fresnel_test.cpp)
// at a fraction of the cost of std::complex<float> (bench/bench_optics.cpp).
inline float fr_conductor(float cos_theta_i, float eta, float k) {
    cos_theta_i = cos_theta_i < 0.0f ? 0.0f : (cos_theta_i > 1.0f ? 1.0f : cos_theta_i);
    const float cos2 = cos_theta_i * cos_theta_i;
    const float sin2 = 1.0f - cos2;
    const float t0 = eta * eta - k * k - sin2;
    const float a2b2 = std::sqrt(t0 * t0 + 4.0f * eta * eta * k * k);
    const float t1 = a2b2 + cos2;
    const float a = std::sqrt(std::max(0.0f, 0.5f * (a2b2 + t0)));
    const float t2 = 2.0f * cos_theta_i * a;
    const float rs = (t1 - t2) / (t1 + t2);
    const float t3 = cos2 * a2b2 + sin2 * sin2;
    const float t4 = t2 * sin2;
    const float rp = rs * (t3 - t4) / (t3 + t4);
    return 0.5f * (rs + rp);
}

inline spectral::SampledSpectrum fr_dielectric(float cos_theta_i, const spectral::SampledSpectrum& eta) {
    spectral::SampledSpectrum r;
    for (int i = 0; i < spectral::kSpectrumSamples; ++i) r[i] = fr_dielectric(cos_theta_i, eta[i]);
    return r;
}
inline spectral::SampledSpectrum fr_conductor(float cos_theta_i, const spectral::SampledSpectrum& eta,
                                              const spectral::SampledSpectrum& k) {
    spectral::SampledSpectrum r;
    for (int i = 0; i < spectral::kSpectrumSamples; ++i) r[i] = fr_conductor(cos_theta_i, eta[i], k[i]);
    return r;
}

// Brewster's angle (rad) for a non-absorbing pair: tan(theta_B) = n2 / n1.
inline double brewster_angle_rad(double n1, double n2) { return std::atan2(n2, n1); }
// Critical angle (rad) for n1 > n2: sin(theta_c) = n2 / n1; NaN if n1 <= n2.
inline double critical_angle_rad(double n1, double n2) { return n1 > n2 ? std::asin(n2 / n1) : std::nan(""); }

}  // namespace vitrail::optics
