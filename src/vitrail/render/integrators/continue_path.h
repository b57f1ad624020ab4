#pragma once
// The steps every kernel that follows a path through a BSDF sample shares — camera paths
// (render/integrators/), photons (render/photon/photon_tracer.h) and final-gathering rays
// (render/photon/map_kernels.h) — written once, so that a fix to one reaches all.
#include <cstdint>

#include "vitrail/core/math.h"
#include "vitrail/geometry/ray.h"
#include "vitrail/optics/bsdf.h"
#include "vitrail/render/path_state.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render {

// The shading frame at a surface hit, on the side the ray arrives from (surfaces are two-sided).
struct ShadingFrame {
    bool front;    // the ray arrives on the side of the geometric normal
    Vec3f ng, ns;  // geometric and shading normals flipped to that side
    Frame frame;   // around ns
    Vec3f wo;      // toward the ray's origin, local

    ShadingFrame(const scene::SurfacePoint& sp, Vec3f ray_dir)
        : front(dot(-ray_dir, sp.ng) > 0),
          ng(front ? sp.ng : -sp.ng),
          ns(front ? sp.ns : -sp.ns),
          frame(ns),
          wo(frame.to_local(-ray_dir)) {}
};

// A path continued by a BSDF sample.
struct Continuation {
    Vec3f wi;                              // world direction
    bool transmit = false;                 // it leaves on the far side of the surface
    spectral::SampledSpectrum beta{0.0f};  // throughput (power, weight) after the vertex
};

// Continues throughput beta at a vertex by the BSDF sample bs: its world direction and
// beta f |cos θ_i| / pdf. False when the sample is invalid or leaves on the other side than its
// lobe says (shading normals can disagree with the geometry).
inline bool continue_path(const ShadingFrame& v, const optics::BsdfSample& bs, const spectral::SampledSpectrum& beta,
                          Continuation& out) {
    if (!bs.valid()) return false;
    out.wi = v.frame.to_world(bs.wi);
    out.transmit = bs.is_transmission();
    if ((dot(out.wi, v.ng) > 0) == out.transmit) return false;
    out.beta = beta * bs.f * (std::fabs(bs.wi.z) / bs.pdf);
    return true;
}

// A thin sheet passed straight through (specular transmission of a surface shadow rays cross):
// not a scattering vertex for MIS, and no change of medium.
inline bool passes_straight_through(const scene::Material& mat, const optics::BsdfSample& bs) {
    return bs.is_transmission() && mat.passes_shadow_rays() && bs.is_specular();
}

// The medium a path is in after leaving sp along c: a transmission through a dielectric's
// interface (Material::transmission_changes_medium) enters its medium from the front and
// leaves it from the back; reflections and thin sheets (clear panes, diffusely transmitting
// sheets) keep the medium the path was in. Camera paths, photons, gathering rays and the
// sensors' paths all follow this one rule.
inline uint16_t medium_after(const scene::Material& mat, const ShadingFrame& v, const Continuation& c,
                             uint32_t material, uint16_t medium) {
    if (!c.transmit || !mat.transmission_changes_medium()) return medium;
    return (v.front && mat.has_interior()) ? static_cast<uint16_t>(material) : kNoMedium;
}

// Makes n the segment that leaves sp along c.wi: origin offset to the side it leaves on, the
// whole ray, throughput c.beta, the primitive it left, `depth` vertices so far.
inline void start_segment(PathState& n, const scene::SurfacePoint& sp, const ShadingFrame& v, const Continuation& c,
                          uint32_t depth) {
    n.org = geometry::offset_ray_origin(sp.p, c.transmit ? -v.ng : v.ng);
    n.dir = c.wi;
    n.t_lo = 0.0f;
    n.t_hi = kInfinity;
    n.set_throughput(c.beta);
    n.prev_prim = sp.global_prim;
    n.depth = static_cast<uint8_t>(depth);
}

// Russian roulette: survive with probability q (beta /= q) for u < q.
inline bool survives_roulette(spectral::SampledSpectrum& beta, float q, float u) {
    if (!(q > 0) || u >= q) return false;
    beta /= q;
    return true;
}

// The interval's start moved just past a hit at t_hit, the origin kept (docs/ddm.md: a segment's
// origin never moves, so every sub-domain traces the same ray).
inline float t_past(float t_hit) { return t_hit * (1.0f + 0x1p-16f) + 1e-7f; }

}  // namespace vitrail::render
