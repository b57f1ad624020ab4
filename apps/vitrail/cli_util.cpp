#include "cli_util.h"

#include <unistd.h>

#include <algorithm>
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

namespace {

// Fields a driver may add to render::Progress (photon passes, a noise estimate): printed when
// the type has them and they are set, ignored otherwise.
template <typename P>
std::string optional_fields(const P& p) {
    std::string s;
    if constexpr (requires { p.pass; }) {
        if (p.pass > 0) s += fmt::format("  pass {}", p.pass);
    }
    if constexpr (requires { p.noise; }) {
        if (p.noise > 0) s += fmt::format("  noise {:.3g}", p.noise);
    }
    return s;
}

}  // namespace

void print_progress(const render::Progress& p) {
    // Not a terminal: a line at most this often (a long render must not fill a log file).
    constexpr double kLogInterval_s = 10;
    static const bool terminal = ::isatty(STDERR_FILENO) == 1;
    static double last_line_s = -1e300;
    const bool final = p.fraction >= 1;
    const double mrays_per_s = p.elapsed_s > 0 ? double(p.rays) / p.elapsed_s / 1e6 : 0;
    const double eta = p.fraction > 0 ? p.elapsed_s * (1 - p.fraction) / p.fraction : NAN;
    const std::string fields = fmt::format("{:5.1f}%  elapsed {}  ETA {}  {:.2f} Mrays/s{}", 100 * p.fraction,
                                           clock_text(p.elapsed_s), clock_text(eta), mrays_per_s, optional_fields(p));
    if (!terminal) {
        const double now = render::now_s();
        if (!final && now - last_line_s < kLogInterval_s) return;
        last_line_s = final ? -1e300 : now;  // the next render (frames) starts with a line
        std::fprintf(stderr, "vitrail: %s\n", fields.c_str());
        std::fflush(stderr);
        return;
    }
    constexpr int kWidth = 30;
    const int filled = std::clamp(static_cast<int>(p.fraction * kWidth), 0, kWidth);
    std::string bar(static_cast<size_t>(filled), '=');
    if (filled < kWidth) bar += '>' + std::string(static_cast<size_t>(kWidth - filled - 1), ' ');
    std::fprintf(stderr, "\rvitrail: [%s] %s%s", bar.c_str(), fields.c_str(), final ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace vitrail::app
