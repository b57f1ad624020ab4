#pragma once
// The shared-memory renderer: oneTBB work-sharing over image tiles; inside a tile the kernels
// run as a wavefront over batches of path states (generate -> intersect -> shade -> shadow
// rays and continuations). The film's fixed-point atomics make the image independent of the
// thread count and the schedule.
#include <functional>
#include <memory>

#include "vitrail/render/film.h"
#include "vitrail/render/path_state.h"
#include "vitrail/render/stats.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render {

struct Progress {
    double fraction = 0;
    double elapsed_s = 0;
    uint64_t rays = 0;
};

struct RenderOptions {
    int threads = 0;  // 0: all hardware threads
    int tile_size = 16;
    int spectral_bins = 0;  // spectral film bins (0: XYZ only)
    spectral::Observer::Kind observer = spectral::Observer::Kind::Cie1931_2deg;
    // Called (from a worker thread, serialised) about every 0.25 s and at the end.
    std::function<void(const Progress&)> on_progress;
    // sppm: called every PhotonSettings::write_every passes with the image so far (normalised
    // like the final film: xyz(scene.settings.spp) gives the mean).
    std::function<void(const Film&, int pass)> on_intermediate;
    // Optional: every ray traced, in order per tile (benchmarks replay them through bare Embree).
    std::vector<geometry::Ray>* record_rays = nullptr;
    std::vector<geometry::Ray>* record_shadow_rays = nullptr;
};

class Kernels;
struct KernelCounters;
struct PathState;

// Traces shadow rays against the whole scene until each has arrived (deposited), been blocked,
// or passed every thin sheet on its way; `shadows` is consumed, the other vectors are scratch.
// on_batch (optional) sees every batch traced.
void trace_shadows_in_scene(const Kernels& kernels, std::vector<PathState>& shadows, std::vector<PathState>& again,
                            std::vector<geometry::Ray>& rays, std::vector<geometry::Hit>& hits, KernelCounters& counters,
                            const std::function<void(const std::vector<PathState>&)>& on_batch = {});

// One thread's scratch for trace_wavefront_in_scene.
struct WavefrontScratch {
    std::vector<PathState> paths, next, shadows, shadows_again;
    std::vector<geometry::Ray> rays;
    std::vector<geometry::Hit> hits;
};

// What a wavefront does with one record and its closest hit (sp = nullptr: none): the kernels
// of its kind, appending shadow rays and new records.
using WavefrontStep = std::function<void(const PathState& ps, const scene::SurfacePoint* sp, float t_hit,
                                         std::vector<PathState>& shadows, std::vector<PathState>& next)>;

// Traces the records in s.paths (camera paths, gathering rays) against the whole scene until
// none is left: each wavefront is intersected as one batch, each record handed to `step`
// with its hit, then the wavefront's shadow rays are traced. on_rays / on_shadows (optional)
// see every batch (benchmarks replay them).
void trace_wavefront_in_scene(const Kernels& kernels, WavefrontScratch& s, KernelCounters& counters, const WavefrontStep& step,
                              const std::function<void(const std::vector<geometry::Ray>&)>& on_rays = {},
                              const std::function<void(const std::vector<PathState>&)>& on_shadows = {});

// Renders `scene` with its settings; fills stats (phases "trace"; rays; rates).
std::unique_ptr<Film> render_image(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats);

}  // namespace vitrail::render
