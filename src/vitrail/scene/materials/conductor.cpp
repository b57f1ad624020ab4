// "conductor": a metal, smooth mirror or rough GGX with the complex Fresnel
// (optics/conductor.h).
//
// | key       | type                             | unit | default | meaning                          |
// |-----------|----------------------------------|------|---------|----------------------------------|
// | material  | library name or .csv/.yml file   | -    | -       | optical constants n + i k        |
// | eta, k    | number or CSV "wavelength_nm,v"  | -    | -       | instead of material (both)       |
// | roughness | number in [0, 1]                 | -    | 0       | roughness, GGX alpha = r^2      |
// docs/materials.md, "conductor".
#include "vitrail/optics/conductor.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

class Conductor final : public MaterialModel {
public:
    // owned may be null when ior is a library entry (alive for the whole process).
    Conductor(const optics::ComplexIor* ior, std::shared_ptr<const optics::ComplexIor> owned, float roughness)
        : m_owned(std::move(owned)), m_bsdf(ior, optics::TrowbridgeReitz::from_roughness(roughness)) {}

    const char* type_name() const override { return "conductor"; }
    bool is_specular() const override { return m_bsdf.flags() & optics::kBsdfSpecular; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool, TransportMode) const override {
        return m_bsdf.eval(wo, wi, w);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool) const override {
        return m_bsdf.pdf(wo, wi, w);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f, bool,
                      TransportMode) const override {
        return m_bsdf.sample(wo, u_lobe, u, w);
    }

private:
    std::shared_ptr<const optics::ComplexIor> m_owned;
    optics::ConductorBsdf m_bsdf;
};

}  // namespace

namespace materials {
MaterialModelPtr parse_conductor(JsonObject& m, const ParseContext& c) {
    const bool named = m.has("material"), explicit_nk = m.has("eta") || m.has("k");
    if (named == explicit_nk)
        m.fail(named ? "eta" : "material", "a conductor needs either \"material\" or \"eta\" and \"k\"");
    const optics::ComplexIor* ior = nullptr;
    std::shared_ptr<const optics::ComplexIor> owned;
    if (named) {
        ior = &parse_optical_constants(m, "material", c.base_dir);
    } else {
        optics::IorSpectrum eta = parse_real_spectrum(m, "eta", c.base_dir, true);
        optics::IorSpectrum k = parse_real_spectrum(m, "k", c.base_dir, false);
        owned = std::make_shared<optics::ComplexIor>(eta, k, c.name);
        ior = owned.get();
    }
    return std::make_shared<Conductor>(ior, std::move(owned), parse_roughness(m));
}
}  // namespace materials

}  // namespace vitrail::scene
