#pragma once
// The Trowbridge-Reitz (GGX) microfacet distribution in the local frame (normal = +z):
//  - D(wm) = 1 / (pi ax ay cos^4 theta (1 + tan^2 theta (cos^2 phi / ax^2 + sin^2 phi / ay^2))^2)
//    (Trowbridge & Reitz 1975; Walter et al. 2007, "Microfacet Models for Refraction through
//    Rough Surfaces", EGSR, eq. 33; anisotropic form Heitz 2014 eq. 85);
//  - Smith's Lambda(w) = (sqrt(1 + alpha^2(phi) tan^2 theta) - 1) / 2, G1 = 1 / (1 + Lambda) and
//    the height-correlated masking-shadowing G = 1 / (1 + Lambda(wo) + Lambda(wi)) (Heitz 2014,
//    "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2),
//    eqs. 72, 86, 99);
//  - the distribution of visible normals D_w(wm) = G1(w) max(0, w.wm) D(wm) / cos theta_w
//    (Heitz 2014 eq. 16) and its sampling by Heitz 2018, "Sampling the GGX Distribution of
//    Visible Normals", JCGT 7(4), listing 1.
// Roughness to alpha: alpha = roughness^2 (Burley 2012, "Physically-Based Shading at Disney",
// §5.4), so roughness is perceptually linear; roughness 0 is a perfectly smooth (delta) surface.
#include <cmath>

#include "vitrail/core/math.h"

namespace vitrail::optics {

class TrowbridgeReitz {
public:
    TrowbridgeReitz() = default;
    TrowbridgeReitz(float alpha_x, float alpha_y) : m_ax(alpha_x), m_ay(alpha_y) {
        // Below this alpha the lobe is narrower than float directions resolve: treat as smooth
        // (pbrt-v4 TrowbridgeReitzDistribution::EffectivelySmooth), but keep D finite.
        if (!effectively_smooth()) {
            m_ax = std::max(m_ax, 1e-4f);
            m_ay = std::max(m_ay, 1e-4f);
        }
    }
    static float roughness_to_alpha(float roughness) { return roughness * roughness; }
    static TrowbridgeReitz from_roughness(float roughness) {
        const float a = roughness_to_alpha(roughness);
        return {a, a};
    }

    bool effectively_smooth() const { return std::max(m_ax, m_ay) < 1e-3f; }
    float alpha_x() const { return m_ax; }
    float alpha_y() const { return m_ay; }

    float d(Vec3f wm) const {
        const float cos2 = wm.z * wm.z;
        const float sin2 = std::max(0.0f, 1.0f - cos2);
        const float cos4 = cos2 * cos2;
        if (cos4 < 1e-16f) return 0.0f;
        const float tan2 = sin2 / cos2;
        float cos2_phi = 1.0f, sin2_phi = 0.0f;
        if (sin2 > 0.0f) {
            cos2_phi = wm.x * wm.x / sin2;
            sin2_phi = wm.y * wm.y / sin2;
        }
        const float e = tan2 * (cos2_phi / (m_ax * m_ax) + sin2_phi / (m_ay * m_ay));
        return 1.0f / (kPi * m_ax * m_ay * cos4 * (1.0f + e) * (1.0f + e));
    }
    float lambda(Vec3f w) const {
        const float cos2 = w.z * w.z;
        const float sin2 = std::max(0.0f, 1.0f - cos2);
        if (cos2 == 0.0f) return kInfinity;
        const float tan2 = sin2 / cos2;
        float alpha2 = m_ax * m_ax;
        if (sin2 > 0.0f) alpha2 = (w.x * w.x * m_ax * m_ax + w.y * w.y * m_ay * m_ay) / sin2;
        return 0.5f * (std::sqrt(1.0f + alpha2 * tan2) - 1.0f);
    }
    float g1(Vec3f w) const { return 1.0f / (1.0f + lambda(w)); }
    float g(Vec3f wo, Vec3f wi) const { return 1.0f / (1.0f + lambda(wo) + lambda(wi)); }
    // Density of visible normals seen from w. For w below the surface it is the density seen
    // from the mirrored direction -w (what sample_wm draws), so wm is visible if w.wm has the
    // sign of w.z; back-facing normals have density 0.
    float d_visible(Vec3f w, Vec3f wm) const {
        const float cw = dot(w, wm);
        if (w.z == 0.0f || w.z * cw <= 0.0f) return 0.0f;
        return g1(w) / std::fabs(w.z) * d(wm) * std::fabs(cw);
    }
    float pdf(Vec3f w, Vec3f wm) const { return d_visible(w, wm); }

    // A visible normal for direction w (Heitz 2018, listing 1), u in [0,1)^2. w below the
    // surface is mirrored to the upper hemisphere first; the result has wm.z > 0.
    Vec3f sample_wm(Vec3f w, Vec2f u) const {
        Vec3f vh = normalize(Vec3f(m_ax * w.x, m_ay * w.y, w.z));
        if (vh.z < 0.0f) vh = -vh;
        const float lensq = vh.x * vh.x + vh.y * vh.y;
        const Vec3f t1 =
            lensq > 1e-12f ? Vec3f(-vh.y, vh.x, 0.0f) * (1.0f / std::sqrt(lensq)) : Vec3f(1.0f, 0.0f, 0.0f);
        const Vec3f t2 = cross(vh, t1);
        const float r = std::sqrt(u.x);
        const float phi = 2.0f * kPi * u.y;
        const float p1 = r * std::cos(phi);
        float p2 = r * std::sin(phi);
        const float s = 0.5f * (1.0f + vh.z);
        p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * p2;
        const Vec3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2));
        return normalize(Vec3f(m_ax * nh.x, m_ay * nh.y, std::max(1e-6f, nh.z)));
    }

private:
    float m_ax = 0.0f, m_ay = 0.0f;
};

inline Vec3f reflect(Vec3f wo, Vec3f n) { return -wo + n * (2.0f * dot(wo, n)); }

// Refraction of wi (pointing away from the surface) through a surface with normal n and
// relative index eta = n_inside / n_outside (inside = opposite to n). Returns false under total
// internal reflection; *etap is the index ratio actually crossed (eta or 1/eta).
inline bool refract(Vec3f wi, Vec3f n, float eta, float* etap, Vec3f* wt) {
    float cos_i = dot(n, wi);
    if (cos_i < 0.0f) {
        eta = 1.0f / eta;
        cos_i = -cos_i;
        n = -n;
    }
    const float sin2_i = std::max(0.0f, 1.0f - cos_i * cos_i);
    const float sin2_t = sin2_i / (eta * eta);
    if (sin2_t >= 1.0f) return false;
    const float cos_t = std::sqrt(1.0f - sin2_t);
    *wt = -wi / eta + n * (cos_i / eta - cos_t);
    *etap = eta;
    return true;
}

}  // namespace vitrail::optics
