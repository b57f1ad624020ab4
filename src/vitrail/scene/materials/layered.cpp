// "layered": a smooth base (a conductor, or a dielectric the light may enter) under a stack of
// plane layers: thin films that interfere coherently (iridescent corrosion films on medieval
// glass, temper colours, the chitin/air stack of an insect) or thick layers summed incoherently
// (a varnish), by the transfer-matrix method of optics/thin_film.h, s and p, complex n + i k per
// layer and per wavelength. Delta lobes: the mirror direction with f = R_stack / cos, and for a
// dielectric base the refracted direction (Snell between the outside and the base: plane
// layers do not change it) with f = T_stack / cos (1/eta^2 for radiance). The choice between
// the two follows the largest R and T over the path's wavelengths (p = max R / (max R + max T),
// as thin_glass), so that the weights R / p and T / (1 - p) stay below max R + max T <= ~1
// however strongly an iridescent film's R varies between the wavelengths.
// From inside a dielectric base the stack is crossed the other way (layers reversed). Over a
// conductor the surface may be rough: GGX microfacets each reflecting with the stack's R at
// the microfacet angle (the film follows the microrelief; sample() by visible normals).
//
// | key            | type                                       | unit | default        | meaning |
// |----------------|--------------------------------------------|------|----------------|--------------------------------|
// | layers         | array (outside first) of layer objects     | -    | -              | 1 to 16 layers | |  .material
// / .ior / .eta + .k | optical constants (optical_constants.h) | - | -        | the layer's n + i k            | |
// .thickness_m  | number > 0                                 | m    | -              | physical thickness             |
// |  .coherent     | bool                                       | -    | d < 3.12e-6 m  | interference (else
// intensities)| | base           | {"type": "conductor" or "dielectric", n+ik}| -    | -              | the substrate |
// | outside_ior    | number >= 1                                | -    | 1              | medium above the stack |
// docs/materials.md, "layered".
#include <array>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/microfacet.h"
#include "vitrail/optics/thin_film.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/optical_constants.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

using materials::OpticalConstants;
constexpr int kN = spectral::kSpectrumSamples;
// Virtuelium's rule for a coherent stack: a layer thinner than 4 lambda_max (780 nm).
constexpr double kCoherentBelowM = 4.0 * 780e-9;

struct Layer {
    OpticalConstants nk;
    double thickness_m;
    bool coherent;
};

class Layered final : public MaterialModel {
public:
    Layered(std::vector<Layer> layers, OpticalConstants base, bool base_dielectric, float outside_ior, float roughness)
        : m_layers(std::move(layers)),
          m_base(std::move(base)),
          m_dielectric(base_dielectric),
          m_n_out(outside_ior),
          m_distrib(optics::TrowbridgeReitz::from_roughness(roughness)) {}

