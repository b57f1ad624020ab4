// "diffuse": ideal diffuse reflection, f = rho / pi (Lambert; optics/lambertian.h), one-sided.
//
// | key         | type                                 | unit | default | meaning                |
// |-------------|--------------------------------------|------|---------|------------------------|
// | reflectance | spectrum or {"texture": ...} in [0,1]| -    | 0.5     | albedo rho(lambda, uv) |
// docs/materials.md, "diffuse"; docs/scene-format.md, "Materials".
#include "vitrail/optics/lambertian.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

class Diffuse final : public MaterialModel {
public:
    explicit Diffuse(Reflectance reflectance) : m_reflectance(std::move(reflectance)) {}

    const char* type_name() const override { return "diffuse"; }
    bool is_specular() const override { return false; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool,
                         TransportMode) const override {
        return bsdf(w, uv).eval(wo, wi, w);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths&, Vec2f, bool) const override {
        return optics::LambertianBsdf::pdf(wo, wi);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool,
                      TransportMode) const override {
        return bsdf(w, uv).sample(wo, u_lobe, u, w);
    }
    float max_albedo() const override { return m_reflectance.max_value(); }

private:
    optics::LambertianBsdf bsdf(const SampledWavelengths& w, Vec2f uv) const {
        return optics::LambertianBsdf(m_reflectance.sample(w, uv));
    }
    Reflectance m_reflectance;
};

}  // namespace

MaterialModelPtr make_diffuse(const DenseSpectrum& reflectance) {
    Reflectance r;
    r.spectrum = reflectance;
    return std::make_shared<Diffuse>(std::move(r));
}

namespace materials {
MaterialModelPtr parse_diffuse(JsonObject& m, const ParseContext& c) {
    return std::make_shared<Diffuse>(parse_reflectance(m, "reflectance", c.base_dir, 0.5f));
}
}  // namespace materials

}  // namespace vitrail::scene
