// "rough_diffuse": a rough diffuse surface, Oren & Nayar 1994 ("Generalization of Lambert's
// Reflectance Model", SIGGRAPH '94), the qualitative model of their eq. 30: V-cavities of
// Lambertian facets whose slope angles are normal with standard deviation sigma (radians),
//
//   f(wo, wi) = rho / pi * (A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta)),
//   A = 1 - 0.5 sigma^2 / (sigma^2 + 0.33),  B = 0.45 sigma^2 / (sigma^2 + 0.09),
//   alpha = max(theta_i, theta_o),  beta = min(theta_i, theta_o).
//
// sigma = 0 is Lambert exactly (A = 1, B = 0). f is symmetric in wo and wi (reciprocal). The
// model drops interreflection between facets, so it loses energy as sigma grows: the albedo at
// normal incidence is rho A (0.56 rho at sigma = 90 deg). Being a fit, it also gains a little
// for small sigma towards grazing wo: at most 1.4 % (rho 1.014 at sigma = 10 deg, theta_o = 89
// deg). One-sided like "diffuse"; sampled with the cosine-weighted hemisphere
// (optics/lambertian.h), pdf = cos(theta_i) / pi, so a single sample's weight
// rho (A + B ... tan(beta)) exceeds rho when wo and wi both graze (the mean does not).
//
// | key         | type                                 | unit   | default | meaning                          |
// |-------------|--------------------------------------|--------|---------|----------------------------------|
// | reflectance | spectrum or {"texture": ...} in [0,1]| -      | 0.5     | facet albedo rho(lambda, uv)     |
// | sigma_deg   | number in [0, 90]                    | degree | 20      | facet slope deviation sigma      |
// docs/materials.md, "rough_diffuse". This file is the worked example of docs/architecture.md,
// "Adding a material": the model, its parser and this table, plus one line in registry.cpp.
#include <algorithm>
#include <cmath>

#include "vitrail/optics/lambertian.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene {
namespace {

class RoughDiffuse final : public MaterialModel {
public:
    RoughDiffuse(Reflectance reflectance, float sigma_rad) : m_reflectance(std::move(reflectance)) {
        const float s2 = sigma_rad * sigma_rad;
        m_a = 1.0f - 0.5f * s2 / (s2 + 0.33f);
        m_b = 0.45f * s2 / (s2 + 0.09f);
    }

    const char* type_name() const override { return "rough_diffuse"; }
    bool is_specular() const override { return false; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool,
                         TransportMode) const override {
        if (wo.z <= 0 || wi.z <= 0) return SampledSpectrum(0.0f);
        return m_reflectance.sample(w, uv) * (kInvPi * shape(wo, wi));
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths&, Vec2f, bool) const override {
        return optics::LambertianBsdf::pdf(wo, wi);
    }
    BsdfSample sample(Vec3f wo, float, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool,
                      TransportMode mode) const override {
        BsdfSample s;
        if (wo.z <= 0) return s;
        s.wi = optics::sample_cosine_hemisphere(u);
        s.pdf = optics::LambertianBsdf::pdf(wo, s.wi);
        s.f = eval(wo, s.wi, w, uv, true, mode);
        s.flags = optics::kBsdfReflection | optics::kBsdfDiffuse;
        return s;
    }
    // The largest directional albedo: rho, or 1.4 % more at grazing for small sigma (above).
    float max_albedo() const override { return (m_b == 0.0f ? m_a : 1.015f) * m_reflectance.max_value(); }

private:
    // A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta), both directions above the surface.
    float shape(Vec3f wo, Vec3f wi) const {
        if (m_b == 0.0f) return m_a;
        const float sin_o = std::sqrt(std::max(0.0f, 1.0f - wo.z * wo.z));
        const float sin_i = std::sqrt(std::max(0.0f, 1.0f - wi.z * wi.z));
        float cos_dphi = 0.0f;
        if (sin_o > 1e-4f && sin_i > 1e-4f) cos_dphi = std::max(0.0f, (wo.x * wi.x + wo.y * wi.y) / (sin_o * sin_i));
        // alpha is the larger angle (smaller cosine), beta the smaller one.
        const float sin_alpha = wi.z < wo.z ? sin_i : sin_o;
        const float tan_beta = wi.z < wo.z ? sin_o / wo.z : sin_i / wi.z;
        return m_a + m_b * cos_dphi * sin_alpha * tan_beta;
    }
    Reflectance m_reflectance;
    float m_a = 1.0f, m_b = 0.0f;
};

}  // namespace

namespace materials {
MaterialModelPtr parse_rough_diffuse(JsonObject& m, const ParseContext& c) {
    Reflectance reflectance = parse_reflectance(m, "reflectance", c.base_dir, 0.5f);
    const double sigma_deg = m.number_in("sigma_deg", 20.0, 0.0, 90.0);
    return std::make_shared<RoughDiffuse>(std::move(reflectance), degrees_to_radians(static_cast<float>(sigma_deg)));
}
}  // namespace materials

}  // namespace vitrail::scene
