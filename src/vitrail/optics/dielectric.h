#pragma once
// An interface between two transparent media (glass, water): smooth (delta) or rough GGX
// reflection + refraction (Walter et al. 2007, "Microfacet Models for Refraction through Rough
// Surfaces", EGSR, eqs. 20-21 with the generalised half vector of eq. 16), the lobe chosen with
// probability given by the dielectric Fresnel reflectance. Local shading frame, bsdf.h
// conventions; the normal points to the outside medium, wo.z < 0 means the path is inside.
//
// | parameter | type               | unit | default  | meaning                                       |
// |-----------|--------------------|------|----------|-----------------------------------------------|
// | ior       | const ComplexIor*  | -    | -        | n(lambda) of the inside medium (k ignored at  |
// |           |                    |      |          | the interface; absorption is a volume effect)  |
// | roughness | float in [0, 1]    | -    | 0        | alpha = roughness^2 (microfacet.h); 0 = smooth |
// | n_outside | float > 0          | -    | 1        | index of the medium the normal points into     |
// | mode      | TransportMode      | -    | kRadiance| kRadiance (camera paths) scales transmitted    |
// |           |                    |      |          | f by 1/eta^2 (Veach 1997 §5.2); kImportance    |
// |           |                    |      |          | (light/photon paths) does not                  |
//
// Dispersion: when n differs between the path's wavelengths, a *smooth* refraction can follow
// only one of them. It then uses the hero wavelength's n (lambdas.lambda[0]), sets
// kBsdfDispersive and returns f = 0 at the other wavelengths; the caller must call
// SampledWavelengths::terminate_secondary() (Wilkie et al. 2014 §5). A *rough* refraction is a
// density, not a delta: its direction is sampled with the hero's n, and f is evaluated at every
// wavelength with that wavelength's own n, which is an unbiased estimator for all of them, so
// no termination is needed and the flag is not set. Smooth reflection is the same direction for
// all wavelengths and keeps F(lambda).
#include <string>

#include "vitrail/optics/bsdf.h"
#include "vitrail/optics/ior.h"
#include "vitrail/optics/microfacet.h"

namespace vitrail::optics {

class DielectricBsdf {
public:
    DielectricBsdf(const ComplexIor* ior, TrowbridgeReitz distribution, float n_outside = 1.0f,
                   TransportMode mode = TransportMode::kRadiance)
        : m_ior(ior), m_distrib(distribution), m_n_outside(n_outside), m_mode(mode) {}
    static DielectricBsdf from_roughness(const ComplexIor& ior, float roughness, float n_outside = 1.0f,
                                         TransportMode mode = TransportMode::kRadiance) {
        return DielectricBsdf(&ior, TrowbridgeReitz::from_roughness(roughness), n_outside, mode);
    }

    uint8_t flags() const;
    // Relative index eta(lambda) = n(lambda) / n_outside at the path's wavelengths.
    SampledSpectrum eta(const SampledWavelengths& lambdas) const { return m_ior->n(lambdas) * (1.0f / m_n_outside); }

    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& lambdas) const;
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& lambdas) const;
    // u_lobe chooses reflection or refraction; u2 the microfacet normal (rough only).
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u2, const SampledWavelengths& lambdas) const;

    const TrowbridgeReitz& distribution() const { return m_distrib; }
    std::string to_string() const;

private:
    bool smooth(float eta) const { return eta == 1.0f || m_distrib.effectively_smooth(); }
    float eval_rough(Vec3f wo, Vec3f wi, float eta) const;
    float pdf_rough(Vec3f wo, Vec3f wi, float eta) const;
    const ComplexIor* m_ior;
    TrowbridgeReitz m_distrib;
    float m_n_outside;
    TransportMode m_mode;
};

}  // namespace vitrail::optics
