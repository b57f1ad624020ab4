// "varnished_diffuse": a Lambertian body under a clear dielectric coat (varnished wood and
// paintings, glazed tiles, gloss paint), smooth or rough. Specular lobe: the coat's Fresnel
// reflection, a mirror (smooth) or GGX microfacets (rough; microfacet.h, Walter et al. 2007
// eq. 20). Body: light refracted into the coat, reflected by the Lambertian base of albedo rho
// and bounced between base and coat (internal diffuse reflectance r_i of the coat, the
// hemispherical average of the Fresnel reflectance from inside; optics/kubelka_munk.h,
// saunderson_from_ior), leaves through the coat; with E(mu) the specular lobe's directional
// albedo and E_avg = 2 int E(mu) mu dmu, the energy-conserving coupling of Kelemen &
// Szirmay-Kalos 2001 ("A Microfacet Based Coupled Specular-Matte BRDF Model with Importance
// Sampling", Eurographics short papers, eq. 5) with the internal bounces of Weidlich & Wilkie
// 2007 ("Arbitrarily Layered Micro-Facet Surfaces", GRAPHITE, §4):
//
//   f_d(wo, wi) = rho (1 - E(mu_i)) (1 - E(mu_o)) (1 - r_i) / (pi (1 - E_avg) (1 - rho r_i)).
//
// It is reciprocal, and the directional albedo is E(mu_o) + (1 - E(mu_o)) rho (1 - r_i) /
// (1 - rho r_i): exactly 1 for rho = 1 (white furnace), E for rho = 0. Smooth, E = F and
// (1 - r_i) / (1 - E_avg) = 1 / n^2: the classic smooth coated-diffuse form (radiance crossing
// the coat twice). Rough, E is tabulated at construction (the VNDF estimator F G2 / G1 on a
// stratified grid) and the internal bounces keep the smooth r_i (an approximation). One-sided.
// Sampling: the specular lobe with probability E(mu_o) / (E(mu_o) + (1 - E(mu_o)) mean(rho)),
// else cosine-weighted.
//
// | key         | type                                  | unit | default | meaning                      |
// |-------------|---------------------------------------|------|---------|------------------------------|
// | reflectance | spectrum or {"texture": ...} in [0,1] | -    | 0.5     | the body's albedo rho        |
// | ior         | number in (1, 3]                      | -    | 1.5     | the coat's index n           |
// | roughness   | number in [0, 1]                      | -    | 0       | coat roughness, alpha = r^2  |
// docs/materials.md, "varnished_diffuse".
#include <array>
#include <cmath>

#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/kubelka_munk.h"
#include "vitrail/optics/lambertian.h"
#include "vitrail/optics/microfacet.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

using optics::BsdfSample;

class VarnishedDiffuse final : public MaterialModel {
public:
    static constexpr int kTable = 64;

    VarnishedDiffuse(Reflectance reflectance, float ior, float roughness)
        : m_rho(std::move(reflectance)), m_eta(ior), m_distrib(optics::TrowbridgeReitz::from_roughness(roughness)) {
        m_ri = static_cast<float>(optics::saunderson_from_ior(ior).k2);
        if (!smooth()) {
            // E(mu) at mu_j = (j + 0.5) / kTable (and E(0) = 1 by continuity of F -> 1).
            const int n = 96;
            for (int j = 0; j < kTable; ++j) {
                const float mu = (j + 0.5f) / kTable;
                const Vec3f wo{std::sqrt(1.0f - mu * mu), 0.0f, mu};
                double sum = 0.0;
                for (int a = 0; a < n; ++a)
                    for (int b = 0; b < n; ++b) {
                        const Vec3f wm = m_distrib.sample_wm(wo, {(a + 0.5f) / n, (b + 0.5f) / n});
                        const Vec3f wi = optics::reflect(wo, wm);
                        if (wi.z <= 0.0f) continue;
                        sum += optics::fr_dielectric(dot(wo, wm), m_eta) * m_distrib.g(wo, wi) / m_distrib.g1(wo);
                    }
                m_e[j] = static_cast<float>(sum / (n * n));
            }
        }
        // E_avg = 2 int_0^1 E(mu) mu dmu (midpoint rule; the same E that eval uses).
        const int steps = 2048;
        double avg = 0.0;
        for (int i = 0; i < steps; ++i) {
            const float mu = (i + 0.5f) / steps;
            avg += 2.0 * specular_albedo(mu) * mu / steps;
        }
        m_e_avg = static_cast<float>(avg);
        const float rho = m_rho.max_value();
        const float body = rho * (1.0f - m_ri) / (1.0f - rho * m_ri);
        for (int j = 0; j <= kTable; ++j) {
            const float e = specular_albedo(j / static_cast<float>(kTable));
            m_max_albedo = std::max(m_max_albedo, e + (1.0f - e) * body);
        }
    }

