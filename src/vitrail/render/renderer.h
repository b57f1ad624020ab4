#pragma once
// The one render driver: render(scene, options, stats, backend) owns the film (built once, in
// make_film, with the observer and the spectral bins), the statistics, the integrator (direct,
// path, photon, sppm), progress, intermediate images, the stopping rules and interruption;
// the backend (render/backend.h) says where the geometry is: the whole scene (SceneBackend,
// oneTBB tiles) or the sub-domains of the decomposition (ddm::DomainBackend). Same scene,
// options and seed: the same image bit for bit with either backend, any thread count, any
// number of sub-domains or ranks (docs/architecture.md).
#include <functional>
#include <memory>
#include <vector>

#include "vitrail/render/film.h"
#include "vitrail/render/stats.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render {

struct Progress {
    double fraction = 0;  // of the whole render (sppm with a time limit or a noise target: of the passes allowed)
    double elapsed_s = 0;
    uint64_t rays = 0;
    // sppm: passes done, photons shot, the current radius (m); pass = 0 for the other
    // integrators. The noise estimate of every integrator but direct's (render/noise.h;
    // sppm: docs/photon-mapping.md), NaN or 0: none yet.
    int pass = 0;
    uint64_t photons = 0;
    double radius_m = 0;
    double noise = 0;
};

struct CheckpointState;

struct RenderOptions {
    int threads = 0;  // 0: all hardware threads
    int tile_size = 16;
    int spectral_bins = 0;  // spectral film bins (0: XYZ only)
    spectral::Observer::Kind observer = spectral::Observer::Kind::Cie1931_2deg;
    // Called (serialised) about every 0.25 s and at the end; under MPI on rank 0 only.
    std::function<void(const Progress&)> on_progress;
    // sppm: called every PhotonSettings::write_every passes with the image so far (normalised
    // like the final film: xyz(scene.settings.spp) gives the mean).
    std::function<void(const Film&, int pass)> on_intermediate;
    // Optional: every ray traced by the whole-scene backend's camera passes (benchmarks replay
    // them through bare Embree).
    std::vector<geometry::Ray>* record_rays = nullptr;
    std::vector<geometry::Ray>* record_shadow_rays = nullptr;
    // Samples per pixel of every camera round (0: the first round_samples(spp, pixels), later
    // ones sized by time); the image does not depend on it (a test option, `--round-samples`).
    int round_samples = 0;
    // Checkpoints (render/checkpoint.h, docs/architecture.md "Checkpoints"): when on_checkpoint
    // is set, the driver hands it its state at a round boundary (camera round, sppm pass) once
    // checkpoint_every_s have passed since the last (0: at every round; MPI: rank 0's clock, an
    // agreement), and when interrupted; on the process that writes the image only.
    double checkpoint_every_s = 600;
    std::function<void(const CheckpointState&)> on_checkpoint;
    // The state to continue from (a checkpoint of the same scene and options), or nullptr.
    const CheckpointState* resume = nullptr;
    // Direct, path, photon: called at the end (on the process that writes the image) with the
    // noise estimate's error map (render/noise.h error_map: channels "error" and "spp").
    std::function<void(const ImageF&)> on_error_map;
    // The `photon` integrator's photon pass written to save_photons after it, or read from
    // load_photons instead of it (render/photon/photon_file.h); photon_scene_id: the caller's
    // fingerprint of the scene's files, kept in the file and compared when loading.
    std::string save_photons, load_photons, photon_scene_id;
};

class Backend;

// Renders `scene` with its settings over `backend`; fills stats (phases, rays, rates, and
// stats.samples_done / interrupted). The film reads as settings.spp samples per pixel:
// film.xyz(scene.settings.spp) is the mean image, also when the render was interrupted
// (core::interrupt_requested(), polled between camera rounds and sppm passes: what is in
// flight is finished, the film holds the rounds or passes completed).
std::unique_ptr<Film> render(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats,
                             Backend& backend);

// render() over the whole scene (SceneBackend).
std::unique_ptr<Film> render_image(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats);

// The film of a render of `scene` (the one place a render's film is built): the camera's size,
// the options' observer and spectral bins, quantum 2^-32 of `reference_luminance`.
std::unique_ptr<Film> make_film(const scene::Scene& scene, const RenderOptions& options, double reference_luminance);

// Samples per pixel of one camera round: the driver polls for interruption between rounds, and
// the image does not depend on how the samples are grouped (outside adaptive sampling).
int round_samples(int spp);
// The first round of an image of `pixels`: round_samples(spp) and at most kRoundSampleBudget
// samples in all (render/backend.h); when `costly` (out of core: a round's tail is a pass of
// loads over the scene) as many as that budget allows, up to spp.
int round_samples(int spp, int64_t pixels, bool costly = false);
// Later rounds (without --round-samples, not adaptive) last about this long, from the measured
// time of the last one, and no longer than the checkpoint interval or the time limit left.
inline constexpr double kRoundSeconds = 10.0;

}  // namespace vitrail::render
