// vitrail render [SCENE] [-o OUT.png|OUT.exr] [options]: renders a scene (the built-in nave by
// default) to an image. Scene settings are the defaults; options override them.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "cli_util.h"
#include "render_checkpoint.h"
#include "render_photon_file.h"
#include "render_options.h"
#include "commands.h"
#include "light_options.h"
#include "output.h"
#include "render_region.h"
#include "scene_arg.h"
#include "sequence.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/io/image_io.h"
#include "vitrail/render/renderer.h"
#include "vitrail/sun/time.h"

namespace vitrail::app {
namespace {

struct RenderArgs {
    std::string scene;
    std::string output = "nave.png";
    std::optional<int> spp, width, height, max_depth;
    int threads = 0;
    std::optional<uint64_t> seed;
    std::string integrator;
    std::string eye, look_at, up;
    std::optional<float> fov;
    std::string pixel_sampling;  // jitter | corner; empty: the scene's camera's
    bool quiet = false;
    std::string stats_file;
    std::string error_map;  // --error-map FILE.exr (render/noise.h error_map)
    std::string up_axis = "y";
    int bays = 6;
    std::string wavelengths;
    std::string time;                     // --time ISO8601
    std::vector<std::string> time_range;  // --time-range START END STEP
    OutputArgs out;
    SequenceArgs sequence;
    PhotonArgs photon;
    DomainArgs ddm;
    CheckpointArgs checkpoint;  // --checkpoint, --checkpoint-every, --resume (render_checkpoint.h)
    RegionArgs region;  // --crop, --spectrophotometer (render_region.h)
    LightArgs light;  // light_options.h
    PhotonFileArgs photon_file;  // --save-photons, --load-photons (render_photon_file.h)
};

void check_output_path(const std::string& path, const char* option) {
    const auto p = std::filesystem::path(path);
    const auto parent = p.parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
        input_error("{} {}: folder '{}' does not exist", option, path, parent.string());
    check_output_file(path, option);  // output.h: not a folder, folder writable
}

sun::CivilTime parse_time_option(const std::string& text, sun::Calendar calendar, const char* option) {
    try {
        return sun::parse_iso8601(text, calendar);
    } catch (const InputError& e) {
        input_error("{}: {}", option, e.what());
    }
}

// "90s", "30m", "1.5h", "1d" -> seconds.
double parse_duration_s(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    const std::string unit = end ? std::string(end) : "";
    double k = 0;
    if (unit == "s")
        k = 1;
    else if (unit == "m" || unit == "min")
        k = 60;
    else if (unit == "h")
        k = 3600;
    else if (unit == "d")
        k = 86400;
    if (text.empty() || k == 0 || !(v > 0) || !std::isfinite(v))
        input_error("--time-range STEP: expected a positive duration such as 90s, 30m, 1h, got '{}'", text);
    return v * k;
}

// nave.png, frame 7 -> nave_0007.png
// After a render stopped by signal N: one line saying what was written, and 128 + N.
int interrupted_exit(const render::RenderStats& stats, const std::string& path, scene::IntegratorKind integrator,
                     const std::string& checkpoint = {}) {
    const char* unit = integrator == scene::IntegratorKind::Sppm ? "passes" : "samples";
    if (!path.empty() && !checkpoint.empty())
        std::fprintf(stderr,
                     "vitrail: interrupted by signal %d: wrote the image of %d of %d %s to %s and a checkpoint to %s "
                     "(vitrail render --resume %s goes on)\n",
                     stats.signal, stats.samples_done, stats.samples_planned, unit, path.c_str(), checkpoint.c_str(),
                     checkpoint.c_str());
    else if (!path.empty())
        std::fprintf(stderr, "vitrail: interrupted by signal %d: wrote the image of %d of %d %s to %s\n", stats.signal,
                     stats.samples_done, stats.samples_planned, unit, path.c_str());
    return 128 + stats.signal;
}

// The exit code: 0, or 128 + N after an interruption by signal N (the image so far is written).
int run_render(const RenderArgs& a) {
    log::set_quiet(a.quiet);
    const double t_start = render::now_s();
    // Validate everything that can be validated before the (possibly long) render.
    const OutputKind kind = output_kind(a.output);
    check_output_path(a.output, "-o");
    if (!a.stats_file.empty()) check_output_path(a.stats_file, "--stats");
    if (!a.error_map.empty()) {
        if (output_kind(a.error_map, "--error-map") != OutputKind::Exr)
            input_error("--error-map {}: must be an .exr file", a.error_map);
        check_output_path(a.error_map, "--error-map");
    }
    validate_output_args(a.out, kind);
    validate_sequence_args(a.sequence, a.out, a.output, !a.time_range.empty());
    if (a.up_axis != "y" && a.up_axis != "z") input_error("--up: expected y or z, got '{}'", a.up_axis);
    if (!a.pixel_sampling.empty() && a.pixel_sampling != "jitter" && a.pixel_sampling != "corner")
        input_error("--pixel-sampling: expected jitter or corner, got '{}'", a.pixel_sampling);
    const double checkpoint_every_s = check_checkpoint_args(a.checkpoint, a.output, !a.time_range.empty());

    SceneArgOptions so;
    so.up_axis = a.up_axis[0];
    so.bays = a.bays;
    scene::Scene scene = load_render_scene(a.scene, so, a.ddm);
    apply_light_args(a.light, scene, is_partition_folder(a.scene));
    const double t_loaded = render::now_s();

    auto& st = scene.settings;
    if (a.spp) {
        if (*a.spp < 1 || *a.spp > (1 << 20)) input_error("--spp: {} is outside [1, 1048576]", *a.spp);
        st.spp = *a.spp;
    }
    if (a.max_depth) {
        if (*a.max_depth < 1 || *a.max_depth > 1000) input_error("--max-depth: {} is outside [1, 1000]", *a.max_depth);
        st.max_depth = *a.max_depth;
    }
    if (a.seed) st.seed = *a.seed;
    if (!a.integrator.empty() && !scene::integrator_from_string(a.integrator, st.integrator))
        input_error("--integrator: unknown integrator '{}' (direct, path, photon, sppm)", a.integrator);
    apply_photon_args(a.photon, st.photon);
    // A stopping rule without --spp: direct, path and photon render up to kRuleMaxSpp samples
    // per pixel (at most 1e12 samples in all); --spp sets the maximum (docs/architecture.md,
    // "Noise and adaptive sampling"). sppm's passes do not depend on spp then.
    constexpr int kRuleMaxSpp = 65536;
    const bool stopping_rule = st.photon.time_limit_s > 0 || st.photon.noise_target > 0;
    if (!a.wavelengths.empty()) {
        float lo = 0, hi = 0;
        if (std::sscanf(a.wavelengths.c_str(), "%f,%f", &lo, &hi) != 2 || !(lo >= 200 && hi <= 2500 && lo < hi))
            input_error("--wavelengths: expected MIN,MAX in nm with 200 <= MIN < MAX <= 2500, got '{}'", a.wavelengths);
        st.wavelengths = {lo, hi};
    }
    auto& cam = scene.camera;
    if (a.width) {
        if (*a.width < 1 || *a.width > 16384) input_error("--width: {} is outside [1, 16384]", *a.width);
        cam.width = *a.width;
    }
    if (a.height) {
        if (*a.height < 1 || *a.height > 16384) input_error("--height: {} is outside [1, 16384]", *a.height);
        cam.height = *a.height;
    }
    if (static_cast<int64_t>(cam.width) * cam.height > (int64_t(1) << 27))
        input_error("--width x --height: {} x {} pixels is too large (at most 134 Mpixel)", cam.width, cam.height);
    if (!a.eye.empty()) cam.eye = parse_vec3(a.eye, "--camera-eye");
    if (!a.look_at.empty()) cam.look_at = parse_vec3(a.look_at, "--camera-look-at");
    if (!a.up.empty()) cam.up = parse_vec3(a.up, "--camera-up");
    if (a.fov) cam.fov_deg = *a.fov;
    if (!a.pixel_sampling.empty())
        cam.pixel_sampling = a.pixel_sampling == "corner" ? scene::PixelSampling::Corner : scene::PixelSampling::Jitter;
    if (const char* why = cam.prepare(); *why) input_error("camera: {}", why);
    apply_crop(a.region, cam);
    if (a.out.crop_frame && a.region.crop.empty()) input_error("--crop-frame: give the rectangle with --crop");
    if (stopping_rule && !a.spp)
        st.spp = static_cast<int>(std::clamp(1e12 / (double(cam.width) * cam.height), 1.0, double(kRuleMaxSpp)));
    if (!a.error_map.empty() && st.spp < 2 && st.integrator != scene::IntegratorKind::Sppm)
        input_error("--error-map: the estimate compares two halves of each pixel's samples: needs --spp 2 or more");
    if (!a.error_map.empty() && !a.time_range.empty())
        input_error("--error-map: not with an image sequence (--time-range)");
    if (static_cast<double>(st.spp) * cam.width * cam.height > 1e12)
        input_error("--spp: {} samples per pixel at {} x {} is more than 1e12 samples", st.spp, cam.width, cam.height);

    // The sun's time: --time for one image, --time-range for a sequence of frames sharing one
    // set-up (geometry, acceleration structure and materials are loaded once).
    std::vector<double> frame_jds;
    int utc_offset = 0;
    sun::Calendar calendar = scene.sun_input ? scene.sun_input->calendar : sun::Calendar::Auto;
    if (!a.time.empty() || !a.time_range.empty()) {
        if (!scene.sun_input) input_error("--time: the scene has no \"sun\" entry (date, hour and place) to move");
        if (!a.time.empty() && !a.time_range.empty()) input_error("--time and --time-range: give one of them");
    }
    if (!a.time.empty()) {
        const auto t = parse_time_option(a.time, calendar, "--time");
        utc_offset = t.utc_offset_min;
        frame_jds.push_back(sun::julian_day_ut(t, calendar));
    }
    if (!a.time_range.empty()) {
        const auto t0 = parse_time_option(a.time_range[0], calendar, "--time-range START");
        const auto t1 = parse_time_option(a.time_range[1], calendar, "--time-range END");
        const double step_days = parse_duration_s(a.time_range[2]) / 86400.0;
        const double jd0 = sun::julian_day_ut(t0, calendar), jd1 = sun::julian_day_ut(t1, calendar);
        if (jd1 < jd0) input_error("--time-range: END is before START");
        if ((jd1 - jd0) / step_days > 10000) input_error("--time-range: more than 10000 frames");
        utc_offset = t0.utc_offset_min;
        for (double jd = jd0; jd <= jd1 + 1e-9; jd += step_days) frame_jds.push_back(jd);
    }

    render::RenderOptions ro;
    ro.threads = a.threads;
    ro.spectral_bins = spectro_film_bins(a.region, cam, spectral_bins_for(a.out, kind));
    ro.observer = observer_kind(a.out, scene);
    setup_photon_files(ro, a.photon_file, a.scene, scene, a.ddm, a.output, frame_jds.size() > 1);
    if (!a.quiet) {
        ro.on_progress = [](const render::Progress& p) { print_progress(p); };
    }
    if (frame_jds.size() > 1 && !a.region.spectro_rect.empty())
        input_error("--spectrophotometer: not with an image sequence (--time-range); render one --time");
    if (frame_jds.size() > 1 && a.out.crop_frame)
        input_error("--crop-frame: not with an image sequence (--time-range); render one --time");
    if (frame_jds.size() > 1) {
        std::vector<SequenceFrame> frames;
        for (double jd : frame_jds) frames.push_back({sun::format_iso8601(jd, utc_offset, calendar)});
        const RenderFrame render_frame = [&](size_t f, render::RenderStats& fs) {
            scene.set_sun_time(sun::parse_iso8601(frames[f].iso_time, calendar));
            auto film = render_with_domains(scene, ro, a.ddm, fs);
            if (film) write_light_outputs(a.light, scene, a.threads, static_cast<long>(f));
            return film;
        };
        const SequenceResult r = render_sequence(frames, render_frame, scene, a.output, kind, a.out, a.sequence);
        if (r.interrupted) return interrupted_exit(r.stats, r.last_written, st.integrator);
        return 0;
    }
    if (frame_jds.size() == 1)
        scene.set_sun_time(sun::parse_iso8601(sun::format_iso8601(frame_jds[0], utc_offset, calendar), calendar));

    if (st.photon.write_every > 0) {
        // sppm: an intermediate image every K passes, next to the output (OUT_pass0008.png ...).
        ro.on_intermediate = [&](const render::Film& f, int pass) {
            const std::filesystem::path p(a.output);
            const std::string path =
                (p.parent_path() / fmt::format("{}_pass{:04}{}", p.stem().string(), pass, p.extension().string()))
                    .string();
            write_outputs(path, kind, f, scene, a.out);
        };
    }
    if (!a.error_map.empty())
        ro.on_error_map = [&](const ImageF& map) { io::write_exr(a.error_map, map, {"error", "spp"}); };
    auto checkpoint_written = std::make_shared<std::string>();
    setup_checkpoints(ro, a.checkpoint, checkpoint_every_s, a.scene, scene, a.output, checkpoint_written);
    render::RenderStats stats;
    stats.phase_s["load"] = t_loaded - t_start;
    auto film = render_with_domains(scene, ro, a.ddm, stats);
    if (ro.on_progress && (stats.interrupted || st.integrator == scene::IntegratorKind::Sppm))
        std::fprintf(stderr, "\n");
    if (!film) return stats.interrupted ? 128 + stats.signal : 0;  // an MPI rank that does not write the image
    const double t_out = render::now_s();
    write_outputs(a.output, kind, *film, scene, a.out);
    write_spectrophotometer(a.region, *film, scene);
    write_light_outputs(a.light, scene, a.threads);
    stats.phase_s["output"] = render::now_s() - t_out;
    stats.wall_s = render::now_s() - t_start;
    stats.peak_rss_mib = render::peak_rss_mib();
    stats.scene_bytes = scene.memory_bytes();
    if (stats.film_overflow) log::warning("film accumulator overflow: some very bright pixels are clipped");
    if (stats.invalid_samples) log::warning(fmt::format("{} non-finite samples were dropped", stats.invalid_samples));
    if (!a.stats_file.empty()) {
        auto j = stats.to_json();
        j["scene"] = scene.source;
        j["integrator"] = scene::to_string(st.integrator);
        j["spp"] = st.spp;
        j["width"] = cam.width;
        j["height"] = cam.height;
        j["triangles"] = scene.stats.triangles;
        write_json_file(a.stats_file, j);
    }
    if (stats.interrupted) return interrupted_exit(stats, a.output, st.integrator, *checkpoint_written);
    remove_checkpoint(a.checkpoint);  // the render is complete
    log::note(fmt::format("wrote {} ({} x {}, {} spp, {}, {:.1f} s, {:.2f} Mrays/s)", a.output, cam.width, cam.height,
                          st.spp, scene::to_string(st.integrator), stats.wall_s, stats.mrays_per_s));
    return 0;
}

}  // namespace

void add_render_command(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    auto* cmd = app.add_subcommand("render", "Render a scene (default: the built-in nave) to PNG or EXR");
    cmd->add_option("scene", a->scene, "Scene JSON, or a bare model (.obj .ply .gltf .glb); none: the built-in nave");
    cmd->add_option("-o,--output", a->output,
                    "Output image: .png (sRGB 8-bit), .exr (linear float) or .mhdri (Virtuelium's spectral radiance)")
        ->capture_default_str();
    cmd->add_option("--spp", a->spp, "Samples per pixel");
    cmd->add_option("--width", a->width, "Image width in pixels");
    cmd->add_option("--height", a->height, "Image height in pixels");
    cmd->add_option("--threads", a->threads, "Worker threads (0: all cores)")
        ->capture_default_str()
        ->check(CLI::Range(0, 65536));
    cmd->add_option("--seed", a->seed, "Random seed (same seed, same image, any thread count)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--integrator", a->integrator, "direct | path | photon | sppm");
    cmd->add_option("--max-depth", a->max_depth, "Maximum scattering vertices per path");
    cmd->add_option("--camera-eye", a->eye, "Camera position X,Y,Z (m)");
    cmd->add_option("--camera-look-at", a->look_at, "Point looked at X,Y,Z (m)");
    cmd->add_option("--camera-up", a->up, "Camera up vector X,Y,Z");
    cmd->add_option("--fov", a->fov, "Vertical field of view, degrees");
    cmd->add_option("--pixel-sampling", a->pixel_sampling,
                    "Sample positions: jitter (uniform in the pixel) or corner (every sample through the pixel's "
                    "top-left corner, Virtuelium's one ray per pixel); default: the scene camera's pixel_sampling");
    cmd->add_option("--wavelengths", a->wavelengths, "Wavelength range MIN,MAX in nm (default 360,830)");
    cmd->add_option("--up", a->up_axis, "Up axis of a bare model file: y or z")->capture_default_str();
    cmd->add_option("--bays", a->bays, "Bays of the built-in nave")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--stats", a->stats_file, "Write render statistics (JSON)");
    cmd->add_option("--error-map", a->error_map,
                    "Write the noise estimate to this EXR: channel error (standard error of each pixel's luminance "
                    "over the image's mean) and spp (its samples; sppm: passes)");
    cmd->add_option("--time", a->time, "Time of the scene's sun entry, ISO 8601 with UTC offset");
    cmd->add_option("--time-range", a->time_range,
                    "START END STEP: an image sequence OUT_0000.png ... (STEP e.g. 30m, 1h, 90s)")
        ->expected(3);
    cmd->add_flag("-q,--quiet", a->quiet, "No progress bar or notes");
    add_photon_options(*cmd, a->photon);
    add_domain_options(*cmd, a->ddm);
    add_output_options(*cmd, a->out);
    add_sequence_options(*cmd, a->sequence);
    add_checkpoint_options(*cmd, a->checkpoint);
    add_region_options(*cmd, a->region);
    add_light_options(*cmd, a->light);
    add_photon_file_options(*cmd, a->photon_file);
    cmd->callback([a, cmd] {
        // --resume FILE: the checkpoint's command line is parsed again and comes back here.
        if (!a->checkpoint.resume.empty()) return resume_render(*cmd, a->checkpoint.resume, a->threads, a->quiet);
        if (const ResumeContext* r = active_resume()) {
            if (r->threads > 0) a->threads = r->threads;
            a->quiet = a->quiet || r->quiet;
        }
        prepare_light_args(a->light, a->out);
        // An interrupted render ends the process with 128 + signal once its image is written
        // (main returns 0 after a command's callback).
        if (const int code = run_render(*a); code != 0) {
            std::fflush(nullptr);
            std::exit(code);
        }
    });
}

}  // namespace vitrail::app
