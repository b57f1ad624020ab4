#include "vitrail/render/renderer.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <csignal>

#include "vitrail/core/error.h"
#include "vitrail/core/interrupt.h"
#include "vitrail/render/backend.h"
#include "vitrail/render/driver.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/noise.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/photon/photon_renderer.h"
#include "vitrail/render/scene_backend.h"

namespace vitrail::render {

std::unique_ptr<Film> make_film(const scene::Scene& scene, const RenderOptions& opt, double reference_luminance) {
    // Camera rounds (direct, path, photon) keep the odd half of each pixel's samples for the
    // noise estimate (render/noise.h); sppm's passes are its samples.
    const bool halves = scene.settings.integrator != scene::IntegratorKind::Sppm;
    return std::make_unique<Film>(scene.camera.width, scene.camera.height, reference_luminance,
                                  spectral::Observer::get(opt.observer), scene.settings.wavelengths, opt.spectral_bins,
                                  halves);
}

// About 8 rounds, each of 4 to 64 samples per pixel (a tile's wavefront of at least 4 samples
// per pixel keeps the batches as large as one pass over all samples gave for small spp).
int round_samples(int spp) { return std::min(std::max(spp, 1), std::clamp((spp + 7) / 8, 4, 64)); }

int round_samples(int spp, int64_t pixels, bool costly) {
    const int64_t fits = std::max<int64_t>(1, kRoundSampleBudget / std::max<int64_t>(pixels, 1));
    return static_cast<int>(std::min<int64_t>(costly ? std::max(spp, 1) : round_samples(spp), fits));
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

// Below this many samples per pixel an adaptive render samples every tile alike (the estimate
// of a tile's noise from fewer is too rough to allocate by).
constexpr int kMinNoiseSamples = 8;

uint32_t round_up(uint32_t n, uint32_t quantum) { return (n + quantum - 1) / quantum * quantum; }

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
    // The stopping rules (shared with sppm, scene::PhotonSettings): --time-limit, --noise-target.
    const double time_limit_s = scene.settings.photon.time_limit_s, target = scene.settings.photon.noise_target;
    const bool adaptive = target > 0;
    const NoiseTiles tiles(film.width(), film.height());
    const int ntiles = tiles.count();
    std::vector<uint32_t> n(ntiles, 0);  // samples per pixel of each tile
    double elapsed_before = 0;
    if (opt.resume) {
        const CheckpointState& cs = *opt.resume;
        check_resume_state(cs, scene, film);
        if (!cs.tile_samples.empty() && cs.tile_samples.size() != size_t(ntiles))
            input_error("checkpoint: it holds {} tiles' sample counts, this render has {}", cs.tile_samples.size(),
                        ntiles);
        if (cs.tile_samples.empty())
            n.assign(ntiles, static_cast<uint32_t>(std::min(cs.samples_done, spp)));
        else
            n = cs.tile_samples;
        elapsed_before = cs.elapsed_s;
        if (backend.writes_image()) film.add_raw_accumulators(cs.film);
    }
    // The photon integrator's camera paths cycle through its kWavelengthGroups photon groups
    // (photon::camera_group): an adaptive tile stops at a whole number of cycles.
    const uint32_t quantum =
        adaptive && scene.settings.integrator == scene::IntegratorKind::Photon ? photon::kWavelengthGroups : 1;
    const int64_t pixels = int64_t(film.width()) * film.height();
    uint32_t round = round_up(
        opt.round_samples > 0 ? opt.round_samples : round_samples(spp, pixels, backend.rounds_are_costly()), quantum);
    // Rounds after the first sized by time (renderer.h kRoundSeconds), where the image does not
    // depend on them: not adaptive, no --round-samples.
    const bool timed_rounds = !adaptive && opt.round_samples <= 0;
    double round_s_max = kRoundSeconds;
    if (opt.on_checkpoint) round_s_max = std::min(round_s_max, std::max(opt.checkpoint_every_s, 0.0));
    const uint32_t min_samples = std::min<uint32_t>(spp, round_up(kMinNoiseSamples, quantum));
    const double planned = double(spp) * film.width() * film.height();
    auto taken = [&] {
        double t = 0;
        for (int i = 0; i < ntiles; ++i) t += double(n[i]) * tiles.pixels(i);
        return t;
    };
    auto least = [&] { return *std::min_element(n.begin(), n.end()); };
    auto most = [&] { return *std::max_element(n.begin(), n.end()); };
    // A round that would leave less than half its size for the last one takes the rest too: each
    // round ends with a tail (a few paths still in flight), which out of core costs a sweep over
    // the sub-models (docs/ddm.md, "Rounds out of core"); so no round is smaller than half the
    // one before it, and a round is at most 1.5 times its planned size. Not under a time limit
    // (the round would overrun it); the image does not depend on the rounds.
    auto absorb_remainder = [&](uint32_t r, uint32_t done) {
        const uint32_t left = uint32_t(spp) > done ? uint32_t(spp) - done : 0;
        return timed_rounds && time_limit_s <= 0 && left > r && left - r < (r + 1) / 2 ? left : r;
    };
    round = absorb_remainder(round, least());

    CheckpointClock clock(opt, backend);
    auto state = [&](const Film& shared) {
        CheckpointState cs = film_state(scene, shared, static_cast<int>(least()));
        if (adaptive) cs.tile_samples = n;
        cs.elapsed_s = elapsed_before + progress.elapsed_s();
        return cs;
    };
    TileSamples pass_tiles;
    pass_tiles.tiles_x = tiles.tiles_x;
    RecordKernels k = kernels;
    if (adaptive) k.tiles = &pass_tiles;
    NoiseEstimate est;
    est.relative_error = NAN;
    // The noise so far, from the sum over every process (a copy of the luminance: the film
    // itself is shared once, at the end); the same figures on every rank.
    auto estimate = [&] {
        auto lum = film.luminance_copy();
        backend.share_film(*lum);
        est = estimate_noise(*lum, tiles, n);
    };
    // Resumed: the estimate the uninterrupted render had at this round boundary.
    if (opt.resume && film.has_halves()) estimate();
    uint64_t rays_done = rays_before;
    int stats_rounds = 0;
    std::vector<uint32_t> count(ntiles);
    for (;;) {
        // This round's samples of each tile: `round` until spp. Adaptive: every tile to
        // min_samples first, then no more than the tile's share of the target asks for
        // (render/noise.h), and at most as many as it has (the estimate it grows on is rougher
        // the fewer samples it has).
        std::vector<uint32_t> want;
        if (adaptive && least() >= min_samples && std::isfinite(est.relative_error))
            want = tile_targets(est, tiles, target);
        uint32_t widest = 0;
        for (int t = 0; t < ntiles; ++t) {
            uint32_t c = n[t] < uint32_t(spp) ? std::min<uint32_t>(round, spp - n[t]) : 0;
            if (adaptive && n[t] < min_samples) c = std::min(c, min_samples - n[t]);
            if (!want.empty())
                c = n[t] >= want[t] ? 0 : std::min({c, round_up(want[t] - n[t], quantum), std::max(n[t], quantum)});
            count[t] = c;
            widest = std::max(widest, c);
        }
        if (widest == 0) break;  // every tile at spp, or at its share of the noise target
        pass_tiles.first = n;
        pass_tiles.count = count;
        const double before = taken();
        double pass_samples = 0;
        for (int t = 0; t < ntiles; ++t) pass_samples += double(count[t]) * tiles.pixels(t);
        uint64_t pass_rays = 0;
        const double noise = est.relative_error;
        const double round_t0 = now_s();
        backend.camera_pass(k, adaptive ? 0 : static_cast<int>(n[0]), static_cast<int>(widest),
                            [&](double f, uint64_t rays) {
                                pass_rays = rays;
                                progress.report({(before + f * pass_samples) / planned, 0, rays_done + rays, 0, 0, 0,
                                                 std::isfinite(noise) ? noise : 0.0},
                                                false);
                            });
        rays_done += pass_rays;
        const double round_s = now_s() - round_t0;
        for (int t = 0; t < ntiles; ++t) n[t] += count[t];
        ++stats_rounds;
        if (film.has_halves()) estimate();
        const double elapsed = elapsed_before + progress.elapsed_s();
        if (timed_rounds) {
            // The next round: as many samples per pixel as the last round's rate fits in
            // round_s_max (and in the time limit left), 1 to 8 times the last; rank 0's figure.
            double s_max = round_s_max;
            if (time_limit_s > 0) s_max = std::min(s_max, time_limit_s - elapsed);
            const double grow = round_s > 0 ? std::clamp(s_max / round_s, 1.0, 8.0) : 8.0;
            const int64_t next = std::min<int64_t>(int64_t(std::floor(widest * grow)), spp);
            round = static_cast<uint32_t>(std::max<int64_t>(backend.agree_count(std::max<int64_t>(next, round)), 1));
            round = absorb_remainder(round, least());
        }
        double fraction = taken() / planned;
        if (time_limit_s > 0) fraction = std::max(fraction, elapsed / time_limit_s);
        if (adaptive && std::isfinite(est.relative_error) && est.relative_error > 0)
            fraction = std::max(fraction, std::pow(target / est.relative_error, 2));  // samples ~ 1 / E^2
        progress.report({std::min(fraction, 0.999), 0, rays_done, 0, 0, 0,
                         std::isfinite(est.relative_error) ? est.relative_error : 0.0},
                        false);
        const bool complete = least() >= uint32_t(spp);
        if (complete) break;
        bool stop = time_limit_s > 0 && elapsed >= time_limit_s;
        if (adaptive && least() >= min_samples && std::isfinite(est.relative_error) && est.relative_error <= target)
            stop = true;
        // The stopping rules first: a render that is done is not "interrupted" (nor checkpointed
        // to go on past where it ends).
        if (backend.agree(stop) || poll_interrupt(backend, stats)) break;
        if (clock.due()) {
            // The sum over every process, into a copy.
            Film copy(film.width(), film.height(), 1.0, spectral::Observer::get(opt.observer), film.range(),
                      film.spectral_bins(), film.has_halves());
            copy.add_raw_accumulators(film.raw_accumulators());
            backend.share_film(copy);
            clock.write(state(copy));
        }
    }
    backend.share_film(film);
    if (stats.interrupted && clock.enabled()) clock.write(state(film));

    // Each pixel the mean of its own samples; the statistics of what was taken.
    const uint32_t done = least();
    if (adaptive)
        film.set_samples_per_pixel(tiles.per_pixel(n), spp);
    else
        film.set_samples_done(static_cast<int>(done), spp);
    if (film.has_halves()) est = estimate_noise(film, tiles, n);
    if (opt.on_error_map && backend.writes_image() && film.has_halves())
        opt.on_error_map(error_map(est.pixel_variance, est.mean_luminance, tiles.per_pixel(n), film.width(),
                                   film.height()));
    stats.samples = static_cast<uint64_t>(taken());
    stats.samples_done = static_cast<int>(adaptive ? most() : done);
    stats.samples_planned = spp;
    auto& x = stats.extra;
    x["mean_spp"] = taken() / (double(film.width()) * film.height());
    x["camera_rounds"] = stats_rounds;
    if (std::isfinite(est.relative_error)) x["noise_estimate"] = est.relative_error;
    if (adaptive) {
        int converged = 0;
        for (int t = 0; t < ntiles; ++t) converged += n[t] < uint32_t(spp) ? 1 : 0;
        x["noise_tiles"] = ntiles;
        x["noise_tiles_converged"] = converged;
    }
    return static_cast<int>(done);
}

namespace {

// direct and path: camera rounds of the kernels of scene.settings.integrator.
std::unique_ptr<Film> render_paths(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                                   Backend& backend) {
    auto film = make_film(scene, opt, scene.reference_luminance());
    const Kernels kernels(scene, *film);
    ProgressReporter progress(opt, backend);
    const double t0 = now_s();
    camera_rounds_checkpointed(scene, opt, backend, RecordKernels{&kernels}, *film, progress, 0, stats);
    const double trace_s = now_s() - t0;
    record_pass_counters(backend, stats, 0, nullptr);
    stats.phase_s["trace"] = trace_s;
    stats.mrays_per_s = trace_s > 0 ? stats.rays / trace_s / 1e6 : 0;
    progress.report({1.0, 0, stats.rays, 0, 0, 0, stats.extra.value("noise_estimate", 0.0)}, true);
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
