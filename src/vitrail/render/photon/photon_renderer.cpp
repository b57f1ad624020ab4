#include "vitrail/render/photon/photon_renderer.h"

#include <algorithm>
#include <cmath>

#include "vitrail/core/error.h"
#include "vitrail/render/driver.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/noise.h"
#include "vitrail/render/photon/photon_file.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::render::photon {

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

namespace {

constexpr float kTargetPhotonsPerEstimate = 40.0f;

// A radius that puts about kTargetPhotonsPerEstimate photons of one wavelength group in a disk,
// were the stored photons spread evenly over the surfaces they reached: in a closed building
// only the interior receives photons, so the area is that of the cubes of side r0 / 8 they
// occupy when it is smaller than the non-specular area.
float auto_radius(const scene::Scene& scene, Backend& backend, bool caustic, uint64_t stored) {
    const float diag = std::max(length(scene.bounds.diagonal()), 1e-3f);
    const double per_group = std::max<double>(1.0, double(stored) / kWavelengthGroups);
    auto radius_for = [&](double a) {
        return std::clamp(static_cast<float>(std::sqrt(kTargetPhotonsPerEstimate * a / (kPiD * per_group))),
                          1e-4f * diag, 0.05f * diag);
    };
    const double area = backend.non_specular_area_m2();
    const float r0 = radius_for(area);
    if (stored == 0) return r0;
    const float s = r0 / 8;
    return radius_for(std::min(area, double(backend.occupied_cells(caustic, s)) * s * s));
}

}  // namespace

std::unique_ptr<Film> render_photon(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                                    Backend& backend) {
    check_photon_settings(scene);
    const auto& ps = scene.settings.photon;
    ProgressReporter progress(opt, backend);
    auto film = make_film(scene, opt, scene.reference_luminance());
    const Kernels kernels(scene, *film, /*direct=*/true);
    const bool fg = ps.final_gather_rays > 0;
    const PhotonEmitter emitter(scene, backend.traced_prims(), /*outside_lines=*/!fg);

    PhotonTraceOptions to;
    to.pass = 0;
    to.photons = ps.photons;
    to.max_depth = scene.settings.max_depth;
    to.global_flags = fg ? (kPhotonDirect | kPhotonCaustic | kPhotonIndirect) : kPhotonIndirect;
    // A gather ray's end is the camera path's second vertex: its photons may have one scattering
    // vertex less than max_depth for the whole path to stay within max_depth.
    to.global_max_depth = fg ? std::max(1, scene.settings.max_depth - 1) : 0;
    to.caustic_map = true;
    // Traced, or read from a --load-photons file (and written to --save-photons): photon_file.h.
    const PassPhotons tr = photon_pass(scene, opt, backend, PhotonKernels(scene, emitter, to), stats);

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
    const double tc = now_s();
    // Resumed from a checkpoint: the photons and maps above are traced again from the seed (the
    // same bit for bit), the camera rounds go on from the checkpoint's samples.
    // (The film comes back normalised, the samples taken in stats.)
    camera_rounds_checkpointed(scene, opt, backend, RecordKernels{&kernels, &mk}, *film, progress, tr.rays, stats);
    const double camera_s = now_s() - tc;
    uint64_t lookups = 0;
    record_pass_counters(backend, stats, tr.rays, &lookups);
    stats.phase_s["photons"] = tr.trace_s;
    stats.phase_s["photon_map"] = build_s;
    stats.phase_s["trace"] = camera_s;
    const double total_s = progress.elapsed_s();
    stats.mrays_per_s = total_s > 0 ? stats.rays / total_s / 1e6 : 0;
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
    progress.report({1.0, 0, stats.rays}, true);
    return film;
}

