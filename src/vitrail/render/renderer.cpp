#include "vitrail/render/renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <mutex>

#include "vitrail/core/interrupt.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/photon_renderer.h"

namespace vitrail::render {
namespace {

struct ThreadScratch : WavefrontScratch {
    KernelCounters counters;
};

}  // namespace

void trace_wavefront_in_scene(const Kernels& k, WavefrontScratch& s, KernelCounters& c, const WavefrontStep& step,
                              const std::function<void(const std::vector<geometry::Ray>&)>& on_rays,
                              const std::function<void(const std::vector<PathState>&)>& on_shadows) {
    const scene::Scene& scene = k.scene();
    if (core::interrupt_requested()) core::throw_interrupted();  // stop poll (core/interrupt.h), per batch
    while (!s.paths.empty()) {
        s.rays.resize(s.paths.size());
        s.hits.resize(s.paths.size());
        for (size_t i = 0; i < s.paths.size(); ++i) s.rays[i] = s.paths[i].ray();
        if (on_rays) on_rays(s.rays);
        scene.accel().intersect(s.rays, s.hits);
        s.next.clear();
        s.shadows.clear();
        for (size_t i = 0; i < s.paths.size(); ++i) {
            const auto& h = s.hits[i];
            if (!h.valid()) {
                step(s.paths[i], nullptr, 0.0f, s.shadows, s.next);
                continue;
            }
            const scene::SurfacePoint sp = scene.surface(s.rays[i], h);
            step(s.paths[i], &sp, h.t, s.shadows, s.next);
        }
        trace_shadows_in_scene(k, s.shadows, s.shadows_again, s.rays, s.hits, c, on_shadows);
        std::swap(s.paths, s.next);
    }
}

void trace_shadows_in_scene(const Kernels& k, std::vector<PathState>& shadows, std::vector<PathState>& again,
                            std::vector<geometry::Ray>& rays, std::vector<geometry::Hit>& hits, KernelCounters& c,
                            const std::function<void(const std::vector<PathState>&)>& on_batch) {
    const auto& accel = k.scene().accel();
    while (!shadows.empty()) {
        c.shadow_rays += shadows.size();
        again.clear();
        if (!k.scene_has_pass_through()) {
            for (const auto& ps : shadows)
                if (!accel.occluded(ps.ray())) k.shadow_arrive(ps, c);
        } else {
            rays.resize(shadows.size());
            hits.resize(shadows.size());
            for (size_t i = 0; i < shadows.size(); ++i) rays[i] = shadows[i].ray();
            accel.intersect(rays, hits);
            for (size_t i = 0; i < shadows.size(); ++i) {
                const auto& h = hits[i];
                if (!h.valid()) {
                    k.shadow_step(shadows[i], nullptr, 0.0f, again, c);
                    continue;
                }
                const scene::SurfacePoint sp = k.scene().surface(rays[i], h);
                k.shadow_step(shadows[i], &sp, h.t, again, c);
            }
        }
        if (on_batch) on_batch(shadows);
        std::swap(shadows, again);
    }
}

std::unique_ptr<Film> render_image(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats) {
    if (scene.settings.integrator == scene::IntegratorKind::Photon || scene.settings.integrator == scene::IntegratorKind::Sppm)
        return render_photon_image(scene, opt, stats);
    const auto& cam = scene.camera;
    const auto& settings = scene.settings;
    auto film = std::make_unique<Film>(cam.width, cam.height, scene.reference_luminance(),
                                       spectral::Observer::get(opt.observer), settings.wavelengths, opt.spectral_bins);
    const Kernels kernels(scene, *film);

    const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    const int ts = std::max(1, opt.tile_size);
    const int tiles_x = (cam.width + ts - 1) / ts, tiles_y = (cam.height + ts - 1) / ts;
    const int tiles = tiles_x * tiles_y;
    // Bound a batch's memory: at most 64 samples per pixel at once.
    const int spp_chunk = std::min(settings.spp, 64);
    const int chunks = (settings.spp + spp_chunk - 1) / spp_chunk;
    const int work_items = tiles * chunks;

    tbb::enumerable_thread_specific<ThreadScratch> scratch;
    std::mutex rec_mutex;
    auto record_rays = [&](const std::vector<geometry::Ray>& batch) {
        std::lock_guard<std::mutex> lock(rec_mutex);
        opt.record_rays->insert(opt.record_rays->end(), batch.begin(), batch.end());
    };
    auto record_shadows = [&](const std::vector<PathState>& batch) {
        std::lock_guard<std::mutex> lock(rec_mutex);
        for (const auto& ps : batch) opt.record_shadow_rays->push_back(ps.ray());
    };
    std::atomic<int> done{0};
    std::atomic<uint64_t> rays_so_far{0};
    std::mutex progress_mutex;
    const double t0 = now_s();
    double last_report = t0;

    tbb::parallel_for(
        tbb::blocked_range<int>(0, work_items, 1),
        [&](const tbb::blocked_range<int>& r) {
            ThreadScratch& s = scratch.local();
            for (int item = r.begin(); item != r.end(); ++item) {
                const int tile = item % tiles, chunk = item / tiles;
                const int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
                const int x1 = std::min(x0 + ts, cam.width), y1 = std::min(y0 + ts, cam.height);
                const int s0 = chunk * spp_chunk, s1 = std::min(s0 + spp_chunk, settings.spp);
                const uint64_t rays_before = s.counters.rays();
                s.paths.clear();
                for (int y = y0; y < y1; ++y)
                    for (int x = x0; x < x1; ++x)
                        for (int smp = s0; smp < s1; ++smp)
                            s.paths.push_back(kernels.camera_path(x, y, smp));
                s.counters.camera_rays += s.paths.size();
                trace_wavefront_in_scene(
                    kernels, s, s.counters,
                    [&](const PathState& ps, const scene::SurfacePoint* sp, float t, std::vector<PathState>& shadows,
                        std::vector<PathState>& next) { kernels.shade(ps, sp, t, shadows, next, s.counters); },
                    opt.record_rays ? record_rays : std::function<void(const std::vector<geometry::Ray>&)>{},
                    opt.record_shadow_rays ? record_shadows : std::function<void(const std::vector<PathState>&)>{});
                rays_so_far += s.counters.rays() - rays_before;
                const int d = ++done;
                if (opt.on_progress) {
                    const double t = now_s();
                    std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
                    if (lock.owns_lock() && t - last_report > 0.25 && d < work_items) {
                        last_report = t;
                        opt.on_progress({double(d) / work_items, t - t0, rays_so_far.load()});
                    }
                }
            }
        },
        tbb::simple_partitioner());

    const double trace_s = now_s() - t0;
    KernelCounters total;
    for (const auto& s : scratch) total += s.counters;
    stats.phase_s["trace"] = trace_s;
    record_counters(total, stats);
    stats.samples = uint64_t(cam.width) * cam.height * settings.spp;
    stats.mrays_per_s = trace_s > 0 ? total.rays() / trace_s / 1e6 : 0;
    stats.threads = threads;
    stats.film_bytes = static_cast<int64_t>(film->memory_bytes());
    stats.film_overflow = film->overflowed();
    if (opt.on_progress) opt.on_progress({1.0, trace_s, total.rays()});
    return film;
}

}  // namespace vitrail::render
