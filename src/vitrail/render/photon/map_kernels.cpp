#include "vitrail/render/photon/map_kernels.h"

#include <cmath>

#include "vitrail/core/rng.h"
#include "vitrail/render/integrators/continue_path.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::render::photon {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

namespace {
constexpr Filter kFilter = Filter::Epanechnikov;
constexpr uint32_t kGatherBranch = 0x40000000u;
}  // namespace

int camera_group(uint32_t pixel, uint32_t sample) {
    return static_cast<int>((mix64(pixel) + sample) % kWavelengthGroups);
}

MapKernels::MapKernels(const scene::Scene& scene, const Kernels& kernels, Film& film, const MapSettings& settings)
    : m_scene(scene), m_kernels(kernels), m_film(film), m_set(settings) {}

PathState MapKernels::camera_path(uint32_t x, uint32_t y, uint32_t sample) const {
    PathState ps = m_kernels.camera_path(x, y, sample);
    ps.lambda_u = group_lambda_u(m_scene.settings.seed, m_set.pass, camera_group(ps.pixel, sample));
    ps.pass = m_set.pass;
    return ps;
}

bool MapKernels::reads_maps(const PathState& ps, const scene::Material& mat) const {
    return ps.kind == static_cast<uint8_t>(RayKind::Camera) && !mat.is_specular() &&
           ps.depth + 1 <= m_scene.settings.max_depth;
}

SampledSpectrum MapKernels::estimate(const PhotonMap& map, float radius, uint8_t mask, int group,
                                     const scene::SurfacePoint& sp, const scene::Material& mat, Vec3f wo_world,
                                     const SampledWavelengths& w, int max_vertex, MapCounters& c) const {
    SampledSpectrum L(0.0f);
    if (map.empty()) return L;
    const bool front = dot(wo_world, sp.ng) > 0;
    const Frame frame(front ? sp.ns : -sp.ns);
    const Vec3f wo = frame.to_local(wo_world);
    PhotonQuery q{sp.p, radius, m_set.knn, static_cast<uint8_t>(group), mask};
    float r2 = 0;
    thread_local std::vector<const Photon*> found;
    map.query(q, found, r2);
    ++c.lookups;
    const bool hero_only = w.secondary_terminated();
    for (const Photon* ph : found) {
        if (ph->vertex > max_vertex) continue;
        const Vec3f wi = frame.to_local(decode_direction(ph->wi_oct));
        const SampledSpectrum f = mat.eval(wo, wi, w, sp.uv, front);
        if (f.is_black()) continue;
        const float dx = ph->p[0] - sp.p.x, dy = ph->p[1] - sp.p.y, dz = ph->p[2] - sp.p.z;
        const float k = filter_weight(kFilter, dx * dx + dy * dy + dz * dz, r2);
        SampledSpectrum power;
        for (int j = 0; j < 4; ++j) power[j] = ph->power[j];
        // Camera path and photon both kept only the (shared) hero wavelength, each weighted
        // by 4 for the 3 it dropped: one factor 4 accounts for the shared choice.
        if (hero_only && (ph->flags & kPhotonHeroOnly)) power *= 0.25f;
        L += f * power * k;
    }
    return L;
}

void MapKernels::deposit(const PathState& ps, const SampledSpectrum& L, const SampledWavelengths& w,
                         MapCounters& c) const {
    if (!L.is_finite()) {
        ++c.invalid_samples;
        return;
    }
    if (L.is_black()) return;
    m_film.add(m_scene.camera.image_pixel(ps.pixel), ps.sample, L, w);
    ++c.deposits;
}

