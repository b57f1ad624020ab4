#include "vitrail/render/photon/photon_renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "vitrail/core/error.h"
#include "vitrail/core/rng.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::render {

namespace photon {

double sppm_radius(double r1, double alpha, int pass) {
    double r2 = r1 * r1;
    for (int k = 1; k <= pass; ++k) r2 *= (k + alpha) / (k + 1.0);
    return std::sqrt(r2);
}

double relative_standard_error(const std::vector<double>& s1, const std::vector<double>& s2, int n) {
    if (n < 2 || s1.empty()) return NAN;
    double var_sum = 0, mean_sum = 0;
    for (size_t i = 0; i < s1.size(); ++i) {
        const double m = s1[i] / n;
        const double var = std::max(0.0, (s2[i] - n * m * m) / (n - 1));
        var_sum += var / n;
        mean_sum += m;
    }
    const double px = static_cast<double>(s1.size());
    if (!(mean_sum > 0)) return NAN;
    return std::sqrt(var_sum / px) / (mean_sum / px);
}

}  // namespace photon

namespace {

using photon::MapCounters;
using photon::MapKernels;
using photon::MapSet;
using photon::MapSettings;
using photon::Photon;
using photon::PhotonBackend;
using photon::PhotonMap;
using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

constexpr float kTargetPhotonsPerEstimate = 40.0f;

// A radius that puts about kTargetPhotonsPerEstimate photons of one wavelength group in a disk,
// were the stored photons spread evenly over the surfaces they reached: in a closed building
// only the interior receives photons, so the area is that of the cubes of side r0 / 8 they
// occupy when it is smaller than the non-specular area.
float auto_radius(const scene::Scene& scene, PhotonBackend& backend, bool caustic, uint64_t stored) {
    const float diag = std::max(length(scene.bounds.diagonal()), 1e-3f);
    const double per_group = std::max<double>(1.0, double(stored) / photon::kWavelengthGroups);
    auto radius_for = [&](double a) {
        return std::clamp(static_cast<float>(std::sqrt(kTargetPhotonsPerEstimate * a / (kPiD * per_group))), 1e-4f * diag,
                          0.05f * diag);
    };
    const double area = scene.non_specular_area_m2;
    const float r0 = radius_for(area);
    if (stored == 0) return r0;
    const float s = r0 / 8;
    return radius_for(std::min(area, double(backend.occupied_cells(caustic, s)) * s * s));
}

// The whole scene: photons traced by trace_photons, one global and one caustic map, camera
// passes over tiles (oneTBB).
class SceneBackend final : public PhotonBackend {
public:
    SceneBackend(const scene::Scene& scene, const RenderOptions& opt) : m_scene(scene), m_opt(opt) {}

    photon::PassPhotons trace(const photon::PhotonKernels& kernels) override {
        photon::PhotonTraceResult tr = photon::trace_photons(m_scene, kernels);
        m_global = std::move(tr.global);
        m_caustic = std::move(tr.caustic);
        return {m_global.size(), m_caustic.size(), tr.rejected, tr.rays, tr.trace_s};
    }
    uint64_t occupied_cells(bool caustic, float s) override {
        std::vector<uint64_t> keys;
        photon::append_cell_keys(caustic ? m_caustic : m_global, s, keys);
        std::sort(keys.begin(), keys.end());
        return static_cast<uint64_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
    }
    void build_maps(const MapSettings& m) override {
        m_global_map = PhotonMap(std::move(m_global), m.global_radius);
        m_caustic_map = PhotonMap(m.caustic ? std::move(m_caustic) : std::vector<Photon>{}, m.caustic_radius);
        m_global.clear();
        m_caustic.clear();
    }
    uint64_t map_bytes() override { return m_global_map.memory_bytes() + m_caustic_map.memory_bytes(); }
    void camera_pass(const Kernels& kernels, const MapKernels& mk, int sample_begin, int samples,
                     const std::function<void(double)>& progress) override;
    void counters(KernelCounters& k, MapCounters& m) override {
        k = {};
        m = {};
        for (const auto& s : m_scratch) {
            k += s.kc;
            m += s.mc;
        }
    }

private:
    struct Scratch : WavefrontScratch {
        KernelCounters kc;
        MapCounters mc;
    };
    void run_tile(const Kernels& kernels, const MapKernels& mk, const MapSet& maps, int x0, int y0, int x1, int y1,
                  int sample_begin, int samples, Scratch& s) const;

