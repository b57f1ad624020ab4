#pragma once
// `vitrail render` options of light analysis (docs/light-analysis.md): sensor readings, the
// illuminance map and its false colour, and the sky kind; kept apart from cmd_render.cpp.
#include <string>

#include <CLI/CLI.hpp>

#include "output.h"
#include "vitrail/scene/scene.h"

namespace vitrail::app {

struct LightArgs {
    std::string sensors_out;      // .json or .csv
    std::string sensors_file;     // --sensors: a sensor list added to the scene's
    std::string illuminance_map;  // .exr, channels Y (lux) and UV (W/m^2)
    std::string sky;              // clear | overcast | cie:N
    double sky_illuminance = 0;   // lux; 0: the sky's own level
    int sensor_samples = 1024;
    int map_spp = 16;
    std::string falsecolor_lux;    // --falsecolor of the illuminance map (taken from OutputArgs)
    std::string falsecolor_range;  // its --falsecolor-range, lux
};
void add_light_options(CLI::App& cmd, LightArgs& args);
// Before anything is loaded: checks the files and values; with an illuminance map, --falsecolor
// shows it (lux) instead of the luminance (moved from `out`).
void prepare_light_args(LightArgs& args, OutputArgs& out);
// After the scene is loaded: --sky and --sky-illuminance, and whether the scene can be measured.
// `partition_folder`: the scene is a partition's replicated part (sensor rays need the whole scene).
void apply_light_args(const LightArgs& args, scene::Scene& scene, bool partition_folder);
// After a render: the sensor file, the map and its false colour (frame >= 0: numbered names).
void write_light_outputs(const LightArgs& args, const scene::Scene& scene, int threads, long frame = -1);
// --sensors FILE: a JSON sensor list ([...] or {"sensors": [...]}) appended to the scene's.
void add_sensors_file(scene::Scene& scene, const std::string& path);
// --sky TEXT (and a level in lux, 0: none) on the scene's sun entry; InputError naming `option`.
void set_scene_sky(scene::Scene& scene, const std::string& sky, double lux, const char* option);

}  // namespace vitrail::app
