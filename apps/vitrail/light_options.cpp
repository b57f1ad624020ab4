// Light-analysis options of `vitrail render` (light_options.h).
#include "light_options.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "cli_util.h"
#include "sequence.h"
#include "vitrail/analysis/illuminance_map.h"
#include "vitrail/analysis/sensor_tracer.h"
#include "vitrail/color/develop.h"
#include "vitrail/color/tonemap.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/core/params.h"
#include "vitrail/core/paths.h"
#include "vitrail/io/image_io.h"
#include "vitrail/render/stats.h"

namespace vitrail::app {

namespace {
std::string extension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}
// A --time-range frame's file (frame >= 0) beside the image's: OUT_0007.ext (sequence.h).
std::string numbered(const std::string& path, long frame) {
    return frame < 0 ? path : frame_path(path, static_cast<size_t>(frame));
}
}  // namespace

void add_light_options(CLI::App& cmd, LightArgs& a) {
    cmd.add_option("--sensors-out", a.sensors_out,
                   "Write the scene's sensor readings (lux, UV W/m^2, daylight factor): .json or .csv");
    cmd.add_option("--sensors", a.sensors_file,
                   "Sensors to add to the scene's: a JSON list as the scene key \"sensors\" (docs/scene-format.md)");
    cmd.add_option("--sensor-samples", a.sensor_samples, "Sensor rays (paths) per sensor")
        ->capture_default_str()
        ->check(CLI::Range(1, 1 << 24));
    cmd.add_option("--illuminance-map", a.illuminance_map,
                   "Write the illuminance (lux, channel Y) and UV irradiance (W/m^2, channel UV) of the surfaces "
                   "seen, EXR; --falsecolor then shows it with a lux legend");
    cmd.add_option("--map-spp", a.map_spp, "Sensor paths per pixel of the illuminance map")
        ->capture_default_str()
        ->check(CLI::Range(1, 1 << 16));
    cmd.add_option("--sky", a.sky, "Sky of the sun entry: clear | overcast | cie:N (CIE general sky 1-15)");
    cmd.add_option("--sky-illuminance", a.sky_illuminance,
                   "Horizontal illuminance of the sky, lux (its absolute level)")
        ->check(CLI::Range(0.0, 1e6));
}

void prepare_light_args(LightArgs& a, OutputArgs& out) {
    if (!a.sensors_out.empty()) {
        const std::string e = extension(a.sensors_out);
        if (e != ".json" && e != ".csv") input_error("--sensors-out {}: expected a .json or .csv file", a.sensors_out);
        check_output_file(a.sensors_out, "--sensors-out");
    }
    if (!a.illuminance_map.empty()) {
        if (extension(a.illuminance_map) != ".exr")
            input_error("--illuminance-map {}: expected an .exr file", a.illuminance_map);
        check_output_file(a.illuminance_map, "--illuminance-map");
        a.falsecolor_lux = out.falsecolor;
        out.falsecolor.clear();
        if (!a.falsecolor_lux.empty()) {
            if (extension(a.falsecolor_lux) != ".png") input_error("--falsecolor: expected a .png file");
            check_output_file(a.falsecolor_lux, "--falsecolor");
            a.falsecolor_range = out.falsecolor_range;
        }
    }
    if (!a.sky.empty()) (void)sun::parse_sky_kind(a.sky, "--sky");
    if (a.sky_illuminance > 0 && a.sky.empty()) input_error("--sky-illuminance: give --sky too");
}

void set_scene_sky(scene::Scene& scene, const std::string& sky, double lux, const char* option) {
    sun::SkySpec spec = sun::parse_sky_kind(sky, option);
    if (!scene.sun_input)
        input_error("{}: the scene has no \"sun\" entry (date, hour and place) to light a sky", option);
    if (lux > 0) spec.horizontal_illuminance_lux = lux;
    scene.sun_input->sky = spec;
    scene.sun_sky = true;
    scene.set_sun_time(scene.sun_input->time);
}

void add_sensors_file(scene::Scene& scene, const std::string& path) {
    const Json j = parse_json_file(path);
    const bool wrapped = j.is_object() && j.contains("sensors");
    if (wrapped && j.size() != 1) input_error("{}: expected a sensor list or {{\"sensors\": [...]}}", path);
    auto more = scene::parse_sensors(scene, wrapped ? j["sensors"] : j, path, wrapped ? "/sensors" : "");
    for (auto& s : more) {
        for (const auto& t : scene.sensors)
            if (t.name == s.name) input_error("{}: sensor '{}' is already in the scene", path, s.name);
        scene.sensors.push_back(std::move(s));
    }
}

void apply_light_args(const LightArgs& a, scene::Scene& scene, bool partition_folder) {
    if (!a.sensors_file.empty()) add_sensors_file(scene, a.sensors_file);
    if (!a.sky.empty()) set_scene_sky(scene, a.sky, a.sky_illuminance, "--sky");
    if ((!a.sensors_out.empty() || !a.illuminance_map.empty()) && partition_folder)
        input_error(
            "--sensors-out, --illuminance-map: sensor rays need the whole scene, not a partition's replicated part");
    if (!a.sensors_out.empty() && scene.sensors.empty())
        input_error("--sensors-out: the scene has no \"sensors\" entry (docs/scene-format.md)");
}

