#include "vitrail/optics/dielectric.h"

#include "vitrail/optics/fresnel.h"

namespace vitrail::optics {

namespace {
constexpr int kN = spectral::kSpectrumSamples;

bool all_equal(const SampledSpectrum& s) {
    for (int i = 1; i < kN; ++i)
        if (s[i] != s[0]) return false;
    return true;
}
}  // namespace

uint8_t DielectricBsdf::flags() const {
    const uint8_t lobe = m_distrib.effectively_smooth() ? kBsdfSpecular : kBsdfGlossy;
    return kBsdfReflection | kBsdfTransmission | lobe;
}

// Walter et al. 2007 eqs. 20 (reflection) and 21 (transmission), as pbrt-v4 DielectricBxDF::f.
float DielectricBsdf::eval_rough(Vec3f wo, Vec3f wi, float eta) const {
    const float cos_o = cos_theta(wo), cos_i = cos_theta(wi);
    const bool reflect_lobe = cos_i * cos_o > 0.0f;
    float etap = 1.0f;
    if (!reflect_lobe) etap = cos_o > 0.0f ? eta : 1.0f / eta;
    Vec3f wm = wi * etap + wo;  // generalised half vector (Walter et al. eq. 16)
    if (cos_i == 0.0f || cos_o == 0.0f || dot(wm, wm) == 0.0f) return 0.0f;
    wm = normalize(wm);
    if (wm.z < 0.0f) wm = -wm;
    // Back-facing microfacets contribute nothing.
    if (dot(wm, wi) * cos_i < 0.0f || dot(wm, wo) * cos_o < 0.0f) return 0.0f;
    const float f = fr_dielectric(dot(wo, wm), eta);
    if (reflect_lobe) return m_distrib.d(wm) * m_distrib.g(wo, wi) * f / std::fabs(4.0f * cos_i * cos_o);
    const float a = dot(wi, wm) + dot(wo, wm) / etap;
    const float denom = a * a * cos_i * cos_o;
    float ft = m_distrib.d(wm) * (1.0f - f) * m_distrib.g(wo, wi) * std::fabs(dot(wi, wm) * dot(wo, wm) / denom);
    if (m_mode == TransportMode::kRadiance) ft /= etap * etap;
    return ft;
}

float DielectricBsdf::pdf_rough(Vec3f wo, Vec3f wi, float eta) const {
    const float cos_o = cos_theta(wo), cos_i = cos_theta(wi);
    const bool reflect_lobe = cos_i * cos_o > 0.0f;
    float etap = 1.0f;
    if (!reflect_lobe) etap = cos_o > 0.0f ? eta : 1.0f / eta;
    Vec3f wm = wi * etap + wo;
    if (cos_i == 0.0f || cos_o == 0.0f || dot(wm, wm) == 0.0f) return 0.0f;
    wm = normalize(wm);
    if (wm.z < 0.0f) wm = -wm;
    if (dot(wm, wi) * cos_i < 0.0f || dot(wm, wo) * cos_o < 0.0f) return 0.0f;
    const float r = fr_dielectric(dot(wo, wm), eta);
    const float t = 1.0f - r;
    if (reflect_lobe) return m_distrib.pdf(wo, wm) / (4.0f * std::fabs(dot(wo, wm))) * r;
    const float a = dot(wi, wm) + dot(wo, wm) / etap;
    const float dwm_dwi = std::fabs(dot(wi, wm)) / (a * a);  // Walter et al. eq. 17
    return m_distrib.pdf(wo, wm) * dwm_dwi * t;
}

SampledSpectrum DielectricBsdf::eval(Vec3f wo, Vec3f wi, const SampledWavelengths& lambdas) const {
    const SampledSpectrum e = eta(lambdas);
    if (smooth(e[0])) return SampledSpectrum(0.0f);
    if (all_equal(e)) return SampledSpectrum(eval_rough(wo, wi, e[0]));
    SampledSpectrum f;
    for (int i = 0; i < kN; ++i) f[i] = eval_rough(wo, wi, e[i]);
    return f;
}

float DielectricBsdf::pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& lambdas) const {
    const float e = m_ior->n(lambdas.lambda[0]) / m_n_outside;
    if (smooth(e)) return 0.0f;
    return pdf_rough(wo, wi, e);
}

