#include "vitrail/render/renderer.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <csignal>

#include "vitrail/core/error.h"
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

int round_samples(int spp, int64_t pixels) {
    const int64_t budget = std::max<int64_t>(1, kRoundSampleBudget / std::max<int64_t>(pixels, 1));
    return static_cast<int>(std::min<int64_t>(round_samples(spp), budget));
}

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

namespace {

// Camera rounds from `start` samples per pixel; after_round(done) after each round that is
// not the last and did not stop the render.
int camera_rounds_from(Backend& backend, const RecordKernels& kernels, int spp, int round, int start,
                       ProgressReporter& progress, uint64_t rays_before, RenderStats& stats,
                       const std::function<void(int)>& after_round) {
    int done = start;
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
        if (done < spp && after_round) after_round(done);
    }
    return done;
}

CheckpointState film_state(const scene::Scene& scene, const Film& film, int done) {
    CheckpointState s;
    s.integrator = scene::to_string(scene.settings.integrator);
    s.width = film.width();
    s.height = film.height();
    s.spectral_bins = film.spectral_bins();
    s.spp = scene.settings.spp;
    s.samples_done = done;
    s.film = film.raw_accumulators();
    return s;
}

}  // namespace

CheckpointClock::CheckpointClock(const RenderOptions& opt, Backend& backend)
    : m_write(opt.on_checkpoint), m_backend(backend), m_every_s(opt.checkpoint_every_s), m_last(now_s()) {}

bool CheckpointClock::due() {
    if (!m_write) return false;
    return m_backend.agree(now_s() - m_last >= m_every_s);
}

void CheckpointClock::write(const CheckpointState& state) {
    if (m_write && m_backend.writes_image()) m_write(state);
    m_last = now_s();
}

void check_resume_state(const CheckpointState& s, const scene::Scene& scene, const Film& film) {
    const std::string integrator = scene::to_string(scene.settings.integrator);
    if (s.integrator != integrator || s.width != film.width() || s.height != film.height() ||
        s.spectral_bins != film.spectral_bins() || s.spp != scene.settings.spp ||
        s.film.size() != film.raw_accumulators().size())
        input_error("checkpoint: it is of a {} render of {} x {} pixels, {} spectral bins, {} spp; this render is {}, "
                    "{} x {}, {} bins, {} spp",
                    s.integrator, s.width, s.height, s.spectral_bins, s.spp, integrator, film.width(), film.height(),
                    film.spectral_bins(), scene.settings.spp);
}

int camera_rounds_checkpointed(const scene::Scene& scene, const RenderOptions& opt, Backend& backend,
                               const RecordKernels& kernels, Film& film, ProgressReporter& progress,
                               uint64_t rays_before, RenderStats& stats) {
    const int spp = scene.settings.spp;
    int start = 0;
    if (opt.resume) {
        check_resume_state(*opt.resume, scene, film);
        start = std::min(opt.resume->samples_done, spp);
        if (backend.writes_image()) film.add_raw_accumulators(opt.resume->film);
    }
    CheckpointClock clock(opt, backend);
    const int round = opt.round_samples > 0 ? opt.round_samples
                                            : round_samples(spp, int64_t(film.width()) * film.height());
    const int done = camera_rounds_from(backend, kernels, spp, round, start, progress, rays_before, stats, [&](int d) {
        if (!clock.due()) return;
        // The sum over every process, into a copy: the film itself is shared once, at the end.
        Film copy(film.width(), film.height(), 1.0, spectral::Observer::get(opt.observer), film.range(),
                  film.spectral_bins());
        copy.add_raw_accumulators(film.raw_accumulators());
        backend.share_film(copy);
        clock.write(film_state(scene, copy, d));
    });
    backend.share_film(film);
    if (stats.interrupted && clock.enabled()) clock.write(film_state(scene, film, done));
    return done;
}

int camera_rounds(Backend& backend, const RecordKernels& kernels, int spp, ProgressReporter& progress,
                  uint64_t rays_before, RenderStats& stats) {
    return camera_rounds_from(backend, kernels, spp, round_samples(spp), 0, progress, rays_before, stats, {});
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
    const int done = camera_rounds_checkpointed(scene, opt, backend, RecordKernels{&kernels}, *film, progress, 0, stats);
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
