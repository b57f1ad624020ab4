#include "vitrail/render/integrators/camera_vertex.h"

#include <algorithm>
#include <cmath>

namespace vitrail::render::integrators {

CameraVertex::CameraVertex(const Kernels& kernels, const lights::LightSampler& lights, const PathState& ps,
                           const scene::SurfacePoint* sp, float t_hit, const ShadeOutput& out)
    : m_kernels(kernels),
      m_lights(lights),
      m_scene(kernels.scene()),
      m_ps(ps),
      m_sp(sp),
      m_t_hit(t_hit),
      m_out(out),
      m_w(ps.wavelengths(m_scene.settings.wavelengths)),
      m_beta(ps.throughput()) {
    if (!sp) return;
    // Beer-Lambert inside an absorbing dielectric: the segment ran t_hit metres inside it.
    if (ps.medium != kNoMedium) m_beta *= m_scene.materials[ps.medium].medium_transmittance(t_hit, m_w);
    m_mat = &m_scene.materials[sp->material];
    m_vertex = ps.depth + 1u;
    m_beyond_depth = m_vertex > static_cast<uint32_t>(m_scene.settings.max_depth);
    m_frame.emplace(*sp, ps.dir);
    m_u = {sample_stream(m_scene.settings.seed, ps.pixel, ps.sample, ps.branch), vertex_dim(m_vertex)};
}

void CameraVertex::push_shadow(const lights::LightSample& ls, const SampledSpectrum& contrib, float bsdf_pdf) const {
    PathState s = m_ps;
    // A light behind a diffusely transmitting sheet: the ray leaves from the far side.
    s.org = geometry::offset_ray_origin(m_sp->p, dot(ls.wi, m_frame->ng) > 0 ? m_frame->ng : -m_frame->ng);
    s.dir = ls.wi;
    s.t_lo = 0.0f;
    s.t_hi = ls.t_max;
    s.set_pane_cursor(s.t_lo);
    s.set_throughput(contrib);
    s.kind = static_cast<uint8_t>(RayKind::Shadow);
    s.set_light_sample_pdf(ls.pdf);
    s.bsdf_pdf = bsdf_pdf;
    s.prev_prim = m_sp->global_prim;
    s.depth = static_cast<uint8_t>(m_vertex);
    if (ls.sky()) s.flags |= kFlagSkyShadow;
    m_out.shadows.push_back(s);
}

void CameraVertex::next_event_estimation(bool mis) {
    const ShadingFrame& v = *m_frame;
    const scene::Material& mat = *m_mat;
    // Lights on the far side count only through a diffusely transmitting sheet (its f is tau/pi
    // there); other materials' transmission is delta or enters a medium, which NEE does not follow.
    const bool both_sides = mat.transmits_diffusely();
    m_lights.sample_all(m_sp->p, m_u, [&](lights::LightSample& ls) {
        if (!both_sides && dot(ls.wi, v.ng) <= 0) return;
        const Vec3f wl = v.frame.to_local(ls.wi);
        const SampledSpectrum f = mat.eval(v.wo, wl, m_w, m_sp->uv, v.front);
        if (f.is_black()) return;
        const SampledSpectrum Le = m_lights.evaluate(ls, m_w);
        if (Le.is_black()) return;
        const SampledSpectrum contrib = m_beta * f * Le * (std::fabs(wl.z) / ls.divisor);
        push_shadow(ls, contrib, mis ? mat.pdf(v.wo, wl, m_w, m_sp->uv, v.front) : 0.0f);
    });
}

void CameraVertex::deposit_ambient() {
    const auto& E = m_scene.settings.ambient_irradiance;
    if (!E) return;
    const SampledSpectrum f = m_mat->eval(m_frame->wo, {0.0f, 0.0f, 1.0f}, m_w, m_sp->uv, m_frame->front);
    if (!f.is_black()) deposit(m_beta * f * E->sample(m_w));
}

void CameraVertex::continue_path(bool roulette, bool delta_only) {
    const ShadingFrame& v = *m_frame;
    const scene::Material& mat = *m_mat;
    const scene::SurfacePoint& sp = *m_sp;
    const PathState& ps = m_ps;
    const optics::BsdfSample bs =
        mat.sample(v.wo, m_u(kDimBsdfLobe), {m_u(kDimBsdfU1), m_u(kDimBsdfU2)}, m_w, sp.uv, v.front);
    if (delta_only && !bs.is_specular()) return;
    Continuation cont;
    if (!render::continue_path(v, bs, m_beta, cont)) return;

    PathState n = ps;
    const bool pass_through = passes_straight_through(mat, bs);
    if (pass_through) {
        // A thin sheet passed straight through is not a scattering vertex for MIS: shadow rays
        // cross it too, so keep the last real vertex's pdf (times this lobe's probability), the
        // distance from it, and add the pdf with which portal sampling would pick this direction.
        n.bsdf_pdf = ps.bsdf_pdf * bs.pdf;
        n.seg_dist = ps.seg_dist + m_t_hit;
        if (m_lights.has_portals()) {
            const float cos_p = std::fabs(dot(ps.dir, sp.ng));
            if (cos_p > 0) n.set_portal_pdf(ps.portal_pdf() + m_lights.portal_pdf(n.seg_dist, cos_p));
        }
    } else {
        n.bsdf_pdf = bs.pdf;
        n.seg_dist = 0.0f;
        n.set_portal_pdf(0.0f);
        // A specular vertex keeps the camera chain (what the camera sees, Ray::from_camera).
        n.flags = static_cast<uint8_t>(ps.flags & ~(kFlagSpecular | kFlagCameraChain));
        if (bs.is_specular()) n.flags |= static_cast<uint8_t>(kFlagSpecular | (ps.flags & kFlagCameraChain));
        // Refraction through a dielectric: entering (front) puts the path inside its medium,
        // leaving takes it out. Next-event estimation never samples the transmitted side, so
        // an emitter found through a rough refraction counts fully (no MIS split with it).
        n.medium = medium_after(mat, v, cont, sp.material, ps.medium);
        if (cont.transmit && mat.transmission_changes_medium()) n.flags |= kFlagSpecular;
    }
    // A wavelength-dependent refraction keeps the hero wavelength only (f is 0 at the others;
    // the film then weights the hero by 1 / (pdf / N), Wilkie et al. 2014 §5).
    if (bs.flags & optics::kBsdfDispersive) n.flags |= kFlagSecondaryDropped;
    if (roulette && m_vertex >= static_cast<uint32_t>(m_scene.settings.rr_start_depth) &&
        !survives_roulette(cont.beta, std::min(1.0f, cont.beta.max_value()), m_u(kDimRoulette)))
        return;
    if (m_beyond_depth && !pass_through) return;
    start_segment(n, sp, v, cont, std::min<uint32_t>(m_vertex, 255));
    m_out.next.push_back(n);
    ++m_out.counters.continuation_rays;
}

}  // namespace vitrail::render::integrators