void write_light_outputs(const LightArgs& a, const scene::Scene& scene, int threads, long frame) {
    if (!a.sensors_out.empty()) {
        const double t0 = render::now_s();
        const auto settings = analysis::sensor_settings(scene, a.sensor_samples, threads);
        uint64_t rays = 0;
        const auto readings = analysis::measure_sensors(scene, scene.sensors, settings, &rays);
        const double dt = render::now_s() - t0;
        const bool overcast = scene.sun_input && scene.sun_sky && scene.sun_input->sky.overcast();
        const double e_ext = overcast ? scene.environment.horizontal_illuminance_lux() : 0.0;
        const std::string path = numbered(a.sensors_out, frame);
        const auto range = analysis::sensor_wavelengths(scene.settings.wavelengths);
        if (extension(path) == ".csv") {
            std::string text =
                "name,position_x,position_y,position_z,normal_x,normal_y,normal_z,illuminance_lux,"
                "uv_irradiance_W_m2";
            text += overcast ? ",daylight_factor_percent\n" : "\n";
            for (size_t k = 0; k < readings.size(); ++k) {
                const auto& s = scene.sensors[k];
                text += fmt::format("{},{},{},{},{},{},{},{:.9g},{:.9g}", s.name, s.position.x, s.position.y,
                                    s.position.z, s.normal.x, s.normal.y, s.normal.z, readings[k].illuminance_lux,
                                    readings[k].uv_irradiance_W_m2);
                if (overcast)
                    text += fmt::format(",{:.9g}", e_ext > 0 ? 100.0 * readings[k].illuminance_lux / e_ext : 0.0);
                text += "\n";
            }
            write_file_atomically(path, text);
        } else {
            nlohmann::json j;
            j["sky"] = scene.sun_input && scene.sun_sky ? scene.sun_input->sky.name() : std::string("none");
            if (overcast) j["exterior_horizontal_illuminance_lux"] = e_ext;
            j["wavelength_range_nm"] = {range.min_nm, range.max_nm};
            j["uv_band_nm"] = {analysis::kUvMinNm, analysis::kUvMaxNm};
            j["samples_per_sensor"] = settings.samples;
            j["rays"] = rays;
            j["seconds"] = dt;
            nlohmann::json list = nlohmann::json::array();
            for (size_t k = 0; k < readings.size(); ++k) {
                const auto& s = scene.sensors[k];
                nlohmann::json e;
                e["name"] = s.name;
                e["position"] = {s.position.x, s.position.y, s.position.z};
                e["normal"] = {s.normal.x, s.normal.y, s.normal.z};
                e["illuminance_lux"] = readings[k].illuminance_lux;
                e["uv_irradiance_W_m2"] = readings[k].uv_irradiance_W_m2;
                if (overcast)
                    e["daylight_factor_percent"] = e_ext > 0 ? 100.0 * readings[k].illuminance_lux / e_ext : 0.0;
                list.push_back(e);
            }
            j["sensors"] = list;
            write_json_file(path, j);
        }
        log::note(fmt::format("wrote {} ({} sensors, {} rays, {:.2f} s, {:.2f} Mrays/s)", path, readings.size(), rays,
                              dt, dt > 0 ? rays / dt * 1e-6 : 0.0));
    }
    if (!a.illuminance_map.empty()) {
        const double t0 = render::now_s();
        uint64_t rays = 0;
        const ImageF map =
            analysis::illuminance_map(scene, analysis::sensor_settings(scene, a.map_spp, threads), &rays);
        const std::string path = numbered(a.illuminance_map, frame);
        io::write_exr(path, map, {"Y", "UV"});
        log::note(fmt::format("wrote {} ({} x {}, {} paths per pixel, {:.1f} s)", path, map.width, map.height,
                              a.map_spp, render::now_s() - t0));
        if (!a.falsecolor_lux.empty()) {
            ImageF y(map.width, map.height, 1);
            for (size_t i = 0; i < y.data.size(); ++i) y.data[i] = map.data[2 * i];
            double lo = 1, hi = 10;
            bool lit = false;
            for (float v : y.data) lit |= v > 0;
            if (!a.falsecolor_range.empty()) {
                if (std::sscanf(a.falsecolor_range.c_str(), "%lf,%lf", &lo, &hi) != 2 || !(lo > 0 && hi > lo))
                    input_error("--falsecolor-range: expected MIN,MAX with 0 < MIN < MAX (lux), got '{}'",
                                a.falsecolor_range);
            } else if (lit) {
                std::tie(lo, hi) = color::falsecolor_auto_range(y);
            }
            io::write_png8(numbered(a.falsecolor_lux, frame),
                           color::falsecolor(y, static_cast<float>(lo), static_cast<float>(hi), "lux"));
        }
    }
}

}  // namespace vitrail::app