    const char* type_name() const override { return "varnished_diffuse"; }
    bool is_specular() const override { return false; }
    bool has_delta_lobe() const override { return smooth(); }  // the coat's mirror reflection

    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool,
                         TransportMode) const override {
        if (wo.z <= 0.0f || wi.z <= 0.0f) return SampledSpectrum(0.0f);
        return body(wo, wi, m_rho.sample(w, uv)) + SampledSpectrum(specular(wo, wi));
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool) const override {
        if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
        const float ps = specular_probability(wo, m_rho.sample(w, uv));
        return ps * specular_pdf(wo, wi) + (1.0f - ps) * wi.z * kInvPi;
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool,
                      TransportMode) const override {
        BsdfSample s;
        if (wo.z <= 0.0f) return s;
        const SampledSpectrum rho = m_rho.sample(w, uv);
        const float ps = specular_probability(wo, rho);
        if (u_lobe < ps) {
            if (smooth()) {
                s.wi = Vec3f(-wo.x, -wo.y, wo.z);
                s.f = SampledSpectrum(optics::fr_dielectric(wo.z, m_eta) / wo.z);
                s.pdf = ps;
                s.flags = optics::kBsdfReflection | optics::kBsdfSpecular;
                return s;
            }
            s.wi = optics::reflect(wo, m_distrib.sample_wm(wo, u));
            if (s.wi.z <= 0.0f) return {};
            s.flags = optics::kBsdfReflection | optics::kBsdfGlossy;
        } else {
            s.wi = optics::sample_cosine_hemisphere(u);
            if (s.wi.z <= 0.0f) return {};
            s.flags = optics::kBsdfReflection | optics::kBsdfDiffuse;
        }
        s.f = body(wo, s.wi, rho) + SampledSpectrum(specular(wo, s.wi));
        s.pdf = ps * specular_pdf(wo, s.wi) + (1.0f - ps) * s.wi.z * kInvPi;
        return s;
    }
    float max_albedo() const override { return m_max_albedo; }

    // E(mu): the specular lobe's directional albedo (F(mu) when smooth).
    float specular_albedo(float mu) const {
        if (smooth()) return optics::fr_dielectric(mu, m_eta);
        const float x = mu * kTable - 0.5f;
        if (x <= 0.0f) {  // towards mu = 0, E -> 1 (grazing Fresnel)
            const float t = std::max(0.0f, x + 0.5f) * 2.0f;
            return 1.0f + (m_e[0] - 1.0f) * t;
        }
        const int j = std::min(static_cast<int>(x), kTable - 2);
        const float t = std::min(1.0f, x - j);
        return m_e[j] + (m_e[j + 1] - m_e[j]) * t;
    }

private:
    bool smooth() const { return m_distrib.effectively_smooth(); }
    SampledSpectrum body(Vec3f wo, Vec3f wi, const SampledSpectrum& rho) const {
        const float geometric =
            (1.0f - specular_albedo(wi.z)) * (1.0f - specular_albedo(wo.z)) * (1.0f - m_ri) / (kPi * (1.0f - m_e_avg));
        SampledSpectrum f;
        for (int i = 0; i < spectral::kSpectrumSamples; ++i) f[i] = rho[i] * geometric / (1.0f - rho[i] * m_ri);
        return f;
    }
    float specular(Vec3f wo, Vec3f wi) const {
        if (smooth()) return 0.0f;
        const Vec3f wm = normalize(wo + wi);
        return m_distrib.d(wm) * m_distrib.g(wo, wi) * optics::fr_dielectric(dot(wo, wm), m_eta) / (4.0f * wo.z * wi.z);
    }
    float specular_pdf(Vec3f wo, Vec3f wi) const {
        if (smooth()) return 0.0f;
        const Vec3f wm = normalize(wo + wi);
        const float c = dot(wo, wm);
        return c > 0.0f ? m_distrib.pdf(wo, wm) / (4.0f * c) : 0.0f;
    }
    float specular_probability(Vec3f wo, const SampledSpectrum& rho) const {
        const float e = specular_albedo(wo.z);
        const float d = (1.0f - e) * rho.average();
        return e + d > 0.0f ? e / (e + d) : 1.0f;
    }

    Reflectance m_rho;
    float m_eta;
    optics::TrowbridgeReitz m_distrib;
    float m_ri = 0.0f, m_e_avg = 0.0f, m_max_albedo = 0.0f;
    std::array<float, kTable> m_e{};
};

}  // namespace

namespace materials {
MaterialModelPtr parse_varnished_diffuse(JsonObject& m, const ParseContext& c) {
    Reflectance rho = parse_reflectance(m, "reflectance", c.base_dir, 0.5f);
    const double ior = m.number_in("ior", 1.5, 1.0, 3.0);
    if (!(ior > 1.0)) m.fail("ior", "the coat's ior must be > 1 (use \"diffuse\" for an uncoated body)");
    return std::make_shared<VarnishedDiffuse>(std::move(rho), static_cast<float>(ior), parse_roughness(m));
}
}  // namespace materials

}  // namespace vitrail::scene
