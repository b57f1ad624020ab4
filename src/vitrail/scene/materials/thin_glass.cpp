// "thin_glass": a thin pane as one surface, mirror reflection R and straight-through
// transmission T (optics/thin_glass.h, which also gives the lobe choice). Shadow rays cross it
// with T. Two forms:
//  - legacy (none of material / thickness_mm / transmittance_map): fixed T and R spectra, the
//    same at every angle (R + T <= 1: checked over 400-700 nm, T clamped to 1 - R elsewhere);
//  - physical: the thin-slab model of a pane of n + i k (optics/thin_slab.h). A measured normal
//    transmittance is folded into k at load (an effective extinction that makes the slab's T at
//    normal incidence equal the measurement); with a transmittance_map, k comes from the map at
//    the surface's uv (a stained-glass panel measured at points, or a multispectral image).
//
// | key               | type                               | unit | default         | meaning                       |
// |-------------------|------------------------------------|------|-----------------|-------------------------------|
// | transmittance     | spectrum in [0, 1]                 | -    | 0.9 (legacy)    | T (legacy) / measured T(0)    |
// | reflectance       | spectrum in [0, 1] (legacy only)   | -    | 0.08            | R                             |
// | material          | library name or .csv/.yml file     | -    | glass/soda-lime | the pane's n + i k            |
// | thickness_mm      | number in [0.001, 1000]            | mm   | 3               | pane thickness                |
// | transmittance_map | {"points": [...]} or {"exr": file} | -    | -               | measured T(0) over uv         |
// docs/materials.md, "thin_glass" and "Transmittance maps".
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "vitrail/core/error.h"
#include "vitrail/optics/thin_glass.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"
#include "vitrail/scene/spectrum_spec.h"

namespace vitrail::scene {
namespace {

namespace fs = std::filesystem;

class ThinGlass final : public MaterialModel {
public:
    // Legacy: fixed spectra.
    ThinGlass(const DenseSpectrum& transmittance, const DenseSpectrum& reflectance)
        : m_transmittance(transmittance), m_reflectance(reflectance) {}
    // Physical: a slab of ior, thickness_m thick, with k from k_map when set.
    ThinGlass(std::shared_ptr<const optics::ComplexIor> ior, float thickness_m,
              std::shared_ptr<const SpectralTexture> k_map)
        : m_slab_ior(std::move(ior)), m_thickness_m(thickness_m), m_k_map(std::move(k_map)) {}

    const char* type_name() const override { return "thin_glass"; }
    bool is_specular() const override { return true; }
    // Delta lobes only.
    SampledSpectrum eval(Vec3f, Vec3f, const SampledWavelengths&, Vec2f, bool, TransportMode) const override {
        return SampledSpectrum(0.0f);
    }
    float pdf(Vec3f, Vec3f, const SampledWavelengths&, Vec2f, bool) const override { return 0.0f; }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool,
                      TransportMode) const override {
        return bsdf(w, uv).sample(wo, u_lobe, u, w);
    }
    float max_albedo() const override {
        if (m_slab_ior) return 1.0f;  // R + T <= 1 by construction of the slab model
        return m_reflectance.max_value() + m_transmittance.max_value();
    }