    const scene::Scene& m_scene;
    const RenderOptions& m_opt;
    std::vector<Photon> m_global, m_caustic;
    PhotonMap m_global_map, m_caustic_map;
    tbb::enumerable_thread_specific<Scratch> m_scratch;
};

void SceneBackend::run_tile(const Kernels& kernels, const MapKernels& mk, const MapSet& maps, int x0, int y0, int x1,
                            int y1, int sample_begin, int samples, Scratch& s) const {
    s.paths.clear();
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int k = 0; k < samples; ++k)
                s.paths.push_back(mk.camera_path(static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                                                 static_cast<uint32_t>(sample_begin + k)));
    s.kc.camera_rays += s.paths.size();
    trace_wavefront_in_scene(kernels, s, s.kc,
                             [&](const PathState& ps, const scene::SurfacePoint* sp, float t, std::vector<PathState>& shadows,
                                 std::vector<PathState>& next) { mk.step(ps, sp, t, maps, shadows, next, s.kc, s.mc); });
}

void SceneBackend::camera_pass(const Kernels& kernels, const MapKernels& mk, int sample_begin, int samples,
                               const std::function<void(double)>& progress) {
    const MapSet maps{m_global_map.empty() ? nullptr : &m_global_map, m_caustic_map.empty() ? nullptr : &m_caustic_map};
    const auto& cam = m_scene.camera;
    const int ts = std::max(1, m_opt.tile_size);
    const int tx = (cam.width + ts - 1) / ts, ty = (cam.height + ts - 1) / ts;
    std::atomic<int> done{0};
    std::mutex pm;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tx * ty, 1),
        [&](const tbb::blocked_range<int>& r) {
            Scratch& s = m_scratch.local();
            for (int t = r.begin(); t != r.end(); ++t) {
                const int x0 = (t % tx) * ts, y0 = (t / tx) * ts;
                run_tile(kernels, mk, maps, x0, y0, std::min(x0 + ts, cam.width), std::min(y0 + ts, cam.height),
                         sample_begin, samples, s);
                const int d = ++done;
                if (!progress) continue;
                std::unique_lock<std::mutex> lock(pm, std::try_to_lock);
                if (lock.owns_lock()) progress(double(d) / (tx * ty));
            }
        },
        tbb::simple_partitioner());
}

std::string clock_text(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%d:%02d", int(s) / 60, int(s) % 60);
    return buf;
}

std::unique_ptr<Film> make_film(const scene::Scene& scene, double reference, const RenderOptions& opt) {
    return std::make_unique<Film>(scene.camera.width, scene.camera.height, reference, spectral::Observer::cie1931(),
                                  scene.settings.wavelengths, opt.spectral_bins);
}

// The final image of `passes` one-sample passes accumulated in `acc` (reference `ref`): a film
// whose quantum is spp / passes times acc's, so that xyz(settings.spp) is the mean of the passes
// (Film::merge adds the raw fixed-point accumulators).
std::unique_ptr<Film> normalised(const scene::Scene& scene, const Film& acc, double ref, int passes, const RenderOptions& opt) {
    auto f = make_film(scene, ref * scene.settings.spp / passes, opt);
    f->merge(acc);
    return f;
}

void record_camera_counters(PhotonBackend& backend, RenderStats& stats, uint64_t photon_rays, uint64_t* lookups) {
    KernelCounters kc;
    MapCounters mc;
    backend.counters(kc, mc);
    kc.deposits += mc.deposits;
    kc.invalid_samples += mc.invalid_samples;
    record_counters(kc, stats);
    stats.continuation_rays += mc.gather_rays;
    stats.rays = stats.camera_rays + stats.continuation_rays + stats.shadow_rays + photon_rays;
    *lookups = mc.lookups;
}

