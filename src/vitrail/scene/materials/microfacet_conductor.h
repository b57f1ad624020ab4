#pragma once
// The scattering model shared by the metal types whose optical constants or roughness are not
// "conductor"'s (anisotropic_conductor, alloy): optics::ConductorBsdf (smooth mirror or GGX with
// alpha_x, alpha_y; complex Fresnel per wavelength) on an owned or library ComplexIor, with the
// anisotropy axes rotated by `rotation_rad` about the normal in the local frame.
#include <cmath>
#include <memory>

#include "vitrail/optics/conductor.h"
#include "vitrail/scene/material.h"

namespace vitrail::scene::materials {

class MicrofacetConductor final : public MaterialModel {
public:
    MicrofacetConductor(const char* type, const optics::ComplexIor* ior,
                        std::shared_ptr<const optics::ComplexIor> owned, float alpha_x, float alpha_y,
                        float rotation_rad)
        : m_type(type),
          m_owned(std::move(owned)),
          m_bsdf(ior, optics::TrowbridgeReitz(alpha_x, alpha_y)),
          m_cos(std::cos(rotation_rad)),
          m_sin(std::sin(rotation_rad)) {}

    const char* type_name() const override { return m_type; }
    bool is_specular() const override { return m_bsdf.flags() & optics::kBsdfSpecular; }
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool, TransportMode) const override {
        return m_bsdf.eval(to_axes(wo), to_axes(wi), w);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f, bool) const override {
        return m_bsdf.pdf(to_axes(wo), to_axes(wi), w);
    }
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f, bool,
                      TransportMode) const override {
        BsdfSample s = m_bsdf.sample(to_axes(wo), u_lobe, u, w);
        s.wi = from_axes(s.wi);
        return s;
    }
    const optics::ConductorBsdf& bsdf() const { return m_bsdf; }

private:
    // The frame whose x axis is the local x rotated by the rotation about z.
    Vec3f to_axes(Vec3f v) const { return {m_cos * v.x + m_sin * v.y, -m_sin * v.x + m_cos * v.y, v.z}; }
    Vec3f from_axes(Vec3f v) const { return {m_cos * v.x - m_sin * v.y, m_sin * v.x + m_cos * v.y, v.z}; }
    const char* m_type;
    std::shared_ptr<const optics::ComplexIor> m_owned;
    optics::ConductorBsdf m_bsdf;
    float m_cos, m_sin;
};

// "alpha_x" / "alpha_y" (GGX, in [0, 1]), or "ward_alpha_x" / "ward_alpha_y" (Ward 1992's
// RMS slopes, mapped alpha = the same number: Walter et al. 2007 §5.2), or "roughness" (both
// alpha = roughness^2); "rotation_deg" turns the axes about the normal. Absent: smooth.
struct Anisotropy {
    float alpha_x = 0.0f, alpha_y = 0.0f, rotation_rad = 0.0f;
};
inline Anisotropy parse_anisotropy(JsonObject& m) {
    Anisotropy a;
    const bool ggx = m.has("alpha_x") || m.has("alpha_y"), ward = m.has("ward_alpha_x") || m.has("ward_alpha_y"),
               rough = m.has("roughness");
    if (int(ggx) + int(ward) + int(rough) > 1)
        m.fail(ggx ? "alpha_x" : "ward_alpha_x", "give one of alpha_x/alpha_y, ward_alpha_x/ward_alpha_y or roughness");
    if (rough) {
        a.alpha_x = a.alpha_y = optics::TrowbridgeReitz::roughness_to_alpha(parse_roughness(m));
    } else {
        const std::string px = ward ? "ward_alpha_x" : "alpha_x", py = ward ? "ward_alpha_y" : "alpha_y";
        a.alpha_x = static_cast<float>(m.number_in(px, 0.0, 0.0, 1.0));
        a.alpha_y = static_cast<float>(m.number_in(py, a.alpha_x, 0.0, 1.0));
    }
    a.rotation_rad = degrees_to_radians(static_cast<float>(m.number_in("rotation_deg", 0.0, -360.0, 360.0)));
    return a;
}

}  // namespace vitrail::scene::materials
