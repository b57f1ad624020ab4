#pragma once
// The integrators' kernels over path-state records: generate camera paths, shade a camera
// path's hit (emission, next-event estimation, BSDF sampling), and advance a shadow ray. They
// read the scene, write the film, and append new records to queues; they keep no state of their
// own, so any scheduler (tiles, sub-domain queues, MPI ranks) can drive them and get the same
// image (docs/architecture.md).
//
// shade() runs one of the integrators, each in its own file over the light sampler
// (render/integrators/, render/lights/light_sampler.h): `path`, a unidirectional path tracer
// with next-event estimation of every light, multiple importance sampling and Russian
// roulette; `direct`, the paper's local illumination, with specular chains followed up to
// max_depth. Shadow rays are the same for both (cross_panes, shadow_arrive).
#include <cstdint>
#include <vector>

#include "vitrail/render/film.h"
#include "vitrail/render/lights/light_sampler.h"
#include "vitrail/render/path_state.h"
#include "vitrail/render/stats.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render {

struct KernelCounters {
    uint64_t camera_rays = 0;
    uint64_t continuation_rays = 0;
    uint64_t shadow_rays = 0;  // shadow segments traced (a ray crossing glass counts again)
    uint64_t deposits = 0;
    uint64_t invalid_samples = 0;  // non-finite contributions dropped
    uint64_t rays() const { return camera_rays + continuation_rays + shadow_rays; }
    KernelCounters& operator+=(const KernelCounters& o) {
        camera_rays += o.camera_rays;
        continuation_rays += o.continuation_rays;
        shadow_rays += o.shadow_rays;
        deposits += o.deposits;
        invalid_samples += o.invalid_samples;
        return *this;
    }
};

// Copies the kernel counters into a render's statistics (rays = camera + continuation + shadow).
inline void record_counters(const KernelCounters& k, RenderStats& stats) {
    stats.rays = k.rays();
    stats.camera_rays = k.camera_rays;
    stats.continuation_rays = k.continuation_rays;
    stats.shadow_rays = k.shadow_rays;
    stats.deposits = k.deposits;
    stats.invalid_samples = k.invalid_samples;
}

class Kernels {
public:
    Kernels(const scene::Scene& scene, Film& film);
    // direct = true: the `direct` integrator's kernels whatever scene.settings.integrator says
    // (photon mapping ray traces direct light and specular chains with them).
    Kernels(const scene::Scene& scene, Film& film, bool direct);

    const scene::Scene& scene() const { return m_scene; }
    Film& film() const { return m_film; }
    bool scene_has_pass_through() const { return m_pass_through; }
    // The direct kernels (the `direct` integrator, photon mapping's camera pass): at a surface
    // with a delta lobe beside its others, that lobe is followed too (render/integrators/
    // direct.cpp); photon mapping's final gathering then leaves it out (map_kernels.cpp).
    bool follows_mixed_delta_lobes() const { return m_direct; }

    PathState camera_path(uint32_t x, uint32_t y, uint32_t sample) const;
    // sp: the surface at the closest hit of ps.ray() at distance t_hit (nullptr for a miss).
    // The caller computes it from whatever geometry it holds (the whole scene, or one
    // sub-domain's sub-model), so the kernels never touch the acceleration structure.
    void shade(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, std::vector<PathState>& shadows,
               std::vector<PathState>& next, KernelCounters& c) const;
    // A shadow ray is one occlusion query (geometry::Accel::shadow) over [t_lo, t_hi]: any
    // surface that does not let shadow rays through blocks it; the thin panes it crosses come
    // back in (t, global id) order and are applied here in that order, from the ray's pane
    // cursor on (a pane closer to the last one than t_past counts once, as a closest-hit chain
    // would count it), so the product of transmittances and the portal pdf sum do not depend on
    // the BVH or on the sub-domains (docs/architecture.md, "Shadow rays"). surface_of(hit)
    // gives the SurfacePoint of a pane's hit. False when nothing is left to carry.
    template <class SurfaceOf>
    bool cross_panes(PathState& ps, const geometry::ShadowHits& h, SurfaceOf&& surface_of) const {
        for (int i = 0; i < h.count; ++i) {
            const geometry::PaneHit& p = h.panes[i];
            if (p.hit.t < ps.pane_cursor()) continue;
            if (!cross_pane(ps, surface_of(p.hit), p.hit.t)) return false;
        }
        return true;
    }
    // One pane at distance t_hit: its transmittance into the contribution, the pass-through
    // probability into the BSDF pdf, the portal pdf into a sky sample's pdf; the pane cursor
    // moved past it. False when nothing is left to carry.
    bool cross_pane(PathState& ps, const scene::SurfacePoint& sp, float t_hit) const;
    // Per material index: 1 for a pane (a material that passes shadow rays); Accel::shadow's table.
    const uint8_t* pane_materials() const { return m_pane_material.data(); }
    // For scenes without pass-through surfaces: the shadow ray is either blocked or arrives.
    void shadow_arrive(const PathState& ps, KernelCounters& c) const;

    const lights::LightSampler& lights() const { return m_lights; }
    // Adds L to the pixel of ps at its wavelengths (non-finite: counted in c and dropped).
    void deposit(const PathState& ps, const spectral::SampledSpectrum& L, KernelCounters& c) const;

private:
    const scene::Scene& m_scene;
    Film& m_film;
    bool m_direct;
    bool m_pass_through = false;
    uint32_t m_lambda_step = 1;  // the wavelength strata's order (camera_path)
    std::vector<uint8_t> m_pane_material;
    lights::LightSampler m_lights;
};

}  // namespace vitrail::render
