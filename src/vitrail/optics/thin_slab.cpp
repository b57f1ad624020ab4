#include "vitrail/optics/thin_slab.h"

#include <algorithm>
#include <cmath>

namespace vitrail::optics {

namespace {

// R, T of the slab for one polarisation from its single-interface reflectance r1 and tau.
template <typename T>
void combine(T r1, T tau, T* r, T* t) {
    const T t1 = T(1) - r1;
    const T denom = T(1) - r1 * r1 * tau * tau;
    if (!(denom > T(0))) {  // r1 = 1 (grazing): everything is reflected
        *r = T(1);
        *t = T(0);
        return;
    }
    *r = r1 + t1 * t1 * r1 * tau * tau / denom;
    *t = t1 * t1 * tau / denom;
}

template <typename T>
void polarised_r1(T cos_i, T eta, T* rs, T* rp, T* cos_t) {
    const T sin2_t = (T(1) - cos_i * cos_i) / (eta * eta);
    *cos_t = std::sqrt(std::max(T(0), T(1) - sin2_t));
    const T a = (cos_i - eta * *cos_t) / (cos_i + eta * *cos_t);
    const T b = (eta * cos_i - *cos_t) / (eta * cos_i + *cos_t);
    *rs = a * a;
    *rp = b * b;
}

}  // namespace

SlabResult thin_slab(double cos_theta_i, double n, double k, double thickness_m, double wavelength_nm,
                     double n_outside) {
    cos_theta_i = std::clamp(cos_theta_i, 0.0, 1.0);
    double rs1, rp1, cos_t;
    polarised_r1(cos_theta_i, n / n_outside, &rs1, &rp1, &cos_t);
    const double tau =
        cos_t > 0.0 ? std::exp(-4.0 * 3.14159265358979323846 * k * thickness_m / (wavelength_nm * 1e-9 * cos_t)) : 0.0;
    double rs, ts, rp, tp;
    combine(rs1, tau, &rs, &ts);
    combine(rp1, tau, &rp, &tp);
    return {0.5 * (rs + rp), 0.5 * (ts + tp)};
}

void thin_slab(float cos_theta_i, const spectral::SampledSpectrum& n, const spectral::SampledSpectrum& k,
               const spectral::SampledWavelengths& lambdas, float thickness_m, float n_outside,
               spectral::SampledSpectrum* r, spectral::SampledSpectrum* t) {
    cos_theta_i = std::clamp(cos_theta_i, 0.0f, 1.0f);
    for (int i = 0; i < spectral::kSpectrumSamples; ++i) {
        float rs1, rp1, cos_t;
        polarised_r1(cos_theta_i, n[i] / n_outside, &rs1, &rp1, &cos_t);
        const float tau = cos_t > 0.0f
                              ? std::exp(-4.0f * 3.14159265f * k[i] * thickness_m / (lambdas.lambda[i] * 1e-9f * cos_t))
                              : 0.0f;
        float rs, ts, rp, tp;
        combine(rs1, tau, &rs, &ts);
        combine(rp1, tau, &rp, &tp);
        (*r)[i] = 0.5f * (rs + rp);
        (*t)[i] = 0.5f * (ts + tp);
    }
}

}  // namespace vitrail::optics
