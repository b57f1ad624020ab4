#pragma once
// The lights of a scene as the integrators see them: next-event estimation (a direction toward
// each light strategy from a surface point, with what it carries and its pdf) and, for multiple
// importance sampling (Veach 1997, ch. 9), the pdf with which next-event estimation would have
// made a direction that BSDF sampling made instead (an emitter hit, or an escape to the sky or
// a sun's disk). The integrators only weight what it returns: adding a light kind touches this
// module, the scene loader and the photon emitter (render/photon/photon_tracer.h), not them.
//
// Strategies, in the order sample_all() offers them (docs/architecture.md, "Integrators and
// the light sampler"):
//  - every sun: a uniform direction in its disk (pdf 1/Ω; a delta sun has none, pdf 0);
//  - every point light and spot (scene::PointLight): the direction to it, I falloff / r²
//    (a delta light: pdf 0, no MIS, no random number);
//  - every parallel beam (scene::BeamLight): its direction back, E where the point is in the
//    beam (a delta light);
//  - one emissive triangle picked by power, an area-uniform point on it;
//  - the environment: one-sample MIS of its own importance sampling over the dome and, in a
//    scene with pass-through glass, of sampling through a window portal (each chosen with
//    probability kPortalChoice). The portal part of a direction's pdf is only known along the
//    ray, pane by pane (portal_pdf()): a sky shadow ray carries the dome part and adds the rest
//    as it crosses panes; a camera path adds it when it passes straight through a sheet.
#include <cstdint>

#include "vitrail/core/math.h"
#include "vitrail/render/path_state.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render::lights {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

// Random dimensions of the light strategies within a scattering vertex's block (the integrators
// use the others: render/integrators/surface_vertex.h).
enum LightDim : uint32_t {
    kDimAreaPick = 0,
    kDimAreaU1 = 1,
    kDimAreaU2 = 2,
    kDimEnvU1 = 3,
    kDimEnvU2 = 4,
    kDimEnvCell = 9,
    kDimEnvChoice = 10,
    kDimSunBase = 16  // two per sun
};

// The random numbers of one scattering vertex: u(d) for dimension d of its block.
struct VertexRandom {
    uint64_t stream = 0;
    uint32_t base = 0;
    float operator()(uint32_t d) const { return sample_1d(stream, base + d); }
};

// One next-event-estimation sample. Its contribution is beta f(wo, wi) |cos θ_i| Le / divisor
// with Le = LightSampler::evaluate(sample), called only for a sample the surface can use (a
// sky's radiance and pdf are not cheap); the shadow ray runs over [0, t_max).
struct LightSample {
    enum class Source : uint8_t { Sun, Area, Sky, Point, Beam };
    Vec3f wi;              // unit, toward the light
    float divisor = 1.0f;  // area light: its pdf; 1 when it cancels (sun) or is applied at arrival (sky)
    float pdf = 0.0f;      // solid-angle pdf of wi for MIS (0: a delta light, no MIS); sky: set by evaluate()
    float t_max = kInfinity;
    Source source = Source::Sun;
    uint32_t index = 0;  // sun, point light, beam: its index; area light: the emitter's material
    bool sky() const { return source == Source::Sky; }  // pdf is the dome part only: the shadow ray completes it
};

// The probability with which sky next-event estimation samples through a portal (in a scene
// with portals; the dome's share is the rest). Measured on the nave (docs/architecture.md,
// "Integrators and the light sampler"): 0.8 and 0.95 were no better.
inline constexpr float kPortalChoice = 0.5f;
inline constexpr float kDomeChoice = 1.0f - kPortalChoice;

class LightSampler {
public:
    explicit LightSampler(const scene::Scene& scene) : m_scene(scene) {}

    // Calls emit(LightSample&) for each strategy's sample from point p; the caller checks the
    // side of the surface and the BSDF, then calls evaluate().
    template <class Emit>
    void sample_all(Vec3f p, const VertexRandom& u, Emit&& emit) const {
        LightSample s;
        for (size_t i = 0; i < m_scene.suns.size(); ++i)
            if (sample_sun(i, u, s)) emit(s);
        for (size_t i = 0; i < m_scene.local_lights.points.size(); ++i)
            if (sample_point(i, p, s)) emit(s);
        for (size_t i = 0; i < m_scene.local_lights.beams.size(); ++i)
            if (sample_beam(i, p, s)) emit(s);
        if (sample_area(p, u, s)) emit(s);
        if (sample_sky(p, u, s)) emit(s);
    }
    bool sample_sun(size_t index, const VertexRandom& u, LightSample& out) const;
    bool sample_area(Vec3f p, const VertexRandom& u, LightSample& out) const;
    bool sample_sky(Vec3f p, const VertexRandom& u, LightSample& out) const;
    bool sample_point(size_t index, Vec3f p, LightSample& out) const;
    bool sample_beam(size_t index, Vec3f p, LightSample& out) const;
    // What a sample carries — a sun's irradiance E (E/Ω over a pdf 1/Ω), else radiance — and,
    // for the sky, its pdf (the dome part: the shadow ray adds the portals', Kernels::cross_pane).
    SampledSpectrum evaluate(LightSample& s, const SampledWavelengths& w) const;

    // What a ray escaping the scene along dir receives: the environment and the sun disks it
    // points into, each part times weight(pdf), pdf() giving what next-event estimation would
    // have sampled dir with (computed only if the weight asks; portal_pdf: the portal part
    // summed along the ray, PathState::portal_pdf()).
    // from_camera: a camera ray or its specular chain (a camera_only environment is seen by those
    // only, and counts fully: it is never sampled).
    template <class Weight>
    SampledSpectrum escaped(Vec3f dir, const SampledWavelengths& w, float portal_pdf, Weight&& weight,
                            bool from_camera = false) const {
        SampledSpectrum L(0.0f);
        const auto& env = m_scene.environment;
        if (env.present && !env.camera_only)
            L += env.eval(dir, w) * weight([&] { return sky_pdf(dir, portal_pdf); });
        else if (env.present && from_camera)
            L += env.eval(dir, w);
        for (const auto& sun : m_scene.suns) {
            if (!sun.in_disk(dir)) continue;
            L += sun.irradiance.sample(w) * (weight([&] { return 1.0f / sun.solid_angle; }) / sun.solid_angle);
        }
        return L;
    }
    // Solid-angle pdf of sky next-event estimation for direction dir, given the portal part.
    float sky_pdf(Vec3f dir, float portal_pdf) const {
        const float dome = m_scene.environment.pdf(dir);
        return m_scene.portals.empty() ? dome : kDomeChoice * dome + portal_pdf;
    }
    // The pdf portal sampling adds for a direction crossing a pane at distance dist from the
    // vertex, with |cos| cos_pane to the pane's normal: kPortalChoice dist² / (A_portals cos).
    float portal_pdf(float dist, float cos_pane) const {
        return static_cast<float>(double(kPortalChoice) * dist * dist / (m_scene.portals.total_area * cos_pane));
    }
    bool has_portals() const { return !m_scene.portals.empty(); }

    // An emitter hit at sp seen along -wo_world from distance dist: true when it emits toward
    // the viewer, with its radiance and the pdf with which area-light sampling picks that point
    // (0: the scene has no area-light sampling).
    bool emission(const scene::SurfacePoint& sp, Vec3f wo_world, float dist, const SampledWavelengths& w,
                  SampledSpectrum& Le, float& light_pdf) const;

private:
    const scene::Scene& m_scene;
};

}  // namespace vitrail::render::lights
