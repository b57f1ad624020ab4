#include "vitrail/render/kernels.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "vitrail/render/integrators/camera_vertex.h"

namespace vitrail::render {

namespace {
// Keys the pixel-position scrambles apart from the paths' random streams (sample_stream).
constexpr uint64_t kPixelScrambleSalt = 0x5069786c53637231ull;
// The step a coprime to n closest to n / golden ratio: i -> (i a) mod n visits every residue
// once, and its first k values are spread like the golden-ratio (Kronecker) sequence k / phi.
uint32_t golden_step(uint32_t n) {
    const auto target = static_cast<uint32_t>(std::lround(n * 0.6180339887498949));
    for (uint32_t d = 0; d < n; ++d) {
        if (target > d && std::gcd(target - d, n) == 1) return target - d;
        if (target + d < n && std::gcd(target + d, n) == 1) return target + d;
    }
    return 1;
}
}  // namespace

Kernels::Kernels(const scene::Scene& scene, Film& film)
    : Kernels(scene, film, scene.settings.integrator == scene::IntegratorKind::Direct) {}

Kernels::Kernels(const scene::Scene& scene, Film& film, bool direct)
    : m_scene(scene), m_film(film), m_direct(direct), m_lights(scene) {
    for (const auto& m : scene.materials) {
        m_pass_through |= m.passes_shadow_rays();
        m_pane_material.push_back(m.passes_shadow_rays() ? 1 : 0);
    }
    if (m_pane_material.empty()) m_pane_material.push_back(0);
    m_lambda_step = golden_step(static_cast<uint32_t>(std::max(1, scene.settings.spp)));
}

PathState Kernels::camera_path(uint32_t x, uint32_t y, uint32_t sample) const {
    using namespace integrators;
    const auto& cam = m_scene.camera;
    // The pixel's index in the full frame (a crop keeps the full render's random streams; the
    // film is addressed through Camera::image_pixel).
    const uint32_t pixel = cam.frame_pixel(x, y);
    const uint64_t stream = sample_stream(m_scene.settings.seed, pixel, sample, 0);
    PathState ps{};
    const bool corner = cam.pixel_sampling == scene::PixelSampling::Corner;
    const float fx = static_cast<float>(x + static_cast<uint32_t>(cam.crop_x0)),
                fy = static_cast<float>(y + static_cast<uint32_t>(cam.crop_y0));
    // The pixel's samples stratified over its area (core/rng.h sobol02), so that any prefix of
    // them (an adaptive tile, a time limit) is spread evenly too: the sharp edges of sun patches
    // and of bright windows are where independent positions were noisiest (docs/architecture.md,
    // "Noise and adaptive sampling"). The even and the odd samples are two sequences, each with
    // its own scramble: the noise estimate compares those halves (render/noise.h), which must be
    // independent estimates of the whole pixel (one sequence splits into its two half-pixels).
    const Point2 jitter =
        corner ? Point2{0.0f, 0.0f}
               : sobol02(sample >> 1, KeyedRng::make_stream(m_scene.settings.seed ^ kPixelScrambleSalt, pixel,
                                                            sample & 1u));
    const bool has_ray = cam.ray(fx + jitter.x, fy + jitter.y, ps.org, ps.dir);
    ps.t_lo = 0.0f;
    ps.t_hi = kInfinity;
    for (float& b : ps.beta) b = has_ray ? 1.0f : 0.0f;  // no ray (outside a fisheye's circle): black
    ps.pixel = pixel;
    ps.sample = sample;
    ps.branch = 0;
    ps.prev_prim = geometry::kInvalidId;
    // Hero wavelengths stratified over the pixel's spp samples (far less colour noise than
    // independent draws, same expectation): sample i takes stratum (i a) mod spp of [0,1),
    // jittered, with a the golden step (golden_step), so that every prefix of a pixel's
    // samples is spread over the whole range too: an adaptive render, a time limit or an
    // interruption stops a pixel at any count (render/noise.h); before, sample i took stratum
    // i and a pixel stopped early lacked the long wavelengths.
    const float spp = static_cast<float>(std::max(1, m_scene.settings.spp));
    const auto stratum = static_cast<float>(uint64_t(sample) * m_lambda_step % uint64_t(std::max(1, m_scene.settings.spp)));
    ps.lambda_u = std::min((stratum + sample_1d(stream, kDimLambda)) / spp, 0x1.fffffep-1f);
    ps.bsdf_pdf = 0.0f;
    ps.set_portal_pdf(0.0f);
    ps.kind = static_cast<uint8_t>(RayKind::Camera);
    ps.medium = kNoMedium;
    ps.seg_dist = 0.0f;
    ps.flags = kFlagSpecular | kFlagCameraChain | (m_direct ? kFlagNoMis : 0);
    ps.depth = 0;
    return ps;
}

void Kernels::deposit(const PathState& ps, const spectral::SampledSpectrum& L, KernelCounters& c) const {
    if (!L.is_finite()) {
        ++c.invalid_samples;
        return;
    }
    if (L.is_black()) return;
    m_film.add(m_scene.camera.image_pixel(ps.pixel), ps.sample, L, ps.wavelengths(m_scene.settings.wavelengths));
    ++c.deposits;
}

void Kernels::shade(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, std::vector<PathState>& shadows,
                    std::vector<PathState>& next, KernelCounters& c) const {
    integrators::CameraVertex v(*this, m_lights, ps, sp, t_hit, {shadows, next, c});
    if (m_direct)
        integrators::shade_direct(v);
    else
        integrators::shade_path(v);
}

void Kernels::shadow_arrive(const PathState& ps, KernelCounters& c) const {
    using integrators::power_heuristic;
    const float light_pdf = ps.light_sample_pdf();
    if (ps.flags & kFlagSkyShadow) {
        // The contribution waited for its pdf, complete now that every pane has been crossed.
        if (!(light_pdf > 0)) return;
        const float wgt = ps.bsdf_pdf > 0 ? power_heuristic(light_pdf, ps.bsdf_pdf) : 1.0f;
        deposit(ps, ps.throughput() * (wgt / light_pdf), c);
        return;
    }
    const float wgt = (light_pdf > 0 && ps.bsdf_pdf > 0) ? power_heuristic(light_pdf, ps.bsdf_pdf) : 1.0f;
    deposit(ps, ps.throughput() * wgt, c);
}

bool Kernels::cross_pane(PathState& ps, const scene::SurfacePoint& sp, float t_hit) const {
    const scene::Material& mat = m_scene.materials[sp.material];
    const spectral::SampledWavelengths w = ps.wavelengths(m_scene.settings.wavelengths);
    const float cos_t = std::fabs(dot(ps.dir, sp.ng));
    const spectral::SampledSpectrum beta = ps.throughput() * mat.shadow_transmittance(cos_t, w, sp.uv);
    if (beta.is_black()) return false;
    ps.set_throughput(beta);
    // The BSDF strategy would have had to choose transmission here too.
    ps.bsdf_pdf *= mat.pass_through_probability(cos_t, w, sp.uv);
    // Toward the sky through a pane: portal sampling could have chosen this direction here.
    if ((ps.flags & kFlagSkyShadow) && cos_t > 0 && m_lights.has_portals())
        ps.set_light_sample_pdf(ps.light_sample_pdf() + m_lights.portal_pdf(t_hit, cos_t));
    // The ray stays whole (origin and interval, docs/ddm.md); the cursor moves past the sheet.
    ps.set_pane_cursor(t_past(t_hit));
    ps.prev_prim = sp.global_prim;
    return true;
}

}  // namespace vitrail::render
