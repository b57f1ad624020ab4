// "dielectric": a glass interface, smooth or rough, dispersive when n varies
// (optics/dielectric.h). Its inside (the side opposite the geometric normal) is a medium that
// absorbs with alpha = 4 pi k / lambda (medium_transmittance()); a transmitted path enters it
// from the front and leaves it from the back.
//
// | key       | type                             | unit | default | meaning                          |
// |-----------|----------------------------------|------|---------|----------------------------------|
// | material  | library name or .csv/.yml file   | -    | -       | optical constants n + i k        |
// | ior       | number or CSV "wavelength_nm,n"  | -    | -       | instead of material (k = 0)      |
// | roughness | number in [0, 1]                 | -    | 0       | roughness, GGX alpha = r^2       |
// docs/materials.md, "dielectric".
#include <cmath>

#include "vitrail/optics/dielectric.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

// The kernels' frame has wo on +z; a dielectric's frame has the outside on +z.
Vec3f to_outside_frame(Vec3f v, bool front) { return front ? v : Vec3f{v.x, v.y, -v.z}; }

class Dielectric final : public MaterialModel {
public:
    Dielectric(const optics::ComplexIor* ior, std::shared_ptr<const optics::ComplexIor> owned, float roughness)
        : m_ior(ior), m_owned(std::move(owned)), m_distrib(optics::TrowbridgeReitz::from_roughness(roughness)) {}

    const char* type_name() const override { return "dielectric"; }
    bool is_specular() const override { return m_distrib.effectively_smooth(); }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool front,
                         TransportMode mode) const override {
        return bsdf(mode).eval(to_outside_frame(wo, front), to_outside_frame(wi, front), w);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool front) const override {
        return bsdf(TransportMode::kRadiance).pdf(to_outside_frame(wo, front), to_outside_frame(wi, front), w);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f, bool front,
                      TransportMode mode) const override {
        BsdfSample s = bsdf(mode).sample(to_outside_frame(wo, front), u_lobe, u, w);
        s.wi = to_outside_frame(s.wi, front);
        return s;
    }

    bool transmission_changes_medium() const override { return true; }
    bool has_interior() const override { return m_ior->is_absorbing(); }
    SampledSpectrum medium_transmittance(float distance_m, const SampledWavelengths& w) const override {
        if (!m_ior->is_absorbing()) return SampledSpectrum(1.0f);
        // Beer-Lambert: alpha = 4 pi k / lambda (Born & Wolf §14.2), lambda in m.
        const SampledSpectrum k = m_ior->k(w);
        SampledSpectrum t;
        for (int i = 0; i < spectral::kSpectrumSamples; ++i)
            t[i] = std::exp(-4.0f * kPi * k[i] * distance_m / (w.lambda[i] * 1e-9f));
        return t;
    }

private:
    optics::DielectricBsdf bsdf(TransportMode mode) const {
        return optics::DielectricBsdf(m_ior, m_distrib, 1.0f, mode);
    }
    const optics::ComplexIor* m_ior;
    std::shared_ptr<const optics::ComplexIor> m_owned;
    optics::TrowbridgeReitz m_distrib;
};

}  // namespace

namespace materials {
MaterialModelPtr parse_dielectric(JsonObject& m, const ParseContext& c) {
    const bool named = m.has("material"), given = m.has("ior");
    if (named == given) m.fail(named ? "ior" : "material", "a dielectric needs either \"material\" or \"ior\"");
    const optics::ComplexIor* ior = nullptr;
    std::shared_ptr<const optics::ComplexIor> owned;
    if (named) {
        ior = &parse_optical_constants(m, "material", c.base_dir);
    } else {
        optics::IorSpectrum n = parse_real_spectrum(m, "ior", c.base_dir, true);
        owned = std::make_shared<optics::ComplexIor>(n, optics::IorSpectrum(0.0f), c.name);
        ior = owned.get();
    }
    return std::make_shared<Dielectric>(ior, std::move(owned), parse_roughness(m));
}
}  // namespace materials

}  // namespace vitrail::scene