BsdfSample DielectricBsdf::sample(Vec3f wo, float u_lobe, Vec2f u2, const SampledWavelengths& lambdas) const {
    BsdfSample s;
    if (wo.z == 0.0f) return s;
    const SampledSpectrum e = eta(lambdas);
    const float eta_h = e[0];
    const bool dispersive = !all_equal(e);
    if (smooth(eta_h)) {
        const float cos_o = cos_theta(wo);
        const SampledSpectrum r = fr_dielectric(cos_o, e);
        const float pr = r[0], pt = 1.0f - r[0];
        if (u_lobe < pr / (pr + pt)) {
            s.wi = Vec3f(-wo.x, -wo.y, wo.z);
            s.f = r / abs_cos_theta(s.wi);
            s.pdf = pr / (pr + pt);
            s.flags = kBsdfReflection | kBsdfSpecular;
            return s;
        }
        float etap = 1.0f;
        Vec3f wi;
        if (!refract(wo, Vec3f(0.0f, 0.0f, 1.0f), eta_h, &etap, &wi)) return s;  // pt > 0: no TIR
        const float scale = m_mode == TransportMode::kRadiance ? 1.0f / (etap * etap) : 1.0f;
        const float c = abs_cos_theta(wi);
        if (c == 0.0f) return s;
        s.wi = wi;
        s.pdf = pt / (pr + pt);
        s.eta = etap;
        s.flags = kBsdfTransmission | kBsdfSpecular;
        if (dispersive) {
            s.f = SampledSpectrum(0.0f);
            s.f[0] = pt / c * scale;
            s.flags |= kBsdfDispersive;
        } else {
            s.f = (SampledSpectrum(1.0f) - r) * (scale / c);
        }
        return s;
    }
    // Rough: a visible normal from wo, then reflect or refract through it.
    const Vec3f wm = m_distrib.sample_wm(wo, u2);
    const float r = fr_dielectric(dot(wo, wm), eta_h);
    const float t = 1.0f - r;
    if (u_lobe < r / (r + t)) {
        const Vec3f wi = reflect(wo, wm);
        if (!same_hemisphere(wo, wi)) return s;
        s.wi = wi;
        s.pdf = m_distrib.pdf(wo, wm) / (4.0f * std::fabs(dot(wo, wm))) * r / (r + t);
        s.flags = kBsdfReflection | kBsdfGlossy;
    } else {
        float etap = 1.0f;
        Vec3f wi;
        if (!refract(wo, wm, eta_h, &etap, &wi)) return s;
        if (same_hemisphere(wo, wi) || wi.z == 0.0f) return s;
        const float a = dot(wi, wm) + dot(wo, wm) / etap;
        const float dwm_dwi = std::fabs(dot(wi, wm)) / (a * a);
        s.wi = wi;
        s.pdf = m_distrib.pdf(wo, wm) * dwm_dwi * t / (r + t);
        s.eta = etap;
        s.flags = kBsdfTransmission | kBsdfGlossy;
    }
    // f at every wavelength with its own n (see the header); equal to eval(wo, wi).
    if (dispersive) {
        for (int i = 0; i < kN; ++i) s.f[i] = eval_rough(wo, s.wi, e[i]);
    } else {
        s.f = SampledSpectrum(eval_rough(wo, s.wi, eta_h));
    }
    if (s.f[0] == 0.0f && !dispersive) s.pdf = 0.0f;
    return s;
}

std::string DielectricBsdf::to_string() const {
    return fmt::format("DielectricBsdf[{}, alpha=({:g}, {:g}), n_outside={:g}, {}]", m_ior->name(), m_distrib.alpha_x(),
                       m_distrib.alpha_y(), m_n_outside,
                       m_mode == TransportMode::kRadiance ? "radiance" : "importance");
}

}  // namespace vitrail::optics
