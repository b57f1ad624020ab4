#include "vitrail/render/kernels.h"

#include <cmath>

namespace vitrail::render {

using geometry::offset_ray_origin;
using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

namespace {

// Random dimensions: 0-2 for the camera sample, then a block of 64 per scattering vertex.
constexpr uint32_t kDimPixelX = 0, kDimPixelY = 1, kDimLambda = 2;
constexpr uint32_t vertex_dim(uint32_t vertex) { return 3 + vertex * 64; }
enum VertexDim : uint32_t {
    kDimAreaPick = 0, kDimAreaU1, kDimAreaU2, kDimEnvU1, kDimEnvU2, kDimBsdfLobe, kDimBsdfU1, kDimBsdfU2,
    kDimRoulette, kDimEnvCell, kDimEnvChoice, kDimSunBase = 16  // two per sun
};

float power_heuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

SampledSpectrum to_spectrum(const float* beta) {
    SampledSpectrum s;
    for (int i = 0; i < 4; ++i) s[i] = beta[i];
    return s;
}

}  // namespace

Kernels::Kernels(const scene::Scene& scene, Film& film)
    : Kernels(scene, film, scene.settings.integrator == scene::IntegratorKind::Direct) {}

Kernels::Kernels(const scene::Scene& scene, Film& film, bool direct) : m_scene(scene), m_film(film), m_direct(direct) {
    for (const auto& m : scene.materials) m_pass_through |= m.passes_shadow_rays();
}

PathState Kernels::camera_path(uint32_t x, uint32_t y, uint32_t sample) const {
    const auto& cam = m_scene.camera;
    const uint32_t pixel = y * static_cast<uint32_t>(cam.width) + x;
    const uint64_t stream = sample_stream(m_scene.settings.seed, pixel, sample, 0);
    PathState ps{};
    ps.org = cam.eye;
    ps.dir = cam.direction(x + sample_1d(stream, kDimPixelX), y + sample_1d(stream, kDimPixelY));
    ps.t_lo = 0.0f;
    ps.t_hi = kInfinity;
    for (float& b : ps.beta) b = 1.0f;
    ps.pixel = pixel;
    ps.sample = sample;
    ps.branch = 0;
    ps.prev_prim = geometry::kInvalidId;
    // Hero wavelengths stratified over the pixel's samples: sample i takes the i-th slice of
    // [0,1), jittered (far less colour noise than independent draws, same expectation).
    const float spp = static_cast<float>(std::max(1, m_scene.settings.spp));
    ps.lambda_u = std::min((static_cast<float>(sample) + sample_1d(stream, kDimLambda)) / spp, 0x1.fffffep-1f);
    ps.bsdf_pdf = 0.0f;
    ps.light_pdf = 0.0f;
    ps.kind = static_cast<uint8_t>(RayKind::Camera);
    ps.medium = kNoMedium;
    ps.seg_dist = 0.0f;
    ps.flags = kFlagSpecular | (m_direct ? kFlagNoMis : 0);
    ps.depth = 0;
    return ps;
}

void Kernels::deposit(const PathState& ps, const SampledSpectrum& L, KernelCounters& c) const {
    if (!L.is_finite()) {
        ++c.invalid_samples;
        return;
    }
    if (L.is_black()) return;
    m_film.add(ps.pixel, L, ps.wavelengths(m_scene.settings.wavelengths));
    ++c.deposits;
}

void Kernels::shade(const PathState& ps, const scene::SurfacePoint* hit_sp, float t_hit,
                    std::vector<PathState>& shadows, std::vector<PathState>& next, KernelCounters& c) const {
    const auto& settings = m_scene.settings;
    const SampledWavelengths w = ps.wavelengths(settings.wavelengths);
    SampledSpectrum beta = to_spectrum(ps.beta);
    // Beer-Lambert inside an absorbing dielectric: the segment ran t_hit metres inside it.
    if (hit_sp && ps.medium != kNoMedium) beta *= m_scene.materials[ps.medium].medium_transmittance(t_hit, w);
    const bool count_fully = (ps.flags & (kFlagSpecular | kFlagNoMis)) != 0;

    if (!hit_sp) {
        // Escaped: the environment and the sun disks.
        SampledSpectrum L(0.0f);
        if (m_scene.environment.present) {
            float wgt = 1.0f;
            if (!count_fully) {
                // With portals, next-event estimation reaches the sky only through them: a
                // direction that crossed none is found by BSDF sampling alone (weight 1).
                // Light sampling of the sky: one-sample MIS of the dome's own distribution and, in
                // a scene with glass, the window portals (each chosen with probability 1/2); the
                // portal part was summed along the way, over the panes this path crossed.
                const float dome = m_scene.environment.pdf(ps.dir);
                const float light_pdf = m_scene.portals.empty() ? dome : 0.5f * dome + ps.light_pdf;
                wgt = light_pdf > 0 ? power_heuristic(ps.bsdf_pdf, light_pdf) : 1.0f;
            }
            L += m_scene.environment.eval(ps.dir, w) * wgt;
        }
        for (const auto& sun : m_scene.suns) {
            if (!sun.in_disk(ps.dir)) continue;
            const float wgt = count_fully ? 1.0f : power_heuristic(ps.bsdf_pdf, 1.0f / sun.solid_angle);
            L += sun.irradiance.sample(w) * (wgt / sun.solid_angle);
        }
        deposit(ps, beta * L, c);
        return;
    }

    const scene::SurfacePoint& sp = *hit_sp;
    const scene::Material& mat = m_scene.materials[sp.material];
    const Vec3f wo_world = -ps.dir;
    const bool front = dot(wo_world, sp.ng) > 0;

    if (mat.emissive && (front || mat.two_sided_emission)) {
        float wgt = 1.0f;
        if (!count_fully && m_scene.area_lights.cdf.size() > 0) {
            const float cos_l = std::fabs(dot(wo_world, sp.ng));
            const float pick = m_scene.area_lights.pick_pdf_of(sp.area, mat.emission.max_value());
            const float dist = ps.seg_dist + t_hit;
            const float light_pdf = pick / sp.area * dist * dist / std::max(cos_l, 1e-8f);
            wgt = power_heuristic(ps.bsdf_pdf, light_pdf);
        }
        deposit(ps, beta * mat.emission.sample(w) * wgt, c);
    }

    const uint32_t vertex = ps.depth + 1u;
    // A thin sheet passed straight through is not a scattering vertex: past max_depth a path
    // may still cross it (to reach the sky its last vertex's next-event estimation was
    // MIS-weighted against), but nothing else.
    const bool beyond_depth = vertex > static_cast<uint32_t>(settings.max_depth);
    if (beyond_depth && !mat.passes_shadow_rays()) return;

    // Shading frame on the side the ray arrives from (surfaces are two-sided).
    const Vec3f ng = front ? sp.ng : -sp.ng;
    const Vec3f ns = front ? sp.ns : -sp.ns;
    const Frame frame(ns);
    const Vec3f wo = frame.to_local(wo_world);
    const uint64_t stream = sample_stream(settings.seed, ps.pixel, ps.sample, ps.branch);
    const uint32_t base = vertex_dim(vertex);
    auto u = [&](uint32_t d) { return sample_1d(stream, base + d); };
    const Vec3f origin_out = offset_ray_origin(sp.p, ng);

    auto push_shadow = [&](Vec3f wi, const SampledSpectrum& contrib, float light_pdf, float bsdf_pdf, float t_hi) {
        PathState s = ps;
        s.org = origin_out;
        s.dir = wi;
        s.t_lo = 0.0f;
        s.t_hi = t_hi;
        s.set_throughput(contrib);
        s.kind = static_cast<uint8_t>(RayKind::Shadow);
        s.light_pdf = light_pdf;
        s.bsdf_pdf = m_direct ? 0.0f : bsdf_pdf;
        s.prev_prim = sp.global_prim;
        s.depth = static_cast<uint8_t>(vertex);
        shadows.push_back(s);
    };

    if (!mat.is_specular()) {
        // Next-event estimation: every sun (the sum over the N directional sources) ...
        for (size_t si = 0; si < m_scene.suns.size(); ++si) {
            const auto& sun = m_scene.suns[si];
            const Vec3f wi = sun.sample_direction(u(kDimSunBase + 2 * si), u(kDimSunBase + 2 * si + 1));
            if (dot(wi, ng) <= 0) continue;
            const Vec3f wl = frame.to_local(wi);
            const SampledSpectrum f = mat.eval(wo, wl, w, sp.uv, front);
            if (f.is_black()) continue;
            // L / pdf = (E / Ω) / (1 / Ω) = E: exact for a delta sun, unbiased for the disk.
            const SampledSpectrum contrib = beta * f * sun.irradiance.sample(w) * std::fabs(wl.z);
            push_shadow(wi, contrib, sun.is_delta() ? 0.0f : 1.0f / sun.solid_angle, mat.pdf(wo, wl, w, sp.uv, front), kInfinity);
        }
        // ... one emissive triangle, picked by power ...
        const auto& al = m_scene.area_lights;
        if (!al.empty()) {
            const size_t li = al.pick(u(kDimAreaPick));
            const auto& tri = al.triangles[li];
            Vec3f nl;
            const Vec3f q = m_scene.sample_triangle(tri.mesh, tri.prim, u(kDimAreaU1), u(kDimAreaU2), &nl);
            const Vec3f d = q - sp.p;
            const float dist2 = dot(d, d), dist = std::sqrt(dist2);
            const Vec3f wi = d / dist;
            const auto& lmat = m_scene.materials[m_scene.meshes[tri.mesh].material[tri.prim]];
            float cos_l = -dot(nl, wi);
            if (lmat.two_sided_emission) cos_l = std::fabs(cos_l);
            if (cos_l > 0 && dist > 0 && dot(wi, ng) > 0) {
                const Vec3f wl = frame.to_local(wi);
                const SampledSpectrum f = mat.eval(wo, wl, w, sp.uv, front);
                if (!f.is_black()) {
                    const float light_pdf = al.pick_pdf[li] / tri.area * dist2 / cos_l;
                    const SampledSpectrum contrib = beta * f * lmat.emission.sample(w) * (std::fabs(wl.z) / light_pdf);
                    push_shadow(wi, contrib, light_pdf, mat.pdf(wo, wl, w, sp.uv, front), dist * (1.0f - 1e-4f));
                }
            }
        }
        // ... and the environment: one-sample MIS of its own importance sampling over the dome
        // and, when the scene has glass, of sampling through a window portal (the sky of an
        // interior arrives only through its windows, but a bright circumsolar sky favours the
        // dome's distribution: the mixture is never much worse than the better of the two).
        if (m_scene.environment.present) {
            const auto& pt = m_scene.portals;
            const bool use_portal = !pt.empty() && u(kDimEnvChoice) < 0.5f;
            Vec3f wi;
            float portal_pdf = 0;  // of this direction, when sampled through a portal
            bool ok = false;
            if (use_portal) {
                const auto& tri = pt.triangles[pt.pick.sample(u(kDimEnvCell))];
                Vec3f np;
                const Vec3f q = m_scene.sample_triangle(tri.mesh, tri.prim, u(kDimEnvU1), u(kDimEnvU2), &np);
                const Vec3f d = q - sp.p;
                const float dist2 = dot(d, d);
                ok = dist2 > 0;
                if (ok) wi = d / std::sqrt(dist2);
            } else {
                float pdf = 0;
                wi = m_scene.environment.sample(u(kDimEnvCell), u(kDimEnvU1), u(kDimEnvU2), &pdf);
                ok = pdf > 0;
            }
            (void)portal_pdf;
            if (ok && dot(wi, ng) > 0) {
                const Vec3f wl = frame.to_local(wi);
                const SampledSpectrum f = mat.eval(wo, wl, w, sp.uv, front);
                const SampledSpectrum Le = m_scene.environment.eval(wi, w);
                if (!f.is_black() && !Le.is_black()) {
                    // The portal part of the pdf is added by shadow_step at each pane crossed.
                    const float dome = m_scene.environment.pdf(wi) * (pt.empty() ? 1.0f : 0.5f);
                    push_shadow(wi, beta * f * Le * std::fabs(wl.z), dome, mat.pdf(wo, wl, w, sp.uv, front), kInfinity);
                    shadows.back().flags |= kFlagSkyShadow;
                }
            }
        }
        if (m_direct) return;  // local illumination: no indirect light
    }

    const optics::BsdfSample bs = mat.sample(wo, u(kDimBsdfLobe), {u(kDimBsdfU1), u(kDimBsdfU2)}, w, sp.uv, front);
    if (!bs.valid()) return;
    const Vec3f wi = frame.to_world(bs.wi);
    // The sampled direction must leave on the side its lobe says (shading normals can disagree).
    const bool transmit = bs.is_transmission();
    if ((dot(wi, ng) > 0) == transmit) return;
    SampledSpectrum nbeta = beta * bs.f * (std::fabs(bs.wi.z) / bs.pdf);

    PathState n = ps;
    const bool pass_through = transmit && mat.passes_shadow_rays() && bs.is_specular();
    if (pass_through) {
        // A thin sheet passed straight through is not a scattering vertex for MIS: shadow rays
        // cross it too, so keep the last real vertex's pdf (times this lobe's probability), the
        // distance from it, and add the pdf with which portal sampling would pick this direction.
        n.bsdf_pdf = ps.bsdf_pdf * bs.pdf;
        n.seg_dist = ps.seg_dist + t_hit;
        if (!m_scene.portals.empty()) {
            const float cos_p = std::fabs(dot(ps.dir, sp.ng));
            if (cos_p > 0)
                n.light_pdf = ps.light_pdf + static_cast<float>(0.5 * n.seg_dist * n.seg_dist / (m_scene.portals.total_area * cos_p));
        }
    } else {
        n.bsdf_pdf = bs.pdf;
        n.seg_dist = 0.0f;
        n.light_pdf = 0.0f;
        n.flags = static_cast<uint8_t>((ps.flags & ~kFlagSpecular) | (bs.is_specular() ? kFlagSpecular : 0));
        // Refraction through a dielectric: entering (front) puts the path inside its medium,
        // leaving takes it out. Next-event estimation never samples the transmitted side, so
        // an emitter found through a rough refraction counts fully (no MIS split with it).
        if (transmit && mat.transmission_changes_medium()) {
            n.medium = (front && mat.has_interior()) ? static_cast<uint16_t>(sp.material) : kNoMedium;
            n.flags |= kFlagSpecular;
        }
    }
    // A wavelength-dependent refraction keeps the hero wavelength only (f is 0 at the others;
    // the film then weights the hero by 1 / (pdf / N), Wilkie et al. 2014 §5).
    if (bs.flags & optics::kBsdfDispersive) n.flags |= kFlagSecondaryDropped;
    if (vertex >= static_cast<uint32_t>(settings.rr_start_depth) && !m_direct) {
        const float p = std::min(1.0f, nbeta.max_value());
        if (!(p > 0) || u(kDimRoulette) >= p) return;
        nbeta /= p;
    }
    if (beyond_depth && !pass_through) return;
    n.org = offset_ray_origin(sp.p, transmit ? -ng : ng);
    n.dir = wi;
    n.t_lo = 0.0f;
    n.t_hi = kInfinity;
    n.set_throughput(nbeta);
    n.prev_prim = sp.global_prim;
    n.depth = static_cast<uint8_t>(std::min<uint32_t>(vertex, 255));
    next.push_back(n);
    ++c.continuation_rays;
}

void Kernels::shadow_arrive(const PathState& ps, KernelCounters& c) const {
    if (ps.flags & kFlagSkyShadow) {
        if (!(ps.light_pdf > 0)) return;
        const float wgt = ps.bsdf_pdf > 0 ? power_heuristic(ps.light_pdf, ps.bsdf_pdf) : 1.0f;
        deposit(ps, to_spectrum(ps.beta) * (wgt / ps.light_pdf), c);
        return;
    }
    const float wgt = (ps.light_pdf > 0 && ps.bsdf_pdf > 0) ? power_heuristic(ps.light_pdf, ps.bsdf_pdf) : 1.0f;
    deposit(ps, to_spectrum(ps.beta) * wgt, c);
}

void Kernels::shadow_step(PathState ps, const scene::SurfacePoint* hit_sp, float t_hit,
                          std::vector<PathState>& again, KernelCounters& c) const {
    if (!hit_sp) {
        shadow_arrive(ps, c);
        return;
    }
    const scene::SurfacePoint& sp = *hit_sp;
    const scene::Material& mat = m_scene.materials[sp.material];
    if (!mat.passes_shadow_rays()) return;  // blocked
    const SampledWavelengths w = ps.wavelengths(m_scene.settings.wavelengths);
    const float cos_t = std::fabs(dot(ps.dir, sp.ng));
    SampledSpectrum beta = to_spectrum(ps.beta) * mat.shadow_transmittance(cos_t, w, sp.uv);
    if (beta.is_black()) return;
    ps.set_throughput(beta);
    // The BSDF strategy would have had to choose transmission here too.
    ps.bsdf_pdf *= mat.pass_through_probability(cos_t, w, sp.uv);
    // Toward the sky through a pane: portal sampling could have chosen this direction here.
    if ((ps.flags & kFlagSkyShadow) && cos_t > 0 && !m_scene.portals.empty())
        ps.light_pdf += static_cast<float>(0.5 * t_hit * t_hit / (m_scene.portals.total_area * cos_t));
    // The origin stays; only the interval moves past the sheet (ddm.md §4.1).
    ps.t_lo = t_hit * (1.0f + 0x1p-16f) + 1e-7f;
    ps.prev_prim = sp.global_prim;
    if (ps.t_lo >= ps.t_hi) {
        shadow_arrive(ps, c);
        return;
    }
    again.push_back(ps);
}

}  // namespace vitrail::render
