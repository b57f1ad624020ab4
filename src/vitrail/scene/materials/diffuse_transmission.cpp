// "diffuse_transmission": a thin diffusing sheet (paper, a linen blind, opal glass, a leaf) that
// reflects and transmits by Lambert's law on both faces: f = rho / pi when wo and wi lie on the
// same side, tau / pi when they lie on opposite sides (pbrt-v4's DiffuseTransmissionBxDF; Pharr,
// Jakob & Humphreys 2023, "Physically Based Rendering", 4th ed., §9.3 and its exercises). The
// hemispherical albedo is rho + tau, so rho + tau <= 1 is required (checked at load). f is
// symmetric in (wo, wi), hence reciprocal; no medium is entered (a sheet, not an interface).
// Sampling: reflection with probability P_r = mean(rho) / (mean(rho) + mean(tau)) over the path's
// wavelengths, else transmission; cosine-distributed on the chosen side (pdf P cos / pi).
// Next-event estimation samples lights on both sides (MaterialModel::transmits_diffusely()).
// Virtuelium's medium `transmittance` (its LambertianBRDF with R and T) imports to this type.
//
// | key           | type                                  | unit | default | meaning                     |
// |---------------|---------------------------------------|------|---------|-----------------------------|
// | transmittance | spectrum or {"texture": ...} in [0,1] | -    | 0.5     | diffuse transmittance tau   |
// | reflectance   | spectrum or {"texture": ...} in [0,1] | -    | 0       | diffuse reflectance rho     |
// rho + tau <= 1 at every wavelength (200-2500 nm, 1 nm steps; with a texture: max rho + max
// tau <= 1). docs/materials.md, "diffuse_transmission".
#include <fmt/format.h>

#include "vitrail/optics/lambertian.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

class DiffuseTransmission final : public MaterialModel {
public:
    DiffuseTransmission(Reflectance reflectance, Reflectance transmittance)
        : m_r(std::move(reflectance)), m_t(std::move(transmittance)) {}

    const char* type_name() const override { return "diffuse_transmission"; }
    bool is_specular() const override { return false; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool,
                         TransportMode) const override {
        if (wo.z == 0.0f || wi.z == 0.0f) return SampledSpectrum(0.0f);
        return (optics::same_hemisphere(wo, wi) ? m_r : m_t).sample(w, uv) * kInvPi;
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool) const override {
        if (wo.z == 0.0f || wi.z == 0.0f) return 0.0f;
        const float r = m_r.sample(w, uv).average(), t = m_t.sample(w, uv).average();
        if (!(r + t > 0.0f)) return 0.0f;  // sample() returns nothing either
        return (optics::same_hemisphere(wo, wi) ? r : t) / (r + t) * optics::abs_cos_theta(wi) * kInvPi;
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool,
                      TransportMode) const override {
        BsdfSample s;
        if (wo.z == 0.0f) return s;
        const SampledSpectrum r = m_r.sample(w, uv), t = m_t.sample(w, uv);
        const float sum = r.average() + t.average();
        if (!(sum > 0.0f)) return s;
        const bool reflect = u_lobe * sum < r.average();
        s.wi = optics::sample_cosine_hemisphere(u);
        if ((wo.z < 0.0f) == reflect) s.wi.z = -s.wi.z;  // on wo's side for reflection
        s.pdf = (reflect ? r.average() : t.average()) / sum * optics::abs_cos_theta(s.wi) * kInvPi;
        s.f = (reflect ? r : t) * kInvPi;
        s.flags = static_cast<uint8_t>((reflect ? optics::kBsdfReflection : optics::kBsdfTransmission) |
                                       optics::kBsdfDiffuse);
        return s;
    }
    float max_albedo() const override { return std::min(1.0f, m_r.max_value() + m_t.max_value()); }
    bool transmits_diffusely() const override { return true; }

private:
    Reflectance m_r, m_t;
};

}  // namespace

namespace materials {
MaterialModelPtr parse_diffuse_transmission(JsonObject& m, const ParseContext& c) {
    Reflectance t = parse_reflectance(m, "transmittance", c.base_dir, 0.5f);
    Reflectance r = parse_reflectance(m, "reflectance", c.base_dir, 0.0f);
    // Energy: the albedo rho + tau may not exceed 1 (pointwise for spectra, on the maxima with a
    // texture, whose texels are not checked one by one).
    if (r.texture || t.texture) {
        if (r.max_value() + t.max_value() > 1.0f + 1e-6f)
            m.fail("transmittance", fmt::format("reflectance + transmittance reaches {:.4g} (max {:.4g} + max {:.4g}) "
                                                "> 1: a diffusing sheet cannot return more than it receives",
                                                r.max_value() + t.max_value(), r.max_value(), t.max_value()));
    } else {
        for (int i = 0; i < spectral::DenseSpectrum::kDenseCount; ++i) {
            const float nm = spectral::DenseSpectrum::kDenseMinNm + static_cast<float>(i);
            const float sum = r.spectrum(nm) + t.spectrum(nm);
            if (sum > 1.0f + 1e-6f)
                m.fail("transmittance", fmt::format("reflectance + transmittance = {:.4g} at {:g} nm > 1: a diffusing "
                                                    "sheet cannot return more than it receives",
                                                    sum, nm));
        }
    }
    return std::make_shared<DiffuseTransmission>(std::move(r), std::move(t));
}
}  // namespace materials

}  // namespace vitrail::scene