std::unique_ptr<Film> render_photon(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                                    PhotonBackend& backend) {
    const auto& ps = scene.settings.photon;
    const double t0 = now_s();
    const double ref = scene.reference_luminance();
    auto film = make_film(scene, ref, opt);
    const Kernels kernels(scene, *film, /*direct=*/true);
    const photon::PhotonEmitter emitter(scene);

    const bool fg = ps.final_gather_rays > 0;
    photon::PhotonTraceOptions to;
    to.pass = 0;
    to.photons = ps.photons;
    to.max_depth = scene.settings.max_depth;
    to.global_flags = fg ? (photon::kPhotonDirect | photon::kPhotonCaustic | photon::kPhotonIndirect) : photon::kPhotonIndirect;
    to.caustic_map = true;
    const photon::PassPhotons tr = backend.trace(photon::PhotonKernels(scene, emitter, to));

    const float r_auto = auto_radius(scene, backend, false, tr.stored_global);
    const float rg = ps.gather_radius_m > 0 ? ps.gather_radius_m : r_auto;
    float rc = ps.caustic_radius_m > 0 ? ps.caustic_radius_m : rg;
    // The caustic map's own automatic radius when it has photons but no radius was given.
    if (ps.caustic_radius_m <= 0 && ps.gather_radius_m <= 0 && tr.stored_caustic > 0)
        rc = std::min(rg, auto_radius(scene, backend, true, tr.stored_caustic));
    MapSettings ms;
    ms.pass = 0;
    ms.knn = ps.knn;
    ms.global_radius = rg;
    ms.global_mask = to.global_flags;
    ms.fg_rays = ps.final_gather_rays;
    ms.caustic_radius = rc;
    ms.caustic = tr.stored_caustic > 0;
    const double tb = now_s();
    backend.build_maps(ms);
    const double build_s = now_s() - tb;

    const MapKernels mk(scene, kernels, *film, ms);
    const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    double last = 0;
    const double tc = now_s();
    backend.camera_pass(kernels, mk, 0, scene.settings.spp, [&](double f) {
        const double t = now_s();
        if (opt.on_progress && (t - last > 0.25 || f >= 1.0)) {
            last = t;
            opt.on_progress({f, t - t0, tr.rays});
        }
    });
    backend.share_pass_film(*film);
    const double camera_s = now_s() - tc;
    uint64_t lookups = 0;
    record_camera_counters(backend, stats, tr.rays, &lookups);
    stats.samples = uint64_t(scene.camera.width) * scene.camera.height * scene.settings.spp;
    stats.phase_s["photons"] = tr.trace_s;
    stats.phase_s["photon_map"] = build_s;
    stats.phase_s["trace"] = camera_s;
    const double total_s = now_s() - t0;
    stats.mrays_per_s = total_s > 0 ? stats.rays / total_s / 1e6 : 0;
    stats.threads = threads;
    stats.film_bytes = static_cast<int64_t>(film->memory_bytes());
    stats.film_overflow = film->overflowed();
    auto& x = stats.extra;
    x["photons_shot"] = ps.photons;
    x["photons_rejected"] = tr.rejected;
    x["photons_stored_global"] = tr.stored_global;
    x["photons_stored_caustic"] = tr.stored_caustic;
    x["photons_per_s"] = tr.trace_s > 0 ? ps.photons / tr.trace_s : 0.0;
    x["photon_rays"] = tr.rays;
    x["map_build_s"] = build_s;
    x["map_bytes"] = backend.map_bytes();
    x["gather_radius_m"] = rg;
    x["caustic_radius_m"] = rc;
    x["final_gather_rays"] = ps.final_gather_rays;
    x["gather_rays"] = stats.continuation_rays;
    x["photon_lookups"] = lookups;
    x["passes"] = 1;
    return film;
}

