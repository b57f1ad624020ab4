// "blend": the linear mix of two materials, f = (1 - w) f_a + w f_b, with a weight w in [0, 1]
// that is constant or read from a texture (per uv and per wavelength: an RGB texture is upsampled
// like a reflectance). Virtuelium's Blended (factors) and Mapped (weight images) materials, two
// at a time. One-sample mixture sampling (Veach 1997, thesis §9.2.2): component b with
// probability p = mean w over the path's wavelengths, its sample's direction kept; a non-delta
// sample's f and pdf are the mixture's (eval and pdf below), a delta sample's are that lobe's
// weighted by its component (f w_c, pdf p_c pdf_c). The components are opaque reflectors (not
// dielectrics or thin glass: a blend has no medium to enter), parsed as full material entries.
//
// | key    | type                                    | unit | default | meaning              |
// |--------|-----------------------------------------|------|---------|----------------------|
// | a, b   | material entries (objects with "type")  | -    | -       | the two components   |
// | weight | number or {"texture": ...} in [0, 1]    | -    | 0.5     | w, the share of b    |
// docs/materials.md, "blend".
#include <fmt/format.h>

#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

class Blend final : public MaterialModel {
public:
    Blend(MaterialModelPtr a, MaterialModelPtr b, Reflectance weight)
        : m_a(std::move(a)), m_b(std::move(b)), m_w(std::move(weight)) {}

    const char* type_name() const override { return "blend"; }
    bool is_specular() const override { return m_a->is_specular() && m_b->is_specular(); }
    bool has_delta_lobe() const override { return m_a->has_delta_lobe() || m_b->has_delta_lobe(); }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front,
                         TransportMode mode) const override {
        const SampledSpectrum wb = m_w.sample(w, uv);
        return (SampledSpectrum(1.0f) - wb) * m_a->eval(wo, wi, w, uv, front, mode) +
               wb * m_b->eval(wo, wi, w, uv, front, mode);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front) const override {
        const float p = m_w.sample(w, uv).average();
        return (1.0f - p) * m_a->pdf(wo, wi, w, uv, front) + p * m_b->pdf(wo, wi, w, uv, front);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool front,
                      TransportMode mode) const override {
        const SampledSpectrum wb = m_w.sample(w, uv);
        const float p = wb.average();
        const bool pick_b = u_lobe < p;
        // Re-use u_lobe within the chosen component's share.
        const float u2 = pick_b ? u_lobe / p : (u_lobe - p) / (1.0f - p);
        BsdfSample s = (pick_b ? m_b : m_a)->sample(wo, std::min(u2, 0x1.fffffep-1f), u, w, uv, front, mode);
        if (!(s.pdf > 0.0f)) return {};
        if (s.is_specular()) {
            s.f *= pick_b ? wb : SampledSpectrum(1.0f) - wb;
            s.pdf *= pick_b ? p : 1.0f - p;
            return s;
        }
        s.f = eval(wo, s.wi, w, uv, front, mode);
        s.pdf = pdf(wo, s.wi, w, uv, front);
        return s;
    }
    float max_albedo() const override { return std::max(m_a->max_albedo(), m_b->max_albedo()); }

private:
    MaterialModelPtr m_a, m_b;
    Reflectance m_w;
};

MaterialModelPtr parse_component(JsonObject& m, const std::string& key, const materials::ParseContext& c) {
    JsonObject o = m.object(key);
    const Material component = parse_material(o, c.name + "." + key, c.base_dir);  // rejects unknown keys
    if (component.emissive) o.fail("emission", "a blend's component cannot emit (give the blend the emission)");
    if (component.transmission_changes_medium() || component.passes_shadow_rays() || component.transmits_diffusely())
        o.fail("type", fmt::format("a blend's components reflect only ('{}' transmits)", component.type_name()));
    return component.model;
}

}  // namespace

namespace materials {
MaterialModelPtr parse_blend(JsonObject& m, const ParseContext& c) {
    MaterialModelPtr a = parse_component(m, "a", c);
    MaterialModelPtr b = parse_component(m, "b", c);
    Reflectance weight = parse_reflectance(m, "weight", c.base_dir, 0.5f);
    return std::make_shared<Blend>(std::move(a), std::move(b), std::move(weight));
}
}  // namespace materials

}  // namespace vitrail::scene
