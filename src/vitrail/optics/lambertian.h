#pragma once
// Ideal diffuse reflection (Lambert 1760): f = rho / pi, sampled with the cosine-weighted
// hemisphere (Malley's method on Shirley & Chiu 1997's concentric disk map), pdf = cos wi / pi.
// Local shading frame, bsdf.h conventions. One-sided: the surface is the +z side; wo or wi at or
// below the horizon gives 0 (the kernels put wo on +z; a wo below a shading normal's horizon
// sees black). The renderer's "diffuse" material (scene/materials/diffuse.cpp) runs this class.
//
// | parameter   | type                             | unit | default | meaning                      |
// |-------------|----------------------------------|------|---------|------------------------------|
// | reflectance | SampledSpectrum or float [0,1]   | -    | -       | albedo rho at the wavelengths|
#include <string>

#include "vitrail/optics/bsdf.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::optics {

// Concentric map of [0,1)^2 onto the unit disk (Shirley & Chiu 1997, "A Low Distortion Map
// Between Disk and Square", JGT 2(3)).
Vec2f sample_concentric_disk(Vec2f u);
// Cosine-weighted direction in the upper hemisphere; pdf cos(theta) / pi.
Vec3f sample_cosine_hemisphere(Vec2f u);

class LambertianBsdf {
public:
    explicit LambertianBsdf(float reflectance) : m_rho(reflectance) {}
    // rho at the path's wavelengths (a spectrum or a texture already looked up).
    explicit LambertianBsdf(const SampledSpectrum& reflectance) : m_rho(reflectance) {}

    uint8_t flags() const { return kBsdfReflection | kBsdfDiffuse; }
    const SampledSpectrum& reflectance() const { return m_rho; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths&) const {
        if (!same_hemisphere(wo, wi) || wo.z <= 0) return SampledSpectrum(0.0f);
        return m_rho * kInvPi;
    }
    // Independent of rho.
    static float pdf(Vec3f wo, Vec3f wi) {
        if (!same_hemisphere(wo, wi) || wo.z <= 0) return 0.0f;
        return abs_cos_theta(wi) * kInvPi;
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths&) const { return pdf(wo, wi); }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u2, const SampledWavelengths& lambdas) const;
    std::string to_string() const;

private:
    SampledSpectrum m_rho;
};

}  // namespace vitrail::optics
