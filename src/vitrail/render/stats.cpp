#include "vitrail/render/stats.h"

#include <sys/resource.h>

#include <chrono>

namespace vitrail::render {

nlohmann::json RenderStats::to_json() const {
    nlohmann::json j;
    j["wall_s"] = wall_s;
    j["phases_s"] = phase_s;
    j["rays"] = rays;
    j["camera_rays"] = camera_rays;
    j["continuation_rays"] = continuation_rays;
    j["shadow_rays"] = shadow_rays;
    j["samples"] = samples;
    j["deposits"] = deposits;
    j["samples_done"] = samples_done;
    j["samples_planned"] = samples_planned;
    j["interrupted"] = interrupted;
    j["invalid_samples"] = invalid_samples;
    j["mrays_per_s"] = mrays_per_s;
    j["peak_rss_mib"] = peak_rss_mib;
    j["threads"] = threads;
    j["scene_bytes"] = scene_bytes;
    j["film_bytes"] = film_bytes;
    j["film_overflow"] = film_overflow;
    for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
    return j;
}

double peak_rss_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

double now_s() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace vitrail::render
