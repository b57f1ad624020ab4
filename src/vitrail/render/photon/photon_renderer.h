#pragma once
// Photon mapping integrators (docs/photon-mapping.md):
//  - `photon`: Jensen's two-pass method (Jensen 1996, "Global Illumination using Photon Maps",
//    EGWR; Jensen 2001, ch. 9): one photon pass builds a global and a caustic map; the camera
//    pass ray traces direct light and specular chains (the `direct` kernels), adds the caustic
//    map's radiance estimate at the first diffuse hit, and the indirect diffuse light by final
//    gathering (cosine rays whose hits read the global map).
//  - `sppm`: progressive photon mapping in the probabilistic formulation of Knaus & Zwicker
//    2011 ("Progressive Photon Mapping: A Probabilistic Approach", ACM TOG 30(3)): independent
//    passes (a photon pass and a camera pass each) whose radii shrink on a global schedule
//    r_i^2 = r_1^2 prod_{k=1}^{i-1} (k + alpha) / (k + 1) (their eq. 15), averaged; stopped by
//    --passes, --time-limit or --noise-target.
// Both normalise by photons emitted, and give the same image bit for bit for any thread count.
#include <functional>
#include <memory>

#include "vitrail/render/film.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/map_kernels.h"
#include "vitrail/render/photon/photon_tracer.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render {

namespace photon {

// What a photon pass left behind (summed over whoever traced it).
struct PassPhotons {
    uint64_t stored_global = 0, stored_caustic = 0, rejected = 0, rays = 0;
    double trace_s = 0;
};

// Where the geometry is: the photon-mapping drivers (render_photon_with) run the same passes
// over the whole scene (render_photon_image) or over the sub-domains of the domain
// decomposition (src/vitrail/ddm), which implements this with its queues and per-sub-domain
// maps (own photons plus ghosts within the halo). Every figure a driver reads from a backend
// is exact (counts, not sums of floats), so both give the same image bit for bit.
class PhotonBackend {
public:
    virtual ~PhotonBackend() = default;
    // Traces one pass's photons with `kernels` and keeps what they store (replacing the last).
    virtual PassPhotons trace(const PhotonKernels& kernels) = 0;
    // Distinct cubes of side s (a grid aligned on the origin) the kept photons occupy.
    virtual uint64_t occupied_cells(bool caustic, float s) = 0;
    // Builds the maps of the kept photons for queries of radius up to `map.halo_m()`.
    virtual void build_maps(const MapSettings& map) = 0;
    virtual uint64_t map_bytes() = 0;
    // Camera samples [sample_begin, sample_begin + samples) of every pixel into the film of
    // `kernels` (that of `maps`); progress(fraction done) from time to time.
    virtual void camera_pass(const Kernels& kernels, const MapKernels& maps, int sample_begin, int samples,
                             const std::function<void(double)>& progress) = 0;
    // Kernel and map counters of every camera pass so far.
    virtual void counters(KernelCounters& kernels, MapCounters& maps) = 0;
    // A pass image everyone sees whole (MPI: summed over the ranks); default: as it is.
    virtual void share_pass_film(Film&) {}
    // Whether to stop, as decided by the first process (MPI: rank 0's decision for all).
    virtual bool agree(bool stop) { return stop; }
};

// The `photon` and `sppm` drivers over a backend (scene.settings.integrator chooses).
std::unique_ptr<Film> render_photon_with(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats,
                                         PhotonBackend& backend);
// Validates the photon settings (InputError).
void check_photon_settings(const scene::Scene& scene);

// The radius of pass `pass` (0-based) for initial radius r1: Knaus & Zwicker 2011, eq. 15.
double sppm_radius(double r1, double alpha, int pass);
// Relative standard error of the mean image over n passes from per-pixel sums of a pass
// image's luminance (s1) and of its square (s2): sqrt(mean_p var_p / n) / mean_p(mean), with
// var_p the unbiased variance across passes; NaN for n < 2 or a black image.
double relative_standard_error(const std::vector<double>& s1, const std::vector<double>& s2, int n);
}  // namespace photon

std::unique_ptr<Film> render_photon_image(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats);

}  // namespace vitrail::render
