// "mix": the weighted sum of N materials, f = sum_k w_k f_k, with weights constant or read from
// textures and NOT normalised: weights that sum to s scale the reflection by s (s > 1 adds
// energy). Virtuelium's Mapped material (MappedBRDF: each child weighted by its map's red
// channel, no normalisation, for any number of children; docs/virtuelium.md). One-sample
// mixture sampling (Veach 1997, thesis §9.2.2), as `blend`: component k with probability
// p_k = mean w_k / sum_j mean w_j over the path's wavelengths; a non-delta sample's f and pdf are
// the mixture's (eval and pdf below), a delta sample's that lobe's weighted by its component
// (f w_k, pdf p_k pdf_k). The components reflect only, as a blend's.
//
// | key        | type                                              | unit | default | meaning        |
// |------------|---------------------------------------------------|------|---------|----------------|
// | components | array of {"material": entry, "weight": w}         | -    | -       | 2 to 16 parts  |
// | .weight    | number or {"texture": ...}, >= 0 (not normalised) | -    | -       | w_k            |
// docs/materials.md, "mix".
#include <fmt/format.h>

#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/optical_constants.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

class Mix final : public MaterialModel {
public:
    Mix(std::vector<MaterialModelPtr> parts, std::vector<Reflectance> weights)
        : m_parts(std::move(parts)), m_w(std::move(weights)) {}

    const char* type_name() const override { return "mix"; }
    bool is_specular() const override {
        for (const auto& p : m_parts)
            if (!p->is_specular()) return false;
        return true;
    }
    bool has_delta_lobe() const override {
        for (const auto& p : m_parts)
            if (p->has_delta_lobe()) return true;
        return false;
    }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front,
                         TransportMode mode) const override {
        return eval_with(weights(w, uv), wo, wi, w, uv, front, mode);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front) const override {
        return pdf_with(weights(w, uv), wo, wi, w, uv, front);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool front,
                      TransportMode mode) const override {
        const Weights ws = weights(w, uv);  // the textures read once per sample
        if (!(ws.total > 0)) return {};
        // Component k covers [c_k, c_k + p_k) of u_lobe, which is re-used within it.
        size_t k = 0;
        float lo = 0, p = 0;
        for (; k < m_parts.size(); ++k) {
            p = ws.mean[k] / ws.total;
            if (p > 0 && (u_lobe < lo + p || k + 1 == m_parts.size())) break;
            lo += p;
        }
        if (k == m_parts.size() || !(p > 0)) return {};
        const float u2 = std::clamp((u_lobe - lo) / p, 0.0f, 0x1.fffffep-1f);
        BsdfSample s = m_parts[k]->sample(wo, u2, u, w, uv, front, mode);
        if (!(s.pdf > 0.0f)) return {};
        if (s.is_specular()) {
            s.f *= ws.w[k];
            s.pdf *= p;
            return s;
        }
        s.f = eval_with(ws, wo, s.wi, w, uv, front, mode);
        s.pdf = pdf_with(ws, wo, s.wi, w, uv, front);
        return s;
    }
    float max_albedo() const override {
        float a = 0;
        for (size_t k = 0; k < m_parts.size(); ++k) a += m_w[k].max_value() * m_parts[k]->max_albedo();
        return a;
    }

    static constexpr size_t kMaxParts = 16;

private:
    // The components' weights at uv, their means over the path's wavelengths, and the means' sum.
    struct Weights {
        SampledSpectrum w[kMaxParts];
        float mean[kMaxParts];
        float total = 0;
    };
    Weights weights(const SampledWavelengths& w, Vec2f uv) const {
        Weights ws;
        for (size_t k = 0; k < m_parts.size(); ++k) {
            ws.w[k] = m_w[k].sample(w, uv);
            ws.mean[k] = std::max(0.0f, ws.w[k].average());
            ws.total += ws.mean[k];
        }
        return ws;
    }
    SampledSpectrum eval_with(const Weights& ws, Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front,
                              TransportMode mode) const {
        SampledSpectrum f(0.0f);
        for (size_t k = 0; k < m_parts.size(); ++k)
            if (!ws.w[k].is_black()) f += ws.w[k] * m_parts[k]->eval(wo, wi, w, uv, front, mode);
        return f;
    }
    float pdf_with(const Weights& ws, Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front) const {
        if (!(ws.total > 0)) return 0.0f;
        float p = 0;
        for (size_t k = 0; k < m_parts.size(); ++k)
            if (ws.mean[k] > 0) p += ws.mean[k] / ws.total * m_parts[k]->pdf(wo, wi, w, uv, front);
        return p;
    }

    std::vector<MaterialModelPtr> m_parts;
    std::vector<Reflectance> m_w;
};

}  // namespace

namespace materials {
MaterialModelPtr parse_mix(JsonObject& m, const ParseContext& c) {
    std::vector<MaterialModelPtr> parts;
    std::vector<Reflectance> weights;
    for_each_object(m, "components", [&](JsonObject& o, size_t i) {
        JsonObject e = o.object("material");
        const Material component = parse_material(e, fmt::format("{}.components[{}]", c.name, i), c.base_dir);
        if (component.emissive) e.fail("emission", "a mix's component cannot emit (give the mix the emission)");
        if (component.transmission_changes_medium() || component.passes_shadow_rays() ||
            component.transmits_diffusely())
            e.fail("type", fmt::format("a mix's components reflect only ('{}' transmits)", component.type_name()));
        parts.push_back(component.model);
        if (!o.has("weight")) o.fail("weight", "each component needs its \"weight\"");
        weights.push_back(parse_reflectance(o, "weight", c.base_dir, 0.0f));
    });
    if (parts.size() < 2 || parts.size() > Mix::kMaxParts)
        m.fail("components", fmt::format("a mix has 2 to {} components, not {}", Mix::kMaxParts, parts.size()));
    return std::make_shared<Mix>(std::move(parts), std::move(weights));
}
}  // namespace materials

}  // namespace vitrail::scene