    bool passes_shadow_rays() const override { return true; }
    void glass_rt(float abs_cos_theta, const SampledWavelengths& w, Vec2f uv, SampledSpectrum* r,
                  SampledSpectrum* t) const override {
        bsdf(w, uv).reflectance_transmittance(abs_cos_theta, w, r, t);
    }
    SampledSpectrum shadow_transmittance(float cos_theta, const SampledWavelengths& w, Vec2f uv) const override {
        return bsdf(w, uv).shadow_transmittance(std::fabs(cos_theta), w);
    }
    float pass_through_probability(float cos_theta, const SampledWavelengths& w, Vec2f uv) const override {
        return bsdf(w, uv).pass_through_probability(std::fabs(cos_theta), w);
    }

private:
    optics::ThinGlassBsdf bsdf(const SampledWavelengths& w, Vec2f uv) const {
        if (!m_slab_ior) return optics::ThinGlassBsdf::fixed(m_reflectance.sample(w), m_transmittance.sample(w));
        if (m_k_map) return optics::ThinGlassBsdf(m_slab_ior.get(), m_k_map->lookup(uv, w), m_thickness_m);
        return optics::ThinGlassBsdf(m_slab_ior.get(), m_thickness_m);
    }
    DenseSpectrum m_transmittance{0.9f}, m_reflectance{0.08f};  // legacy
    std::shared_ptr<const optics::ComplexIor> m_slab_ior;       // physical
    float m_thickness_m = 0.003f;
    std::shared_ptr<const SpectralTexture> m_k_map;  // extinction k(lambda) per texel
};

// The slab's one-pass internal transmittance at normal incidence that makes the thin slab's
// normal transmittance T_slab = T1^2 tau / (1 - R1^2 tau^2) (thin_slab.h, s = p at normal
// incidence) equal t_measured: the positive root of t R1^2 tau^2 + T1^2 tau - t = 0.
double internal_from_measured(double t_measured, double n) {
    const double r1 = ((n - 1) / (n + 1)) * ((n - 1) / (n + 1)), t1 = 1 - r1;
    if (t_measured <= 0) return 0.0;
    const double a = t_measured * r1 * r1;
    if (a < 1e-15) return t_measured / (t1 * t1);
    return (-t1 * t1 + std::sqrt(t1 * t1 * t1 * t1 + 4 * a * t_measured)) / (2 * a);
}
// The largest normal transmittance a lossless pane of index n has: (1 - R1) / (1 + R1).
double lossless_transmittance(double n) {
    const double r1 = ((n - 1) / (n + 1)) * ((n - 1) / (n + 1));
    return (1 - r1) / (1 + r1);
}
// Effective extinction k with exp(-4 pi k d / lambda) = tau.
float extinction_from_internal(double tau, double lambda_nm, double thickness_m) {
    tau = std::clamp(tau, 1e-30, 1.0);
    return static_cast<float>(-std::log(tau) * lambda_nm * 1e-9 / (4 * kPi * thickness_m));
}

// "transmittance_map": {"points": [...], "interpolation": ..} or {"exr": "map.exr"}: the measured
// normal transmittance over the surface (a texture of spectra in [0, 1]).
SpectralTexture parse_transmittance_map(JsonObject& o, const std::string& base_dir) {
    const bool has_points = o.has("points"), has_exr = o.has("exr");
    if (has_points == has_exr) o.fail("", "a transmittance_map needs exactly one of \"points\" or \"exr\"");
    if (has_exr) {
        const std::string path = resolve_path(o.string("exr"), base_dir);
        const TextureFilter filter = parse_filter(o, TextureFilter::kBilinear);
        const TextureWrap wrap = parse_wrap(o, TextureWrap::kClamp);
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) o.fail("exr", fmt::format("spectral EXR '{}' not found", path));
        SpectralTexture tex;
        try {
            tex = load_spectral_texture(path, 1.0f, filter, wrap);
        } catch (const InputError& e) {
            o.fail("exr", e.what());
        }
        if (tex.max_value() > 1.01f)
            o.fail("exr", fmt::format("a transmittance map must stay within [0, 1] (max {:g})", tex.max_value()));
        o.finish();
        return tex;
    }
    const Json& pts = o.required("points");
    if (!pts.is_array() || pts.empty())
        o.fail("points", "expected a non-empty array of {\"uv\": [u, v], \"spectrum\": ...}");
    std::vector<MeasuredPoint> points;
    for (size_t i = 0; i < pts.size(); ++i) {
        JsonObject p(pts[i], o.file(), fmt::format("{}/points/{}", o.pointer(), i));
        const Json& uv = p.required("uv");
        if (!uv.is_array() || uv.size() != 2 || !uv[0].is_number() || !uv[1].is_number())
            p.fail("uv", "expected [u, v]");
        MeasuredPoint mp;
        mp.uv = {uv[0].get<float>(), uv[1].get<float>()};
        if (!std::isfinite(mp.uv.x) || !std::isfinite(mp.uv.y)) p.fail("uv", "must be finite");
        mp.spectrum = parse_spectrum(p, "spectrum", SpectrumUsage::Reflectance, base_dir);
        p.finish();
        points.push_back(std::move(mp));
    }
    const std::string interp = o.string("interpolation", "idw");
    PointInterpolation mode;
    if (interp == "idw")
        mode = PointInterpolation::kInverseDistance;
    else if (interp == "nearest")
        mode = PointInterpolation::kNearest;
    else
        o.fail("interpolation", fmt::format("unknown interpolation '{}' (nearest, idw)", interp));
    const float power = static_cast<float>(o.number_in("power", 2.0, 0.1, 16.0));
    const int res = static_cast<int>(o.integer_in("resolution", 64, 1, 1024));
    const TextureWrap wrap = parse_wrap(o, TextureWrap::kClamp);
    o.finish();
    return texture_from_points(points, mode, res, power, wrap, o.where("points"));
}