    const char* type_name() const override { return "layered"; }
    bool is_specular() const override { return m_distrib.effectively_smooth(); }
    // Rough (conductor base only): f = D G R_stack(wo . wm) / (4 cos_o cos_i), the stack's
    // reflectance in the Fresnel factor's place (Walter et al. 2007 eq. 20, as "conductor").
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool, TransportMode) const override {
        if (is_specular() || wo.z <= 0.0f || wi.z <= 0.0f) return SampledSpectrum(0.0f);
        const Vec3f wm = normalize(wo + wi);
        SampledSpectrum r, t;
        stack(std::fabs(dot(wo, wm)), w, true, &r, &t);
        return r * (m_distrib.d(wm) * m_distrib.g(wo, wi) / (4.0f * wo.z * wi.z));
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths&, Vec2f, bool) const override {
        if (is_specular() || wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
        const Vec3f wm = normalize(wo + wi);
        const float c = dot(wo, wm);
        return c > 0.0f ? m_distrib.pdf(wo, wm) / (4.0f * c) : 0.0f;
    }

    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool front,
                      TransportMode mode) const override {
        BsdfSample s;
        if (wo.z == 0.0f) return s;
        if (!is_specular()) {  // visible normals (Heitz 2018), as "conductor"
            if (wo.z < 0.0f) return s;
            s.wi = optics::reflect(wo, m_distrib.sample_wm(wo, u));
            if (s.wi.z <= 0.0f) return {};
            s.f = eval(wo, s.wi, w, uv, front, mode);
            s.pdf = pdf(wo, s.wi, w, uv, front);
            s.flags = optics::kBsdfReflection | optics::kBsdfGlossy;
            return s;
        }
        // A conductor base is coated on whichever side is hit; a dielectric's outside is its front.
        const bool from_outside = m_dielectric ? front : true;
        SampledSpectrum r, t;
        stack(std::fabs(wo.z), w, from_outside, &r, &t);
        const float pr = r.max_value(), pt = m_dielectric ? t.max_value() : 0.0f;
        if (pr + pt <= 0.0f) return s;
        if (u_lobe < pr / (pr + pt)) {
            s.wi = Vec3f(-wo.x, -wo.y, wo.z);
            s.pdf = pr / (pr + pt);
            s.f = r / std::fabs(wo.z);
            s.flags = optics::kBsdfReflection | optics::kBsdfSpecular;
            return s;
        }
        // Refraction in the kernels' frame (wo.z > 0): eta = n on the far side / n on wo's side.
        const float n_base = m_base->n(w.lambda[0]);
        const float eta = from_outside ? n_base / m_n_out : m_n_out / n_base;
        float etap = 1.0f;
        Vec3f wi;
        if (!optics::refract(wo, Vec3f(0.0f, 0.0f, wo.z > 0 ? 1.0f : -1.0f), eta, &etap, &wi)) return {};
        const float c = std::fabs(wi.z);
        if (c == 0.0f) return {};
        const float scale = mode == TransportMode::kRadiance ? 1.0f / (etap * etap) : 1.0f;
        s.wi = wi;
        s.pdf = pt / (pr + pt);
        s.eta = etap;
        s.flags = optics::kBsdfTransmission | optics::kBsdfSpecular;
        if (m_base->is_dispersive()) {
            s.f = SampledSpectrum(0.0f);
            s.f[0] = t[0] * scale / c;
            s.flags |= optics::kBsdfDispersive;
        } else {
            s.f = t * (scale / c);
        }
        return s;
    }

    bool transmission_changes_medium() const override { return m_dielectric; }
    bool has_interior() const override { return m_dielectric && m_base->is_absorbing(); }
    SampledSpectrum medium_transmittance(float distance_m, const SampledWavelengths& w) const override {
        if (!has_interior()) return SampledSpectrum(1.0f);
        const SampledSpectrum k = m_base->k(w);  // Beer-Lambert, alpha = 4 pi k / lambda
        SampledSpectrum t;
        for (int i = 0; i < kN; ++i) t[i] = std::exp(-4.0f * kPi * k[i] * distance_m / (w.lambda[i] * 1e-9f));
        return t;
    }

    // Unpolarised R and T of the stack at |cos| on the side light arrives from.
    void stack(float abs_cos, const SampledWavelengths& w, bool from_outside, SampledSpectrum* r,
               SampledSpectrum* t) const {
        const int n = static_cast<int>(m_layers.size());
        std::array<optics::FilmLayer, optics::kMaxFilmLayers> films;
        for (int i = 0; i < kN; ++i) {
            const float l = w.lambda[i];
            for (int j = 0; j < n; ++j) {
                const Layer& layer = m_layers[from_outside ? j : n - 1 - j];
                films[j] = {{layer.nk->n(l), layer.nk->k(l)}, layer.thickness_m, layer.coherent};
            }
            const std::complex<double> base(m_base->n(l), m_base->k(l));
            optics::StackRT rt;
            if (from_outside) {
                rt = optics::film_stack_rt(abs_cos, m_n_out, {films.data(), static_cast<size_t>(n)}, base, l);
            } else {
                rt = optics::film_stack_rt(abs_cos, base.real(), {films.data(), static_cast<size_t>(n)},
                                           std::complex<double>(m_n_out), l);
            }
            (*r)[i] = static_cast<float>(rt.r());
            (*t)[i] = static_cast<float>(rt.t());
        }
    }

private:
    std::vector<Layer> m_layers;
    OpticalConstants m_base;
    bool m_dielectric;
    float m_n_out;
    optics::TrowbridgeReitz m_distrib;
};

}  // namespace

namespace materials {
MaterialModelPtr parse_layered(JsonObject& m, const ParseContext& c) {
    std::vector<Layer> layers;
    for_each_object(m, "layers", [&](JsonObject& l, size_t i) {
        if (i >= static_cast<size_t>(optics::kMaxFilmLayers))
            l.fail("thickness_m", fmt::format("at most {} layers", optics::kMaxFilmLayers));
        Layer layer{parse_optical_constants_entry(l, c.base_dir, c.name, true), 0.0, true};
        layer.thickness_m = l.number_in("thickness_m", 0.0, 0.0, 1.0);
        if (!(layer.thickness_m > 0.0)) l.fail("thickness_m", "thickness_m must be > 0");
        layer.coherent = l.boolean("coherent", layer.thickness_m < kCoherentBelowM);
        layers.push_back(std::move(layer));
    });
    JsonObject b = m.object("base");
    const std::string type = b.string("type");
    if (type != "conductor" && type != "dielectric")
        b.fail("type", fmt::format("unknown base type '{}' (conductor, dielectric)", type));
    const bool dielectric = type == "dielectric";
    OpticalConstants base = parse_optical_constants_entry(b, c.base_dir, c.name, dielectric);
    b.finish();
    const float n_out = static_cast<float>(m.number_in("outside_ior", 1.0, 1.0, 10.0));
    const float roughness = parse_roughness(m);
    if (roughness > 0.0f && dielectric)
        m.fail("roughness", "a rough stack needs a conductor base (over a dielectric it is smooth only)");
    return std::make_shared<Layered>(std::move(layers), std::move(base), dielectric, n_out, roughness);
}
}  // namespace materials

}  // namespace vitrail::scene
