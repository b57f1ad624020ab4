#pragma once
// A metal surface (gold leaf, lead cames, iron fittings): smooth mirror or rough GGX
// microfacet reflection (Cook & Torrance 1982; Walter et al. 2007 eq. 20) with the exact
// complex Fresnel reflectance per wavelength (fresnel.h), sampled through visible normals
// (Heitz 2018). Local shading frame, conventions of bsdf.h.
//
// | parameter  | type                | unit | default | meaning                                    |
// |------------|---------------------|------|---------|--------------------------------------------|
// | ior        | const ComplexIor*   | -    | -       | n + i k of the metal (named_material());   |
// |            |                     |      |         | nullptr = perfect reflector, F = 1         |
// | roughness  | float in [0, 1]     | -    | 0       | alpha = roughness^2 (microfacet.h); 0 = mirror |
// | n_outside  | float > 0           | -    | 1       | index of the medium above the surface      |
//
// f(wo, wi) = D(wm) G(wo, wi) F(wo . wm) / (4 |cos wo| |cos wi|), wm = normalize(wo + wi);
// pdf(wo, wi) = D_wo(wm) / (4 |wo . wm|). The ComplexIor must outlive the BSDF.
#include <string>

#include "vitrail/optics/bsdf.h"
#include "vitrail/optics/ior.h"
#include "vitrail/optics/microfacet.h"

namespace vitrail::optics {

class ConductorBsdf {
public:
    ConductorBsdf(const ComplexIor* ior, TrowbridgeReitz distribution, float n_outside = 1.0f)
        : m_ior(ior), m_distrib(distribution), m_n_outside(n_outside) {}
    static ConductorBsdf from_roughness(const ComplexIor& ior, float roughness, float n_outside = 1.0f) {
        return ConductorBsdf(&ior, TrowbridgeReitz::from_roughness(roughness), n_outside);
    }
    static ConductorBsdf perfect_reflector(float roughness) {
        return ConductorBsdf(nullptr, TrowbridgeReitz::from_roughness(roughness));
    }

    uint8_t flags() const { return kBsdfReflection | (m_distrib.effectively_smooth() ? kBsdfSpecular : kBsdfGlossy); }
    // Unpolarised reflectance at |cos| of the angle to the (micro)normal.
    SampledSpectrum fresnel(float abs_cos_theta, const SampledWavelengths& lambdas) const;

    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& lambdas) const;
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& lambdas) const;
    // u_lobe is unused (one lobe); u2 picks the microfacet normal.
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u2, const SampledWavelengths& lambdas) const;

    const TrowbridgeReitz& distribution() const { return m_distrib; }
    std::string to_string() const;

private:
    const ComplexIor* m_ior;
    TrowbridgeReitz m_distrib;
    float m_n_outside;
};

}  // namespace vitrail::optics
