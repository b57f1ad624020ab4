// vitrail exposure [SCENE] --from START --to END --step STEP [--sky K] -o PREFIX: the light and
// UV dose at the scene's sensors over a period (docs/light-analysis.md). Writes PREFIX.csv (one
// row per time and sensor), PREFIX_summary.json (per sensor: lux-hours, UV dose, UV per lumen,
// hours above 50 and 200 lux) and PREFIX_<sensor>_daily.png (+ _heatmap.png over many days);
// with --map FILE.exr, the lux-hours and UV dose of every surface the camera sees.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "cli_util.h"
#include "commands.h"
#include "light_options.h"
#include "output.h"
#include "scene_arg.h"
#include "vitrail/analysis/exposure.h"
#include "vitrail/analysis/plot.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/core/math.h"
#include "vitrail/core/paths.h"
#include "vitrail/io/image_io.h"
#include "vitrail/render/stats.h"
#include "vitrail/sun/time.h"

namespace vitrail::app {
namespace {

struct ExposureArgs {
    std::string scene, from, to, step, prefix, sky, sensors;
    std::string map, map_size;  // --map FILE.exr, --map-size WxH
    int map_samples = 256;
    double sky_illuminance = 0;
    int samples = 4096, patches = 1, sun_rays = 8, sun_paths = 1024, threads = 0, bays = 6, max_plots = 24;
    bool quiet = false;
};

// A step such as 3600s, 30m (30min), 1h, 1d, in seconds.
double step_seconds(const std::string& text) {
    static const std::pair<const char*, double> kUnits[] = {
        {"min", 60}, {"s", 1}, {"m", 60}, {"h", 3600}, {"d", 86400}};
    for (const auto& [unit, k] : kUnits) {
        const size_t n = std::strlen(unit);
        if (text.size() <= n || text.compare(text.size() - n, n, unit) != 0) continue;
        const std::string number = text.substr(0, text.size() - n);
        char* end = nullptr;
        const double v = std::strtod(number.c_str(), &end);
        if (end && *end == '\0' && v > 0 && std::isfinite(v)) return v * k;
        break;
    }
    input_error("--step: expected a positive duration such as 10m, 1h or 1d, got '{}'", text);
}

std::string file_safe(const std::string& name) {
    std::string s = name;
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    return s;
}

void run_exposure(const ExposureArgs& a) {
    log::set_quiet(a.quiet);
    if (a.prefix.empty()) input_error("-o: give the output PREFIX");
    const std::string csv_path = a.prefix + ".csv", json_path = a.prefix + "_summary.json";
    const auto parent = std::filesystem::path(csv_path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
        input_error("-o {}: folder '{}' does not exist", a.prefix, parent.string());
    check_output_file(csv_path, "-o");
    check_output_file(json_path, "-o");
    if (!a.map.empty()) {
        if (output_kind(a.map, "--map") != OutputKind::Exr) input_error("--map {}: expected an .exr file", a.map);
        check_output_file(a.map, "--map");
    }
    const double step_s = step_seconds(a.step);
    if (!a.sky.empty()) (void)sun::parse_sky_kind(a.sky, "--sky");

    SceneArgOptions so;
    so.bays = a.bays;
    scene::Scene scene = load_scene_arg(a.scene, so);
    if (!a.sensors.empty()) add_sensors_file(scene, a.sensors);
    if (!scene.sun_input) input_error("exposure: the scene has no \"sun\" entry (date, hour and place)");
    if (scene.sensors.empty()) input_error("exposure: the scene has no \"sensors\" entry (docs/scene-format.md)");
    if (!a.sky.empty()) set_scene_sky(scene, a.sky, a.sky_illuminance, "--sky");
    // --map: the surfaces the camera sees, one sensor per pixel (its centre), facing the camera.
    std::vector<scene::Sensor> map_sensors;
    std::vector<int> map_pixel;  // sensor -> pixel index
    int map_w = 0, map_h = 0;
    if (!a.map.empty()) {
        scene::Camera cam = scene.camera;
        if (!a.map_size.empty()) {
            if (std::sscanf(a.map_size.c_str(), "%dx%d", &cam.width, &cam.height) != 2 || cam.width < 1 ||
                cam.height < 1 || cam.width > 4096 || cam.height > 4096)
                input_error("--map-size: expected WxH with 1 <= W, H <= 4096, got '{}'", a.map_size);
        }
        if (const char* why = cam.prepare(); *why) input_error("--map: camera: {}", why);
        map_w = cam.width;
        map_h = cam.height;
        for (int y = 0; y < map_h; ++y)
            for (int x = 0; x < map_w; ++x) {
                Vec3f o, d;
                if (!cam.ray(x + 0.5f, y + 0.5f, o, d)) continue;
                const geometry::Ray ray{o, d, 0.0f, kInfinity};
                const geometry::Hit hit = scene.accel().intersect(ray);
                if (!hit.valid()) continue;
                const scene::SurfacePoint sp = scene.surface(ray, hit);
                map_sensors.push_back({fmt::format("px{}_{}", x, y), sp.p, dot(d, sp.ng) < 0 ? sp.ng : -sp.ng});
                map_pixel.push_back(y * map_w + x);
            }
    }
    const sun::Calendar cal = scene.sun_input->calendar;
    sun::CivilTime t0, t1;
    try {
        t0 = sun::parse_iso8601(a.from, cal);
    } catch (const InputError& e) {
        input_error("--from: {}", e.what());
    }
    try {
        t1 = sun::parse_iso8601(a.to, cal);
    } catch (const InputError& e) {
        input_error("--to: {}", e.what());
    }
    const double jd0 = sun::julian_day_ut(t0, cal), jd1 = sun::julian_day_ut(t1, cal), step_d = step_s / 86400.0;
    if (!(jd1 > jd0)) input_error("--to: END is not after START");
    // A Julian day near 2.46e6 holds about 5e-10 days of rounding: 1e-6 of a step (4 ms of an
    // hour) keeps --to excluded whatever the rounding of the two dates.
    const double count_d = std::ceil((jd1 - jd0) / step_d - 1e-6);
    if (count_d > 200000) input_error("--step: {} steps from --from to --to (at most 200000)", count_d);
    const size_t steps = static_cast<size_t>(count_d);

    // Set up once: the daylight coefficients of every sensor.
    const double t_setup = render::now_s();
    analysis::ExposureSettings es;
    es.samples = a.samples;
    es.patch_subdivision = a.patches;
    es.sun_rays = a.sun_rays;
    es.sun_paths = a.sun_paths;
    es.threads = a.threads;
    const analysis::DaylightCoefficients dc(scene, scene.sensors, es);
    // The map's pixels: fewer paths each, and fewer toward the sun (docs/light-analysis.md).
    analysis::ExposureSettings map_es = es;
    map_es.samples = a.map_samples;
    map_es.sun_rays = std::min(es.sun_rays, 2);
    map_es.sun_paths = std::min(es.sun_paths, a.map_samples / 4);
    std::optional<analysis::DaylightCoefficients> map_dc;
    if (!map_sensors.empty()) map_dc.emplace(scene, map_sensors, map_es);
    ImageF map_dose(std::max(map_w, 1), std::max(map_h, 1), 2);  // lux-hours, J/m^2
    const double setup_s = render::now_s() - t_setup;
    log::note(fmt::format("exposure: {} sensors, {} sky patches, {} paths each: {:.2f} s ({} rays, {:.2f} Mrays/s)",
                          scene.sensors.size(), dc.patches().count(), a.samples, setup_s, dc.setup_rays(),
                          setup_s > 0 ? dc.setup_rays() / setup_s * 1e-6 : 0.0));

    // Every step: the sun and sky of that time, a weighted sum per sensor.
    const double t_loop = render::now_s();
    const size_t ns = scene.sensors.size();
    std::vector<std::vector<analysis::Reading>> series(ns, std::vector<analysis::Reading>(steps));
    std::vector<std::string> times(steps);
    std::vector<std::vector<analysis::PlotPoint>> plot(ns);
    const double offset_d = t0.utc_offset_min / 1440.0;
    const double first_day = std::floor(jd0 + offset_d + 0.5);
    int days = 1;
    std::string csv = "time,sensor,illuminance_lux,uv_irradiance_W_m2\n";
    for (size_t i = 0; i < steps; ++i) {
        const double jd = jd0 + static_cast<double>(i) * step_d;
        times[i] = sun::format_iso8601(jd, t0.utc_offset_min, cal);
        scene.set_sun_time(sun::parse_iso8601(times[i], cal));
        const auto r = dc.evaluate(scene);
        if (map_dc) {
            const auto m = map_dc->evaluate(scene);
            for (size_t k = 0; k < m.size(); ++k) {
                float* px = map_dose.data.data() + 2 * size_t(map_pixel[k]);
                px[0] += static_cast<float>(m[k].illuminance_lux * step_s / 3600.0);
                px[1] += static_cast<float>(m[k].uv_irradiance_W_m2 * step_s);
            }
        }
        const double local = jd + offset_d + 0.5;
        const int day = static_cast<int>(std::floor(local) - first_day);
        days = std::max(days, day + 1);
        const double hour = (local - std::floor(local)) * 24.0;
        for (size_t k = 0; k < ns; ++k) {
            series[k][i] = r[k];
            plot[k].push_back({day, hour, r[k].illuminance_lux});
            csv += fmt::format("{},{},{:.9g},{:.9g}\n", times[i], scene.sensors[k].name, r[k].illuminance_lux,
                               r[k].uv_irradiance_W_m2);
        }
    }
    const double loop_s = render::now_s() - t_loop;
    write_file_atomically(csv_path, csv);
    if (!a.map.empty()) io::write_exr(a.map, map_dose, {"lux_hours", "uv_dose_J_m2"});

    nlohmann::json j;
    j["scene"] = scene.source;
    j["from"] = times.front();
    j["to"] = sun::format_iso8601(jd1, t0.utc_offset_min, cal);
    j["step_s"] = step_s;
    j["steps"] = steps;
    j["sky"] = scene.sun_sky ? scene.sun_input->sky.name() : std::string("none");
    j["sky_patches"] = dc.patches().count();
    j["samples_per_sensor"] = a.samples;
    j["setup_s"] = setup_s;
    j["seconds_per_step"] = loop_s / static_cast<double>(steps);
    j["seconds_per_simulated_hour"] = loop_s / (static_cast<double>(steps) * step_s / 3600.0);
    nlohmann::json list = nlohmann::json::array();
    for (size_t k = 0; k < ns; ++k) {
        const auto s = analysis::summarize(series[k], step_s);
        const auto& sn = scene.sensors[k];
        list.push_back({{"name", sn.name},
                        {"position", {sn.position.x, sn.position.y, sn.position.z}},
                        {"normal", {sn.normal.x, sn.normal.y, sn.normal.z}},
                        {"lux_hours", s.lux_hours},
                        {"uv_dose_J_m2", s.uv_dose_J_m2},
                        {"uv_per_lumen_uW_lm", s.uv_per_lumen_uW_lm},
                        {"hours_above_50_lux", s.hours_above_50_lux},
                        {"hours_above_200_lux", s.hours_above_200_lux},
                        {"max_illuminance_lux", s.max_illuminance_lux}});
    }
    j["sensors"] = list;
    if (!a.map.empty()) {
        double sum = 0;
        for (size_t i = 0; i < map_dose.data.size(); i += 2) sum += map_dose.data[i];
        j["map"] = {{"file", a.map},
                    {"width", map_w},
                    {"height", map_h},
                    {"samples_per_pixel", a.map_samples},
                    {"mean_lux_hours", sum / (double(map_w) * map_h)}};
    }
    write_json_file(json_path, j);

    // Plots: the first max_plots sensors.
    const size_t np = std::min<size_t>(ns, static_cast<size_t>(std::max(0, a.max_plots)));
    const int rows = std::max(1, static_cast<int>(std::lround(86400.0 / step_s)));
    for (size_t k = 0; k < np; ++k) {
        const std::string base = a.prefix + "_" + file_safe(scene.sensors[k].name);
        io::write_png8(base + "_daily.png", analysis::daily_curves(plot[k]));
        if (days >= 7) io::write_png8(base + "_heatmap.png", analysis::day_hour_heat_map(plot[k], days, rows));
    }
    if (np < ns) log::note(fmt::format("exposure: plots of the first {} of {} sensors (--max-plots)", np, ns));
    log::note(fmt::format("wrote {}, {} ({} steps, {:.3g} ms per simulated hour for {} sensors)", csv_path, json_path,
                          steps, 1e3 * loop_s / (static_cast<double>(steps) * step_s / 3600.0), ns));
}

}  // namespace

void add_exposure_command(CLI::App& app) {
    auto a = std::make_shared<ExposureArgs>();
    auto* cmd = app.add_subcommand("exposure", "Light and UV dose at the scene's sensors over a period");
    cmd->add_option("scene", a->scene, "Scene JSON with \"sun\" and \"sensors\" entries; none: the built-in nave");
    cmd->add_option("--from", a->from, "Start, ISO 8601 with UTC offset")->required();
    cmd->add_option("--to", a->to, "End (excluded), ISO 8601 with UTC offset")->required();
    cmd->add_option("--step", a->step, "Time step: 10m, 1h, 1d ...")->required();
    cmd->add_option("-o,--output", a->prefix, "Output prefix: PREFIX.csv, PREFIX_summary.json, PREFIX_*.png")
        ->required();
    cmd->add_option("--sensors", a->sensors, "Sensors to add to the scene's: a JSON list as the scene key \"sensors\"");
    cmd->add_option("--sky", a->sky, "clear | overcast | cie:N (CIE general sky 1-15)");
    cmd->add_option("--sky-illuminance", a->sky_illuminance, "Horizontal illuminance of the sky, lux")
        ->check(CLI::Range(0.0, 1e6));
    cmd->add_option("--samples", a->samples, "Transport paths per sensor (set-up)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1 << 24));
    cmd->add_option("--patches", a->patches, "Sky patch subdivision: 1 = Tregenza 145, m = Reinhart MF:m")
        ->capture_default_str()
        ->check(CLI::Range(1, 16));
    cmd->add_option("--sun-rays", a->sun_rays, "Shadow rays over the sun's disk per sensor and step")
        ->capture_default_str()
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--sun-paths", a->sun_paths,
                    "Transport paths whose scattering vertices see the sun each step (its light after scattering)")
        ->capture_default_str()
        ->check(CLI::Range(0, 1 << 20));
    cmd->add_option("--threads", a->threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 65536));
    cmd->add_option("--bays", a->bays, "Bays of the built-in nave")->check(CLI::Range(1, 100000));
    cmd->add_option("--max-plots", a->max_plots, "Plot at most this many sensors")->capture_default_str();
    cmd->add_option("--map", a->map,
                    "Also integrate the illuminance map of the scene's view: an EXR of lux-hours (channel "
                    "lux_hours) and UV dose J/m^2 (uv_dose_J_m2) per pixel");
    cmd->add_option("--map-size", a->map_size, "Size of the --map, WxH (default: the camera's)");
    cmd->add_option("--map-samples", a->map_samples, "Transport paths per --map pixel (set-up)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1 << 20));
    cmd->add_flag("-q,--quiet", a->quiet, "No notes");
    cmd->callback([a] { run_exposure(*a); });
}

}  // namespace vitrail::app
