#pragma once
// Small helpers shared by the subcommands: parsing "X,Y,Z", the progress bar, writing JSON.
#include <string>

#include <nlohmann/json.hpp>

#include "vitrail/core/math.h"
#include "vitrail/render/renderer.h"

namespace vitrail::app {

// "1.5,2,-3" -> Vec3f; InputError naming the option otherwise.
Vec3f parse_vec3(const std::string& text, const std::string& option);
// Writes JSON (indented) atomically.
void write_json_file(const std::string& path, const nlohmann::json& j);
// The stderr progress display: percent, elapsed, ETA, Mrays/s (and the pass and noise when
// the driver reports them). On a terminal one line rewritten in place ("\r") at each update;
// otherwise (a log file, a pipe) one line at most every 10 s, and the last one (fraction 1).
void print_progress(const render::Progress& p);

}  // namespace vitrail::app
