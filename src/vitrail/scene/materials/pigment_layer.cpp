// "pigment_layer": paint layers over a substrate by Kubelka-Munk theory (optics/kubelka_munk.h):
// wall paintings and polychromy. Each layer mixes pigments by concentration (K = sum c_i K_i,
// S = sum c_i S_i, Duncan 1940), has a thickness x (or is opaque), and the layers are listed from
// the outside inwards; the reflectance of the stack over the substrate's R_g is Kubelka's (1948
// eq. 9) applied from the innermost layer outwards (exact in two-flux theory: a layer over a
// background R is that layer over R). Optionally Saunderson's (1942) surface correction for the
// binder's index. The result R(lambda, uv) is rendered as a Lambertian lobe (f = R / pi, cosine
// sampling; optics/lambertian.h): two-flux theory describes diffuse light, and Saunderson's
// k1 is then included in the lobe, as a spectrophotometer with the specular component included
// measures it. K, S per metre and x in metres: Virtuelium's pigment files and layer thickness
// map onto them unchanged (docs/materials.md, "pigment_layer").
//
// | key          | type                                   | unit | default | meaning                          |
// |--------------|----------------------------------------|------|---------|----------------------------------|
// | layers       | array (outside first) of layer objects | -    | -       | at least one                     |
// |  .pigments   | array of {K, S, concentration}         | -    | -       | or K and S on the layer itself   |
// |  .K, .S      | number or CSV "wavelength_nm,value"    | 1/m  | -       | absorption, scattering (>= 0)    |
// |  .concentration | number in [0, 1], sum <= 1          | -    | 1       | of a pigment in the layer        |
// |  .thickness_m | number > 0                            | m    | opaque  | absent: infinitely thick (last)  |
// | substrate    | spectrum or {"texture": ...} in [0, 1] | -    | 0       | background reflectance R_g       |
// | surface_ior  | number in [1, 3]                       | -    | -       | Saunderson correction from n     |
// | saunderson_k1, saunderson_k2 | numbers in [0, 1)      | -    | -       | or the coefficients themselves   |
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "vitrail/optics/kubelka_munk.h"
#include "vitrail/optics/lambertian.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

struct Pigment {
    optics::IorSpectrum k, s;
    float concentration = 1.0f;
};
struct PaintLayer {
    std::vector<Pigment> pigments;
    double thickness_m = INFINITY;
};

class PigmentLayer final : public MaterialModel {
public:
    PigmentLayer(std::vector<PaintLayer> layers, Reflectance substrate, bool corrected,
                 optics::SaundersonCoefficients saunderson)
        : m_layers(std::move(layers)),
          m_substrate(std::move(substrate)),
          m_corrected(corrected),
          m_saunderson(saunderson) {
        // R grows with R_g (and R' with R): the substrate's maximum bounds every uv.
        for (float l = 360.0f; l <= 830.0f; l += 2.0f)
            m_max_albedo = std::max(m_max_albedo, static_cast<float>(reflectance(l, m_substrate.max_value(), false)));
    }

    const char* type_name() const override { return "pigment_layer"; }
    bool is_specular() const override { return false; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool,
                         TransportMode) const override {
        return optics::LambertianBsdf(albedo(w, uv)).eval(wo, wi, w);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths&, Vec2f, bool) const override {
        return optics::LambertianBsdf::pdf(wo, wi);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool,
                      TransportMode) const override {
        if (wo.z <= 0) return {};
        return optics::LambertianBsdf(albedo(w, uv)).sample(wo, u_lobe, u, w);
    }
    float max_albedo() const override { return m_max_albedo; }

    // The stack's reflectance at one wavelength over a background r_g (warn: a K or S file's
    // out-of-range warning; not for the construction's scan of the whole range).
    double reflectance(float lambda_nm, double r_g, bool warn = true) const {
        double r = r_g;
        for (auto it = m_layers.rbegin(); it != m_layers.rend(); ++it) {
            double k = 0.0, s = 0.0;
            for (const Pigment& p : it->pigments) {
                k += p.concentration * (warn ? p.k(lambda_nm) : p.k.dense()(lambda_nm));
                s += p.concentration * (warn ? p.s(lambda_nm) : p.s.dense()(lambda_nm));
            }
            r = optics::km_layer_reflectance(k, s, it->thickness_m, r);
        }
        return m_corrected ? optics::saunderson(r, m_saunderson) : r;
    }

private:
    SampledSpectrum albedo(const SampledWavelengths& w, Vec2f uv) const {
        const SampledSpectrum rg = m_substrate.sample(w, uv);
        SampledSpectrum r;
        for (int i = 0; i < spectral::kSpectrumSamples; ++i) r[i] = static_cast<float>(reflectance(w.lambda[i], rg[i]));
        return r;
    }
    std::vector<PaintLayer> m_layers;
    Reflectance m_substrate;
    bool m_corrected;
    optics::SaundersonCoefficients m_saunderson;
    float m_max_albedo = 0.0f;
};

