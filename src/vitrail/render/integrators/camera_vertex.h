#pragma once
// What the camera-path integrators (path.cpp, direct.cpp) are made of: one Kernels::shade call
// on a camera record, with the steps an integrator puts together — deposit what an escaped ray
// or an emitter hit brings (weighted as the integrator says), next-event estimation through
// the light sampler, and the BSDF-sampled continuation. An integrator is one function over
// these (docs/architecture.md, "Integrators and the light sampler").
#include <cstdint>
#include <optional>
#include <vector>

#include "vitrail/render/integrators/continue_path.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/lights/light_sampler.h"

namespace vitrail::render::integrators {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

// The random dimensions of a camera path: 0-2 for the camera sample, then a block of 64 per
// scattering vertex, in which the light sampler has its own (lights::LightDim).
// (Dimensions 0 and 1 are unused: the pixel position is a scrambled (0, 2)-sequence, Kernels::
// camera_path.)
inline constexpr uint32_t kDimLambda = 2;
constexpr uint32_t vertex_dim(uint32_t vertex) { return 3 + vertex * 64; }
enum VertexDim : uint32_t { kDimBsdfLobe = 5, kDimBsdfU1 = 6, kDimBsdfU2 = 7, kDimRoulette = 8 };

// Power heuristic (Veach 1997, eq. 9.13 with β = 2).
inline float power_heuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

// Where Kernels::shade writes.
struct ShadeOutput {
    std::vector<PathState>& shadows;
    std::vector<PathState>& next;
    KernelCounters& counters;
};

class CameraVertex {
public:
    // ps arrives at sp (nullptr: it escaped) after t_hit metres.
    CameraVertex(const Kernels& kernels, const lights::LightSampler& lights, const PathState& ps,
                 const scene::SurfacePoint* sp, float t_hit, const ShadeOutput& out);

    bool hit() const { return m_sp != nullptr; }
    const PathState& state() const { return m_ps; }
    // MIS and the direct integrator do not split what this ray finds (a specular bounce, or
    // the camera, before it; or a record of the direct integrator).
    bool counts_fully() const { return (m_ps.flags & (kFlagSpecular | kFlagNoMis)) != 0; }

    // An escaped ray: deposits the environment and sun disks along it, each part times
    // weight(pdf), pdf() the pdf of next-event estimation for that direction (0: none).
    template <class Weight>
    void deposit_escaped(Weight&& weight) {
        deposit(m_beta * m_lights.escaped(m_ps.dir, m_w, m_ps.portal_pdf(), weight, m_ps.from_camera()));
    }
    // A hit: deposits the emission of the surface toward the ray times weight(pdf), pdf() the
    // pdf of area-light sampling for that point (0: none).
    template <class Weight>
    void deposit_emission(Weight&& weight) {
        SampledSpectrum Le;
        float light_pdf = 0;
        if (m_lights.emission(*m_sp, -m_ps.dir, m_ps.seg_dist + m_t_hit, m_w, Le, light_pdf))
            deposit(m_beta * Le * weight([&] { return light_pdf; }));
    }
    // Whether the hit is a vertex the path scatters at (past max_depth a path may still pass
    // straight through a sheet, but nothing else).
    bool scatters() const { return !m_beyond_depth || m_mat->passes_shadow_rays(); }
    bool at_specular_surface() const { return m_mat->is_specular(); }
    // A surface with a delta lobe (scene::MaterialModel::has_delta_lobe) that this integrator
    // follows besides sampling the lights (Kernels::follows_mixed_delta_lobes: the direct kernels).
    bool follow_delta_lobe() const { return m_kernels.follows_mixed_delta_lobes() && m_mat->has_delta_lobe(); }
    // A shadow ray toward each light strategy's sample; with mis, it carries the BSDF pdf of
    // its direction for the weight at arrival (Kernels::shadow_arrive).
    void next_event_estimation(bool mis);
    // The direct integrator's ambient term, if the scene has one: E_a f_r(ω_o, n_s), the light
    // of an unshadowed source of irradiance E_a along the shading normal (docs/scene-format.md,
    // "Ambient term").
    void deposit_ambient();
    // The BSDF-sampled next segment (roulette: Russian roulette from rr_start_depth on;
    // delta_only: only when the sample is a delta lobe's, else the path ends here).
    void continue_path(bool roulette, bool delta_only = false);

private:
    void deposit(const SampledSpectrum& L) const { m_kernels.deposit(m_ps, L, m_out.counters); }
    void push_shadow(const lights::LightSample& ls, const SampledSpectrum& contrib, float bsdf_pdf) const;

    const Kernels& m_kernels;
    const lights::LightSampler& m_lights;
    const scene::Scene& m_scene;
    const PathState& m_ps;
    const scene::SurfacePoint* m_sp;
    float m_t_hit;
    ShadeOutput m_out;
    SampledWavelengths m_w;
    SampledSpectrum m_beta;
    // At a hit:
    const scene::Material* m_mat = nullptr;
    uint32_t m_vertex = 0;  // this vertex's index (depth + 1)
    bool m_beyond_depth = false;
    std::optional<ShadingFrame> m_frame;
    lights::VertexRandom m_u;
};

// The integrators: one Kernels::shade call each on a camera record.
void shade_path(CameraVertex& v);
void shade_direct(CameraVertex& v);

}  // namespace vitrail::render::integrators