MaterialModelPtr parse(JsonObject& m, const std::string& base_dir) {
    const bool physical = m.has("material") || m.has("thickness_mm") || m.has("transmittance_map");
    if (!physical) {
        // Legacy: fixed spectra, the same at every angle.
        DenseSpectrum transmittance(0.9f), reflectance(0.08f);
        if (m.has("transmittance"))
            transmittance = parse_spectrum(m, "transmittance", SpectrumUsage::Reflectance, base_dir);
        if (m.has("reflectance")) reflectance = parse_spectrum(m, "reflectance", SpectrumUsage::Reflectance, base_dir);
        // R + T <= 1 is checked over 400-700 nm for measured spectra; elsewhere T is clamped to 1 - R.
        // RGB triples are clamped without complaint: their smooth spectra approach 1 at the ends.
        const Json* tj = m.find("transmittance");
        const bool from_rgb = tj && tj->is_array();
        for (int l = 400; l <= 700 && !from_rgb; l += 5)
            if (transmittance(float(l)) + reflectance(float(l)) > 1.01f)
                m.fail("transmittance", fmt::format("transmittance + reflectance exceed 1 at {} nm", l));
        const DenseSpectrum& t = transmittance;
        const DenseSpectrum& r = reflectance;
        return make_thin_glass(DenseSpectrum::from_function([&](float l) { return std::min(t(l), 1.0f - r(l)); }), r);
    }
    if (m.has("reflectance"))
        m.fail("reflectance",
               "a physical thin glass (material / thickness_mm / transmittance_map) takes its "
               "reflectance from the slab model; remove \"reflectance\"");
    const optics::ComplexIor& base = m.has("material") ? parse_optical_constants(m, "material", base_dir)
                                                       : optics::named_material("glass/soda-lime");
    const float thickness_m = static_cast<float>(m.number_in("thickness_mm", 3.0, 1e-3, 1000.0) * 1e-3);
    const spectral::DenseSpectrum& n_dense = base.n_spectrum().dense();
    const double d = thickness_m;
    if (m.has("transmittance") && m.has("transmittance_map"))
        m.fail("transmittance", "give either \"transmittance\" or \"transmittance_map\", not both");
    optics::IorSpectrum k = base.k_spectrum();
    if (m.has("transmittance")) {
        // A measured pane: scale the slab's internal transmittance so that T(normal) = T_measured.
        const DenseSpectrum tm = parse_spectrum(m, "transmittance", SpectrumUsage::Reflectance, base_dir);
        const Json* tj = m.find("transmittance");
        const bool from_rgb = tj && tj->is_array();
        for (int l = 400; l <= 700 && !from_rgb; l += 5) {
            const double tmax = lossless_transmittance(n_dense(float(l)));
            if (tm(float(l)) > tmax + 0.01)
                m.fail(
                    "transmittance",
                    fmt::format("transmittance {:.4f} at {} nm exceeds {:.4f}, the most a lossless pane of n = {:.4f} "
                                "transmits (R + T would exceed 1)",
                                tm(float(l)), l, tmax, n_dense(float(l))));
        }
        const DenseSpectrum kd = DenseSpectrum::from_function(
            [&](float l) { return extinction_from_internal(internal_from_measured(tm(l), n_dense(l)), l, d); });
        k = optics::IorSpectrum(kd, base.n_spectrum().min_nm(), base.n_spectrum().max_nm(),
                                base.name() + " with measured transmittance");
    }
    auto slab_ior = std::make_shared<const optics::ComplexIor>(base.n_spectrum(), k, base.name());
    std::shared_ptr<const SpectralTexture> k_map;
    if (m.has("transmittance_map")) {
        JsonObject mo = m.object("transmittance_map");
        SpectralTexture tex = parse_transmittance_map(mo, base_dir);
        // Texels: measured normal transmittance -> effective extinction k of the pane.
        tex.transform_tabulated([&](float l, float t) {
            return extinction_from_internal(internal_from_measured(std::min(t, 1.0f), n_dense(l)), l, d);
        });
        k_map = std::make_shared<SpectralTexture>(std::move(tex));
    }
    return std::make_shared<ThinGlass>(std::move(slab_ior), thickness_m, std::move(k_map));
}

}  // namespace

MaterialModelPtr make_thin_glass(const DenseSpectrum& transmittance, const DenseSpectrum& reflectance) {
    return std::make_shared<ThinGlass>(transmittance, reflectance);
}

namespace materials {
MaterialModelPtr parse_thin_glass(JsonObject& m, const ParseContext& c) { return parse(m, c.base_dir); }
}  // namespace materials

}  // namespace vitrail::scene
