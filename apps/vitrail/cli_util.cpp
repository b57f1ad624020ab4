#include "cli_util.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::app {

Vec3f parse_vec3(const std::string& text, const std::string& option) {
    Vec3f v;
    std::stringstream ss(text);
    std::string part;
    int i = 0;
    while (std::getline(ss, part, ',')) {
        if (i >= 3) break;
        char* end = nullptr;
        v[i] = std::strtof(part.c_str(), &end);
        if (part.empty() || *end != '\0' || !std::isfinite(v[i]))
            input_error("{}: expected X,Y,Z (three numbers), got '{}'", option, text);
        ++i;
    }
    if (i != 3 || std::count(text.begin(), text.end(), ',') != 2)
        input_error("{}: expected X,Y,Z (three numbers), got '{}'", option, text);
    return v;
}

void write_json_file(const std::string& path, const nlohmann::json& j) {
    write_file_atomically(path, j.dump(2) + "\n");  // errors at write and at close (a full disk) are seen
}

static std::string clock_text(double s) {
    if (!std::isfinite(s) || s < 0) return "--:--";
    const long t = std::lround(s);
    if (t >= 3600) return fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
    return fmt::format("{:02}:{:02}", t / 60, t % 60);
}

void print_progress(double fraction, double elapsed_s, double mrays_per_s, bool final) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(static_cast<size_t>(filled), '=');
    if (filled < kWidth) bar += '>' + std::string(static_cast<size_t>(kWidth - filled - 1), ' ');
    const double eta = fraction > 0 ? elapsed_s * (1 - fraction) / fraction : NAN;
    std::fprintf(stderr, "\rvitrail: [%s] %5.1f%%  elapsed %s  ETA %s  %.2f Mrays/s%s", bar.c_str(), 100 * fraction,
                 clock_text(elapsed_s).c_str(), clock_text(eta).c_str(), mrays_per_s, final ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace vitrail::app
