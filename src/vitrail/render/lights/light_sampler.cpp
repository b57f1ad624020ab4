#include "vitrail/render/lights/light_sampler.h"

#include <cmath>

namespace vitrail::render::lights {

bool LightSampler::sample_sun(size_t index, const VertexRandom& u, LightSample& out) const {
    const auto& sun = m_scene.suns[index];
    const uint32_t d = kDimSunBase + 2 * static_cast<uint32_t>(index);
    out.wi = sun.sample_direction(u(d), u(d + 1));
    // L / pdf = (E / Ω) / (1 / Ω) = E: exact for a delta sun, unbiased for the disk.
    out.divisor = 1.0f;
    out.pdf = sun.is_delta() ? 0.0f : 1.0f / sun.solid_angle;
    out.t_max = kInfinity;
    out.source = LightSample::Source::Sun;
    out.index = static_cast<uint32_t>(index);
    return true;
}

bool LightSampler::sample_area(Vec3f p, const VertexRandom& u, LightSample& out) const {
    const auto& al = m_scene.area_lights;
    if (al.empty()) return false;
    const size_t li = al.pick(u(kDimAreaPick));
    const auto& tri = al.triangles[li];
    Vec3f nl;
    const Vec3f q = m_scene.sample_triangle(tri.mesh, tri.prim, u(kDimAreaU1), u(kDimAreaU2), &nl);
    const Vec3f d = q - p;
    const float dist2 = dot(d, d), dist = std::sqrt(dist2);
    const Vec3f wi = d / dist;
    const uint32_t material = m_scene.meshes[tri.mesh].material[tri.prim];
    float cos_l = -dot(nl, wi);
    if (m_scene.materials[material].two_sided_emission) cos_l = std::fabs(cos_l);
    if (!(cos_l > 0 && dist > 0)) return false;
    out.wi = wi;
    // Area measure to solid angle: pick / A · dist² / cos θ_l.
    out.pdf = al.pick_pdf[li] / tri.area * dist2 / cos_l;
    out.divisor = out.pdf;
    out.t_max = dist * (1.0f - 1e-4f);
    out.source = LightSample::Source::Area;
    out.index = material;
    return true;
}

bool LightSampler::sample_sky(Vec3f p, const VertexRandom& u, LightSample& out) const {
    const auto& env = m_scene.environment;
    if (!env.present || env.camera_only) return false;
    // One-sample MIS of the dome's own importance sampling and, when the scene has glass, of
    // sampling through a window portal (the sky of an interior arrives only through its
    // windows, but a bright circumsolar sky favours the dome's distribution: the mixture is
    // never much worse than the better of the two).
    const auto& pt = m_scene.portals;
    if (!pt.empty() && u(kDimEnvChoice) < kPortalChoice) {
        const auto& tri = pt.triangles[pt.pick.sample(u(kDimEnvCell))];
        Vec3f np;
        const Vec3f q = m_scene.sample_triangle(tri.mesh, tri.prim, u(kDimEnvU1), u(kDimEnvU2), &np);
        const Vec3f d = q - p;
        const float dist2 = dot(d, d);
        if (!(dist2 > 0)) return false;
        out.wi = d / std::sqrt(dist2);
    } else {
        float pdf = 0;
        out.wi = env.sample(u(kDimEnvCell), u(kDimEnvU1), u(kDimEnvU2), &pdf);
        if (!(pdf > 0)) return false;
    }
    out.pdf = 0.0f;  // evaluate()
    out.divisor = 1.0f;
    out.t_max = kInfinity;
    out.source = LightSample::Source::Sky;
    out.index = 0;
    return true;
}

bool LightSampler::sample_point(size_t index, Vec3f p, LightSample& out) const {
    const auto& pl = m_scene.local_lights.points[index];
    const Vec3f d = pl.position - p;
    const float dist2 = dot(d, d), dist = std::sqrt(dist2);
    if (!(dist > 0)) return false;
    out.wi = d / dist;
    const float falloff = pl.falloff(-out.wi);
    if (!(falloff > 0)) return false;
    // E = I falloff cos θ / r² (the cosine is the vertex's): Le = I over a divisor r² / falloff.
    out.divisor = dist2 / falloff;
    out.pdf = 0.0f;
    out.t_max = dist * (1.0f - 1e-4f);
    out.source = LightSample::Source::Point;
    out.index = static_cast<uint32_t>(index);
    return true;
}

bool LightSampler::sample_beam(size_t index, Vec3f p, LightSample& out) const {
    const auto& b = m_scene.local_lights.beams[index];
    float dist = 0;
    if (!b.reaches(p, &dist)) return false;
    out.wi = -b.direction;
    out.divisor = 1.0f;
    out.pdf = 0.0f;
    out.t_max = dist;
    out.source = LightSample::Source::Beam;
    out.index = static_cast<uint32_t>(index);
    return true;
}

SampledSpectrum LightSampler::evaluate(LightSample& s, const SampledWavelengths& w) const {
    switch (s.source) {
        case LightSample::Source::Sun: return m_scene.suns[s.index].irradiance.sample(w);
        case LightSample::Source::Area: return m_scene.materials[s.index].emission.sample(w);
        case LightSample::Source::Point: return m_scene.local_lights.points[s.index].intensity.sample(w);
        case LightSample::Source::Beam: return m_scene.local_lights.beams[s.index].irradiance.sample(w);
        case LightSample::Source::Sky:
            // The dome part of the pdf; the portal part is added by the shadow ray at each pane
            // it crosses (Kernels::cross_pane), and the contribution divided by the sum at arrival.
            s.pdf = m_scene.environment.pdf(s.wi) * (m_scene.portals.empty() ? 1.0f : kDomeChoice);
            return m_scene.environment.eval(s.wi, w);
    }
    return SampledSpectrum(0.0f);
}

bool LightSampler::emission(const scene::SurfacePoint& sp, Vec3f wo_world, float dist, const SampledWavelengths& w,
                            SampledSpectrum& Le, float& light_pdf) const {
    const scene::Material& mat = m_scene.materials[sp.material];
    const bool front = dot(wo_world, sp.ng) > 0;
    if (!mat.emissive || !(front || mat.two_sided_emission)) return false;
    Le = mat.emission.sample(w);
    light_pdf = 0.0f;  // camera_only: not a light, only camera paths see it, fully
    if (!m_scene.area_lights.empty() && mat.visibility != geometry::Visibility::CameraOnly) {
        const float cos_l = std::fabs(dot(wo_world, sp.ng));
        const float pick = m_scene.area_lights.pick_pdf_of(sp.area, mat.emission.max_value());
        light_pdf = pick / sp.area * dist * dist / std::max(cos_l, 1e-8f);
    }
    return true;
}

}  // namespace vitrail::render::lights