std::unique_ptr<Film> render_sppm(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                                  PhotonBackend& backend) {
    const auto& ps = scene.settings.photon;
    const auto& cam = scene.camera;
    const double t0 = now_s();
    const double ref = scene.reference_luminance();
    const photon::PhotonEmitter emitter(scene);
    // Stopping rules: any that is set; none set: --spp passes.
    const bool rule_set = ps.passes > 0 || ps.time_limit_s > 0 || ps.noise_target > 0;
    const int max_passes = ps.passes > 0 ? ps.passes : (rule_set ? 1000000 : std::max(1, scene.settings.spp));
    constexpr int kMinNoisePasses = 4;

    const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));

    auto acc = make_film(scene, ref, opt);
    const size_t npx = size_t(cam.width) * cam.height;
    std::vector<double> s1(npx, 0.0), s2(npx, 0.0);
    float r1 = ps.gather_radius_m;
    double noise = NAN, photon_s = 0, build_s = 0, camera_s = 0;
    uint64_t shot = 0, stored = 0, photon_rays = 0, map_bytes_max = 0;
    int pass = 0;
    float radius = 0;
    while (pass < max_passes) {
        photon::PhotonTraceOptions to;
        to.pass = static_cast<uint32_t>(pass);
        to.photons = ps.photons;
        to.max_depth = scene.settings.max_depth;
        to.global_flags = photon::kPhotonCaustic | photon::kPhotonIndirect;  // direct light: NEE
        const photon::PassPhotons tr = backend.trace(photon::PhotonKernels(scene, emitter, to));
        photon_s += tr.trace_s;
        shot += ps.photons;
        stored += tr.stored_global;
        photon_rays += tr.rays;
        if (pass == 0 && !(r1 > 0)) r1 = auto_radius(scene, backend, false, tr.stored_global);
        radius = static_cast<float>(photon::sppm_radius(r1, ps.alpha, pass));
        MapSettings ms;
        ms.pass = static_cast<uint32_t>(pass);
        ms.knn = ps.knn;
        ms.global_radius = radius;
        ms.global_mask = to.global_flags;
        const double tb = now_s();
        backend.build_maps(ms);
        build_s += now_s() - tb;
        map_bytes_max = std::max<uint64_t>(map_bytes_max, backend.map_bytes());

        auto pf = make_film(scene, ref, opt);
        const Kernels kernels(scene, *pf, /*direct=*/true);
        const MapKernels mk(scene, kernels, *pf, ms);
        const double tc = now_s();
        backend.camera_pass(kernels, mk, pass, 1, {});
        camera_s += now_s() - tc;
        backend.share_pass_film(*pf);
        acc->merge(*pf);
        ++pass;

        // Noise: variance across passes of each pixel's luminance (docs/photon-mapping.md).
        const ImageF img = pf->xyz(1);
        for (size_t i = 0; i < npx; ++i) {
            const double y = img.data[3 * i + 1];
            s1[i] += y;
            s2[i] += y * y;
        }
        noise = photon::relative_standard_error(s1, s2, pass);
        const double elapsed = now_s() - t0;
        if (opt.on_progress) {
            std::fprintf(stderr, "\rvitrail: sppm pass %d  photons %.3g  radius %.3g m  noise %.4f  elapsed %s   ", pass,
                         double(shot), radius, noise, clock_text(elapsed).c_str());
            std::fflush(stderr);
        }
        if (opt.on_intermediate && ps.write_every > 0 && pass % ps.write_every == 0 && pass < max_passes)
            opt.on_intermediate(*normalised(scene, *acc, ref, pass, opt), pass);
        bool stop = ps.time_limit_s > 0 && elapsed >= ps.time_limit_s;
        if (ps.noise_target > 0 && pass >= kMinNoisePasses && std::isfinite(noise) && noise <= ps.noise_target) stop = true;
        if (pass < max_passes && backend.agree(stop)) break;
    }
    if (opt.on_progress) std::fprintf(stderr, "\n");

    auto film = normalised(scene, *acc, ref, pass, opt);
    uint64_t lookups = 0;
    record_camera_counters(backend, stats, photon_rays, &lookups);
    stats.samples = uint64_t(npx) * pass;
    stats.phase_s["photons"] = photon_s;
    stats.phase_s["photon_map"] = build_s;
    stats.phase_s["trace"] = camera_s;
    const double total_s = now_s() - t0;
    stats.mrays_per_s = total_s > 0 ? stats.rays / total_s / 1e6 : 0;
    stats.threads = threads;
    stats.film_bytes = static_cast<int64_t>(film->memory_bytes() * 2);
    stats.film_overflow = film->overflowed() || acc->overflowed();
    auto& x = stats.extra;
    x["photons_shot"] = shot;
    x["photons_stored_global"] = stored;
    x["photons_stored_caustic"] = 0;
    x["photons_per_s"] = photon_s > 0 ? shot / photon_s : 0.0;
    x["photon_rays"] = photon_rays;
    x["map_build_s"] = build_s;
    x["map_bytes"] = map_bytes_max;
    x["passes"] = pass;
    x["initial_radius_m"] = r1;
    x["final_radius_m"] = radius;
    x["alpha"] = ps.alpha;
    x["photon_lookups"] = lookups;
    if (std::isfinite(noise)) x["noise_estimate"] = noise;
    return film;
}

}  // namespace

namespace photon {

void check_photon_settings(const scene::Scene& scene) {
    const auto& ps = scene.settings.photon;
    if (ps.photons < 1) input_error("--photons: {} must be >= 1", ps.photons);
    if (!(ps.gather_radius_m >= 0) || !(ps.caustic_radius_m >= 0))
        input_error("--gather-radius / --caustic-radius: must be >= 0 (0: automatic)");
    if (!(ps.alpha > 0 && ps.alpha < 1)) input_error("--alpha: {} must be in (0, 1)", ps.alpha);
}

std::unique_ptr<Film> render_photon_with(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats,
                                         PhotonBackend& backend) {
    check_photon_settings(scene);
    if (scene.settings.integrator == scene::IntegratorKind::Photon) return render_photon(scene, options, stats, backend);
    return render_sppm(scene, options, stats, backend);
}

}  // namespace photon

std::unique_ptr<Film> render_photon_image(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats) {
    SceneBackend backend(scene, options);
    return photon::render_photon_with(scene, options, stats, backend);
}

}  // namespace vitrail::render
