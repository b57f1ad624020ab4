#pragma once
// Render statistics (what `vitrail render --stats FILE.json` writes) and process memory.
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace vitrail::render {

struct RenderStats {
    double wall_s = 0;
    std::map<std::string, double> phase_s;  // "load", "accel", "trace", "output", ...
    uint64_t rays = 0, camera_rays = 0, continuation_rays = 0, shadow_rays = 0;
    uint64_t samples = 0, deposits = 0, invalid_samples = 0;
    // Samples per pixel (sppm: passes) completed and planned; interrupted: the render stopped
    // early at a request (core::interrupt_requested), `signal` the signal that asked (0: none).
    int samples_done = 0, samples_planned = 0;
    bool interrupted = false;
    int signal = 0;
    double mrays_per_s = 0;  // rays / trace seconds / 1e6
    double peak_rss_mib = 0;
    int threads = 1;
    int64_t scene_bytes = 0, film_bytes = 0;
    bool film_overflow = false;
    nlohmann::json extra = nlohmann::json::object();  // integrator-specific figures

    nlohmann::json to_json() const;
};

// Peak resident set size of this process (VmHWM), MiB.
double peak_rss_mib();
// Seconds on a monotonic clock.
double now_s();

}  // namespace vitrail::render