Pigment parse_pigment(JsonObject& p, const std::string& base_dir, bool with_concentration) {
    Pigment out;
    out.k = parse_real_spectrum(p, "K", base_dir, false);
    out.s = parse_real_spectrum(p, "S", base_dir, false);
    if (with_concentration) out.concentration = static_cast<float>(p.number_in("concentration", 1.0, 0.0, 1.0));
    return out;
}

}  // namespace

namespace materials {
MaterialModelPtr parse_pigment_layer(JsonObject& m, const ParseContext& c) {
    const Json& layers_json = m.required("layers");
    if (!layers_json.is_array() || layers_json.empty()) m.fail("layers", "expected a non-empty array of layers");
    std::vector<PaintLayer> layers;
    for (size_t i = 0; i < layers_json.size(); ++i) {
        const std::string where = m.pointer() + "/layers/" + std::to_string(i);
        if (!layers_json[i].is_object()) m.fail("layers/" + std::to_string(i), "expected a layer object");
        JsonObject l(layers_json[i], m.file(), where);
        PaintLayer layer;
        const bool mixture = l.has("pigments"), single = l.has("K") || l.has("S");
        if (mixture == single)
            l.fail(mixture ? "K" : "pigments", "a layer needs either \"pigments\" or \"K\" and \"S\"");
        if (mixture) {
            const Json& pj = l.required("pigments");
            if (!pj.is_array() || pj.empty()) l.fail("pigments", "expected a non-empty array of pigments");
            double total = 0.0;
            for (size_t j = 0; j < pj.size(); ++j) {
                if (!pj[j].is_object()) l.fail("pigments/" + std::to_string(j), "expected a pigment object");
                JsonObject p(pj[j], m.file(), where + "/pigments/" + std::to_string(j));
                layer.pigments.push_back(parse_pigment(p, c.base_dir, true));
                total += layer.pigments.back().concentration;
                p.finish();
            }
            if (total > 1.0 + 1e-6)
                l.fail("pigments",
                       fmt::format("the concentrations sum to {:g} (at most 1: the rest is binder)", total));
        } else {
            layer.pigments.push_back(parse_pigment(l, c.base_dir, false));
        }
        if (l.has("thickness_m")) {
            layer.thickness_m = l.number_in("thickness_m", 0.0, 0.0, 1e3);
            if (!(layer.thickness_m > 0.0))
                l.fail("thickness_m", "thickness_m must be > 0 (omit it for an opaque layer)");
        } else if (i + 1 < layers_json.size()) {
            l.fail("thickness_m", "only the last layer may be opaque (no thickness_m): the layers below it are hidden");
        }
        l.finish();
        layers.push_back(std::move(layer));
    }
    Reflectance substrate = parse_reflectance(m, "substrate", c.base_dir, 0.0f);
    optics::SaundersonCoefficients sc;
    bool corrected = false;
    if (m.has("surface_ior")) {
        if (m.has("saunderson_k1") || m.has("saunderson_k2"))
            m.fail("surface_ior", "give either surface_ior or saunderson_k1 and saunderson_k2");
        sc = optics::saunderson_from_ior(m.number_in("surface_ior", 1.5, 1.0, 3.0));
        corrected = true;
    } else if (m.has("saunderson_k1") || m.has("saunderson_k2")) {
        sc.k1 = m.number_in("saunderson_k1", 0.0, 0.0, 0.999);
        sc.k2 = m.number_in("saunderson_k2", 0.0, 0.0, 0.999);
        corrected = true;
    }
    return std::make_shared<PigmentLayer>(std::move(layers), std::move(substrate), corrected, sc);
}
}  // namespace materials

}  // namespace vitrail::scene