void MapKernels::at_vertex(const PathState& ps, const scene::SurfacePoint& sp, const MapSet& maps,
                           std::vector<PathState>& gather, MapCounters& c) const {
    const scene::Material& mat = m_scene.materials[sp.material];
    const SampledWavelengths w = ps.wavelengths(m_scene.settings.wavelengths);
    const int group = camera_group(ps.pixel, ps.sample);
    const Vec3f wo_world = -ps.dir;
    // The camera vertex c = depth + 1 and the photon's vertex m are the same scattering vertex:
    // the whole path has c + m - 1 of them, at most max_depth as in the path tracer. Behind a
    // slab (c = 3) photons of up to max_depth vertices made sppm 5 % brighter than path.
    const int max_vertex = m_scene.settings.max_depth - static_cast<int>(ps.depth);
    SampledSpectrum L(0.0f);
    if (m_set.caustic && maps.caustic)
        L += estimate(*maps.caustic, m_set.caustic_radius, kPhotonCaustic, group, sp, mat, wo_world, w, max_vertex, c);
    if (maps.global && m_set.fg_rays <= 0)
        L += estimate(*maps.global, m_set.global_radius, m_set.global_mask, group, sp, mat, wo_world, w, max_vertex, c);
    deposit(ps, L * ps.throughput(), w, c);
    if (!maps.global || m_set.fg_rays <= 0) return;

    // Final gathering (Jensen 2001, §9.3.4): cosine-distributed rays from the camera vertex.
    const ShadingFrame v(sp, ps.dir);
    const SampledSpectrum beta = ps.throughput() / static_cast<float>(m_set.fg_rays);
    for (int j = 0; j < m_set.fg_rays; ++j) {
        const uint32_t branch = kGatherBranch | (uint32_t(ps.depth) << 16) | uint32_t(j);
        const uint64_t stream = sample_stream(m_scene.settings.seed, ps.pixel, ps.sample, branch);
        auto u = [&](uint32_t d) { return sample_1d(stream, d); };
        const optics::BsdfSample bs = mat.sample(v.wo, u(0), {u(1), u(2)}, w, sp.uv, v.front);
        // A delta lobe is the camera path's own continuation (render/integrators/direct.cpp): a
        // gathering ray leaves it out (the estimate of the other lobes stays unbiased: their
        // samples keep their f / pdf).
        if (bs.is_specular() && m_kernels.follows_mixed_delta_lobes()) continue;
        Continuation cont;
        if (!continue_path(v, bs, beta, cont)) continue;
        PathState g = ps;
        start_segment(g, sp, v, cont, 0);  // depth: specular bounces of the gathering ray
        g.kind = static_cast<uint8_t>(RayKind::Gather);
        g.branch = branch;
        g.medium = kNoMedium;
        gather.push_back(g);
    }
}

void MapKernels::step(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, const MapSet& maps,
                      std::vector<PathState>& shadows, std::vector<PathState>& next, KernelCounters& kc,
                      MapCounters& c) const {
    if (ps.kind == static_cast<uint8_t>(RayKind::Gather)) {
        gather_step(ps, sp, t_hit, maps, next, c);
        return;
    }
    if (sp && reads_maps(ps, m_scene.materials[sp->material])) at_vertex(ps, *sp, maps, next, c);
    m_kernels.shade(ps, sp, t_hit, shadows, next, kc);
}

void MapKernels::gather_step(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, const MapSet& maps,
                             std::vector<PathState>& next, MapCounters& c) const {
    ++c.gather_rays;
    if (!sp) return;  // sky and sun seen by a gather ray: direct light (next-event estimation)
    if (sp->global_prim == ps.prev_prim) {
        PathState again = ps;
        again.t_lo = t_past(t_hit);
        next.push_back(again);
        return;
    }
    const SampledWavelengths w = ps.wavelengths(m_scene.settings.wavelengths);
    SampledSpectrum weight = ps.throughput();
    if (ps.medium != kNoMedium) weight *= m_scene.materials[ps.medium].medium_transmittance(t_hit, w);
    const scene::Material& my = m_scene.materials[sp->material];
    if (!my.is_specular()) {
        if (!maps.global) return;
        // Path length (docs/photon-mapping.md, "Agreement"): the camera vertex c = camera depth
        // + 1 (kept in the branch), then ps.depth specular vertices of this ray, then this hit;
        // with a photon's m-th vertex here the path has c + depth + m scattering vertices.
        const int camera_depth = static_cast<int>((ps.branch >> 16) & 0x3fffu);
        const int max_vertex = m_scene.settings.max_depth - camera_depth - 1 - static_cast<int>(ps.depth);
        if (max_vertex < 1) return;
        deposit(ps,
                weight * estimate(*maps.global, m_set.global_radius, m_set.global_mask,
                                  camera_group(ps.pixel, ps.sample), *sp, my, -ps.dir, w, max_vertex, c),
                w, c);
        return;
    }
    const int d = ps.depth;
    if (d + 1 > m_scene.settings.max_depth) return;
    const uint64_t stream = sample_stream(m_scene.settings.seed, ps.pixel, ps.sample, ps.branch);
    auto u = [&](uint32_t k) { return sample_1d(stream, k); };
    const ShadingFrame v(*sp, ps.dir);
    const optics::BsdfSample bs = my.sample(v.wo, u(3 + 3 * d), {u(4 + 3 * d), u(5 + 3 * d)}, w, sp->uv, v.front);
    Continuation cont;
    if (!continue_path(v, bs, weight, cont)) return;
    PathState n = ps;
    n.medium = medium_after(my, v, cont, sp->material, ps.medium);
    start_segment(n, *sp, v, cont, d + 1);
    next.push_back(n);
}

}  // namespace vitrail::render::photon
