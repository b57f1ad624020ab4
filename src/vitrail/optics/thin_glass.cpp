#include "vitrail/optics/thin_glass.h"

#include <algorithm>

#include "vitrail/optics/thin_slab.h"

namespace vitrail::optics {

void ThinGlassBsdf::reflectance_transmittance(float abs_cos_theta, const SampledWavelengths& lambdas,
                                              SampledSpectrum* r, SampledSpectrum* t) const {
    if (!m_ior) {
        *r = m_r;
        *t = m_t;
        return;
    }
    thin_slab(std::min(abs_cos_theta, 1.0f), m_ior->n(lambdas), m_k_given ? m_k : m_ior->k(lambdas), lambdas,
              m_thickness_m, m_n_outside, r, t);
}

SampledSpectrum ThinGlassBsdf::shadow_transmittance(float abs_cos_theta, const SampledWavelengths& lambdas) const {
    SampledSpectrum r, t;
    reflectance_transmittance(abs_cos_theta, lambdas, &r, &t);
    return t;
}

void ThinGlassBsdf::lobe_probabilities(const SampledSpectrum& r, const SampledSpectrum& t,
                                       const SampledWavelengths& lambdas, float* pr, float* pt) {
    float mr = 0.0f, mt = 0.0f;
    for (int i = 0; i < spectral::kSpectrumSamples; ++i) {
        if (i > 0 && lambdas.pdf[i] == 0.0f) continue;  // a terminated secondary wavelength
        mr = std::max(mr, r[i]);
        mt = std::max(mt, t[i]);
    }
    const float sum = mr + mt;
    const float norm = sum > 1.0f ? 1.0f / sum : 1.0f;
    *pr = mr * norm;
    *pt = mt * norm;
}

float ThinGlassBsdf::pass_through_probability(float abs_cos_theta, const SampledWavelengths& lambdas) const {
    SampledSpectrum r, t;
    reflectance_transmittance(abs_cos_theta, lambdas, &r, &t);
    float pr, pt;
    lobe_probabilities(r, t, lambdas, &pr, &pt);
    return pt;
}

BsdfSample ThinGlassBsdf::sample(Vec3f wo, float u_lobe, Vec2f, const SampledWavelengths& lambdas) const {
    BsdfSample s;
    const float c = abs_cos_theta(wo);
    if (c == 0.0f) return s;
    SampledSpectrum r, t;
    reflectance_transmittance(c, lambdas, &r, &t);
    float pr, pt;
    lobe_probabilities(r, t, lambdas, &pr, &pt);
    if (!(pr + pt > 0.0f)) return s;
    if (u_lobe < pr) {
        s.wi = Vec3f(-wo.x, -wo.y, wo.z);
        s.f = r / c;
        s.pdf = pr;
        s.flags = kBsdfReflection | kBsdfSpecular;
    } else if (u_lobe < pr + pt) {
        s.wi = -wo;
        s.f = t / c;
        s.pdf = pt;
        s.flags = kBsdfTransmission | kBsdfSpecular;
    }  // else absorbed: pdf 0
    return s;
}

std::string ThinGlassBsdf::to_string() const {
    if (!m_ior) return fmt::format("ThinGlassBsdf[fixed, max R {:g}, max T {:g}]", m_r.max_value(), m_t.max_value());
    return fmt::format("ThinGlassBsdf[{}{}, thickness={:g} m, n_outside={:g}]", m_ior->name(),
                       m_k_given ? " (k given)" : "", m_thickness_m, m_n_outside);
}

}  // namespace vitrail::optics