std::unique_ptr<Film> render_sppm(const scene::Scene& scene, const RenderOptions& opt, RenderStats& stats,
                                  Backend& backend) {
    check_photon_settings(scene);
    const auto& ps = scene.settings.photon;
    const auto& cam = scene.camera;
    const int spp = scene.settings.spp;
    ProgressReporter progress(opt, backend);
    const bool writes = backend.writes_image();
    const double ref = scene.reference_luminance();
    const PhotonEmitter emitter(scene, backend.traced_prims());
    // Stopping rules: any that is set; none set: --spp passes.
    const bool rule_set = ps.passes > 0 || ps.time_limit_s > 0 || ps.noise_target > 0;
    const int max_passes = ps.passes > 0 ? ps.passes : (rule_set ? 1000000 : std::max(1, spp));
    constexpr int kMinNoisePasses = 4;

    // The sum of the passes' images; each pass image is read as one sample per pixel.
    auto acc = make_film(scene, opt, ref);
    const size_t npx = size_t(cam.width) * cam.height;
    std::vector<double> s1(npx, 0.0), s2(npx, 0.0);
    float r1 = ps.gather_radius_m;
    double noise = NAN, photon_s = 0, build_s = 0, camera_s = 0;
    uint64_t shot = 0, stored = 0, photon_rays = 0, map_bytes_max = 0;
    int pass = 0;
    float radius = 0;
    // Resumed from a checkpoint: the sums, statistics and counters of the passes done; the
    // passes that follow are those of an uninterrupted render (each pass's photons and camera
    // samples depend on the pass index only).
    double elapsed_before = 0;
    if (opt.resume) {
        const CheckpointState& cs = *opt.resume;
        check_resume_state(cs, scene, *acc);
        if (cs.s1.size() != npx || cs.s2.size() != npx) input_error("checkpoint: it holds no sppm statistics");
        acc->add_raw_accumulators(cs.film);  // every rank holds the whole sum (shared per pass)
        s1 = cs.s1;
        s2 = cs.s2;
        pass = std::min(cs.samples_done, max_passes);
        r1 = static_cast<float>(cs.initial_radius_m);
        shot = cs.photons_shot;
        stored = cs.photons_stored;
        photon_rays = cs.photon_rays;
        elapsed_before = cs.elapsed_s;
        if (pass > 0) radius = static_cast<float>(sppm_radius(r1, ps.alpha, pass - 1));
    }
    CheckpointClock clock(opt, backend);
    auto sppm_state = [&] {
        CheckpointState cs;
        cs.integrator = scene::to_string(scene.settings.integrator);
        cs.width = cam.width;
        cs.height = cam.height;
        cs.spectral_bins = acc->spectral_bins();
        cs.spp = spp;
        cs.samples_done = pass;
        cs.film = acc->raw_accumulators();
        cs.s1 = s1;
        cs.s2 = s2;
        cs.initial_radius_m = r1;
        cs.photons_shot = shot;
        cs.photons_stored = stored;
        cs.photon_rays = photon_rays;
        cs.elapsed_s = elapsed_before + progress.elapsed_s();
        return cs;
    };
    while (pass < max_passes) {
        PhotonTraceOptions to;
        to.pass = static_cast<uint32_t>(pass);
        to.photons = ps.photons;
        to.max_depth = scene.settings.max_depth;
        to.global_flags = kPhotonCaustic | kPhotonIndirect;  // direct light: NEE
        const PassPhotons tr = backend.trace_photons(PhotonKernels(scene, emitter, to));
        photon_s += tr.trace_s;
        shot += ps.photons;
        stored += tr.stored_global;
        photon_rays += tr.rays;
        if (pass == 0 && !(r1 > 0)) r1 = auto_radius(scene, backend, false, tr.stored_global);
        radius = static_cast<float>(sppm_radius(r1, ps.alpha, pass));
        MapSettings ms;
        ms.pass = static_cast<uint32_t>(pass);
        ms.knn = ps.knn;
        ms.global_radius = radius;
        ms.global_mask = to.global_flags;
        const double tb = now_s();
        backend.build_maps(ms);
        build_s += now_s() - tb;
        map_bytes_max = std::max<uint64_t>(map_bytes_max, backend.map_bytes());

        auto pass_film = make_film(scene, opt, ref);
        const Kernels kernels(scene, *pass_film, /*direct=*/true);
        const MapKernels mk(scene, kernels, *pass_film, ms);
        const double tc = now_s();
        backend.camera_pass(RecordKernels{&kernels, &mk}, pass, 1, {});
        camera_s += now_s() - tc;
        backend.share_film(*pass_film);
        acc->merge(*pass_film);
        ++pass;

        // Noise: variance across passes of each pixel's luminance (docs/photon-mapping.md).
        const ImageF img = pass_film->xyz(1);
        for (size_t i = 0; i < npx; ++i) {
            const double y = img.data[3 * i + 1];
            s1[i] += y;
            s2[i] += y * y;
        }
        noise = relative_standard_error(s1, s2, pass);
        const double elapsed = elapsed_before + progress.elapsed_s();
        double fraction = double(pass) / max_passes;
        if (ps.time_limit_s > 0) fraction = std::max(fraction, std::min(1.0, elapsed / ps.time_limit_s));
        Progress p{fraction, 0, photon_rays, pass, shot, radius, noise};
        progress.report(p, true);
        if (writes && opt.on_intermediate && ps.write_every > 0 && pass % ps.write_every == 0 && pass < max_passes) {
            acc->set_samples_done(pass, spp);
            opt.on_intermediate(*acc, pass);
            acc->set_samples_done(spp, spp);
        }
        bool stop = ps.time_limit_s > 0 && elapsed >= ps.time_limit_s;
        if (ps.noise_target > 0 && pass >= kMinNoisePasses && std::isfinite(noise) && noise <= ps.noise_target)
            stop = true;
        // The stopping rules first: a render that is done is not "interrupted" (nor checkpointed
        // to go on past where it ends).
        if (pass < max_passes && (backend.agree(stop) || poll_interrupt(backend, stats))) break;
        if (pass < max_passes && clock.due()) clock.write(sppm_state());
    }
    if (stats.interrupted && clock.enabled()) clock.write(sppm_state());

    acc->set_samples_done(pass, spp);
    uint64_t lookups = 0;
    record_pass_counters(backend, stats, photon_rays, &lookups);
    stats.samples = uint64_t(npx) * pass;
    stats.samples_done = pass;
    stats.samples_planned = ps.passes > 0 ? ps.passes : (rule_set ? pass : max_passes);
    stats.phase_s["photons"] = photon_s;
    stats.phase_s["photon_map"] = build_s;
    stats.phase_s["trace"] = camera_s;
    const double total_s = progress.elapsed_s();
    stats.mrays_per_s = total_s > 0 ? stats.rays / total_s / 1e6 : 0;
    stats.film_bytes = static_cast<int64_t>(acc->memory_bytes() * 2);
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
    if (opt.on_error_map && writes) {
        // The pass variance of each pixel's mean, as the noise estimate above (0: one pass).
        std::vector<double> var(npx, 0.0);
        double mean = 0;
        for (size_t i = 0; i < npx && pass > 0; ++i) {
            const double m = s1[i] / pass;
            if (pass > 1) var[i] = std::max(0.0, (s2[i] - pass * m * m) / (pass - 1)) / pass;
            mean += m / double(npx);
        }
        opt.on_error_map(error_map(var, mean, std::vector<uint32_t>(npx, uint32_t(pass)), cam.width, cam.height));
    }
    return acc;
}

void check_photon_settings(const scene::Scene& scene) {
    const auto& ps = scene.settings.photon;
    if (ps.photons < 1) input_error("--photons: {} must be >= 1", ps.photons);
    if (!(ps.gather_radius_m >= 0) || !(ps.caustic_radius_m >= 0))
        input_error("--gather-radius / --caustic-radius: must be >= 0 (0: automatic)");
    if (!(ps.alpha > 0 && ps.alpha < 1)) input_error("--alpha: {} must be in (0, 1)", ps.alpha);
}

}  // namespace vitrail::render::photon
