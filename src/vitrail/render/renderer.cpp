#include "vitrail/render/renderer.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <csignal>

#include "vitrail/core/interrupt.h"
#include "vitrail/render/backend.h"
#include "vitrail/render/driver.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/photon_renderer.h"
#include "vitrail/render/scene_backend.h"

namespace vitrail::render {

std::unique_ptr<Film> make_film(const scene::Scene& scene, const RenderOptions& opt, double reference_luminance) {
    return std::make_unique<Film>(scene.camera.width, scene.camera.height, reference_luminance,
                                  spectral::Observer::get(opt.observer), scene.settings.wavelengths, opt.spectral_bins);
}

// About 8 rounds, each of 4 to 64 samples per pixel (a tile's wavefront of at least 4 samples
// per pixel keeps the batches as large as one pass over all samples gave for small spp).
int round_samples(int spp) { return std::min(std::max(spp, 1), std::clamp((spp + 7) / 8, 4, 64)); }

ProgressReporter::ProgressReporter(const RenderOptions& opt, const Backend& backend)
    : m_on_progress(backend.writes_image() ? opt.on_progress : nullptr), m_t0(now_s()) {}

void ProgressReporter::report(Progress p, bool final) {
    if (!m_on_progress) return;
    const double t = now_s();
    if (!final && t - m_last < 0.25) return;
    m_last = t;
    p.elapsed_s = t - m_t0;
    m_on_progress(p);
}

bool poll_interrupt(Backend& backend, RenderStats& stats) {
    if (!backend.agree(core::interrupt_requested())) return false;
    stats.interrupted = true;
    stats.signal = core::interrupt_signal() ? core::interrupt_signal() : SIGINT;  // another rank's signal
    return true;
}

void record_pass_counters(Backend& backend, RenderStats& stats, uint64_t photon_rays, uint64_t* lookups) {
    KernelCounters kc;
    photon::MapCounters mc;
    backend.counters(kc, mc);
    kc.deposits += mc.deposits;
    kc.invalid_samples += mc.invalid_samples;
    record_counters(kc, stats);
    stats.continuation_rays += mc.gather_rays;
    stats.rays = stats.camera_rays + stats.continuation_rays + stats.shadow_rays + photon_rays;
    if (lookups) *lookups = mc.lookups;
}

int camera_rounds(Backend& backend, const RecordKernels& kernels, int spp, ProgressReporter& progress,
                  uint64_t rays_before, RenderStats& stats) {
    const int round = round_samples(spp);
    int done = 0;
    uint64_t rays_done = rays_before;
    while (done < spp) {
        const int n = std::min(round, spp - done);
        uint64_t pass_rays = 0;
        backend.camera_pass(kernels, done, n, [&](double f, uint64_t rays) {
            pass_rays = rays;
            progress.report({(done + f * n) / spp, 0, rays_done + rays}, false);
        });
        done += n;
        rays_done += pass_rays;
        if (done < spp && poll_interrupt(backend, stats)) break;
    }
    return done;
}

namespace {

// direct and path: camera rounds of the kernels of scene.settings.integrator.
std::unique_ptr<Film> render_paths(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                                   Backend& backend) {
    const int spp = scene.settings.spp;
    auto film = make_film(scene, opt, scene.reference_luminance());
    const Kernels kernels(scene, *film);
    ProgressReporter progress(opt, backend);
    const double t0 = now_s();
    const int done = camera_rounds(backend, RecordKernels{&kernels}, spp, progress, 0, stats);
    backend.share_film(*film);
    film->set_samples_done(done, spp);
    const double trace_s = now_s() - t0;
    record_pass_counters(backend, stats, 0, nullptr);
    stats.phase_s["trace"] = trace_s;
    stats.samples = uint64_t(scene.camera.width) * scene.camera.height * done;
    stats.samples_done = done;
    stats.samples_planned = spp;
    stats.mrays_per_s = trace_s > 0 ? stats.rays / trace_s / 1e6 : 0;
    progress.report({1.0, 0, stats.rays}, true);
    return film;
}

}  // namespace

std::unique_ptr<Film> render(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                             Backend& backend) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(std::max(1, backend.threads())));
    std::unique_ptr<Film> film;
    backend.guard([&] {
        switch (scene.settings.integrator) {
            case scene::IntegratorKind::Photon: film = photon::render_photon(scene, opt, stats, backend); break;
            case scene::IntegratorKind::Sppm: film = photon::render_sppm(scene, opt, stats, backend); break;
            default: film = render_paths(scene, opt, stats, backend); break;
        }
    });
    stats.threads = backend.threads();
    if (stats.film_bytes == 0) stats.film_bytes = static_cast<int64_t>(film->memory_bytes());
    stats.film_overflow = stats.film_overflow || film->overflowed();
    backend.finish_stats(stats);
    return film;
}

std::unique_ptr<Film> render_image(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats) {
    SceneBackend backend(scene, opt);
    return render(scene, opt, stats, backend);
}

}  // namespace vitrail::render
