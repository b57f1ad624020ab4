#pragma once
// Pieces of the render driver shared by its integrators (renderer.cpp: direct, path;
// photon/photon_renderer.cpp: photon, sppm). Internal to src/vitrail/render.
#include <functional>

#include "vitrail/render/backend.h"
#include "vitrail/render/checkpoint.h"
#include "vitrail/render/renderer.h"

namespace vitrail::render {

// Throttled progress (about every 0.25 s, and the final report), on the process that writes
// the image only.
class ProgressReporter {
public:
    ProgressReporter(const RenderOptions& options, const Backend& backend);
    // p.elapsed_s is filled in.
    void report(Progress p, bool final);
    double elapsed_s() const { return now_s() - m_t0; }

private:
    std::function<void(const Progress&)> m_on_progress;
    double m_t0 = 0, m_last = 0;
};

// Whether the render stops here at an interruption request (MPI: rank 0's decision for every
// rank; a collective call); sets stats.interrupted and stats.signal.
bool poll_interrupt(Backend& backend, RenderStats& stats);

// Checkpoints at round boundaries (RenderOptions::on_checkpoint, render/checkpoint.h).
class CheckpointClock {
public:
    CheckpointClock(const RenderOptions& options, Backend& backend);
    bool enabled() const { return static_cast<bool>(m_write); }
    // Whether one is due now (a collective call under MPI: rank 0's clock decides for all).
    bool due();
    // Hands `state` to on_checkpoint on the process that writes the image; restarts the clock.
    void write(const CheckpointState& state);

private:
    std::function<void(const CheckpointState&)> m_write;
    Backend& m_backend;
    double m_every_s = 0, m_last = 0;
};

// The camera rounds of direct, path and photon, with their stopping rules, adaptive sampling
// and checkpoints (docs/architecture.md, "Noise and adaptive sampling"): from the checkpoint's
// samples (options.resume: its film sums are added on the process that writes the image, so the
// final share_film sums them once) to spp per pixel, or until --time-limit or --noise-target
// (settings.photon) stops them; a checkpoint when due and when interrupted. `film` is shared
// (share_film) and normalised (each pixel the mean of its samples) on return; stats gets the
// samples taken (samples, samples_done, samples_planned, extra mean_spp, noise_estimate,
// noise_tiles, noise_tiles_converged) and opt.on_error_map the error map. Returns the fewest
// samples per pixel of any tile.
int camera_rounds_checkpointed(const scene::Scene& scene, const RenderOptions& options, Backend& backend,
                               const RecordKernels& kernels, Film& film, ProgressReporter& progress,
                               uint64_t rays_before, RenderStats& stats);

// Checks that a checkpoint's state fits this render (integrator, size, spectral bins, spp).
void check_resume_state(const CheckpointState& state, const scene::Scene& scene, const Film& film);

// The camera passes' kernel and map counters into stats (rays include photon_rays); the map
// lookups into *lookups when given.
void record_pass_counters(Backend& backend, RenderStats& stats, uint64_t photon_rays, uint64_t* lookups);

}  // namespace vitrail::render
