// `vitrail render` checkpoints and --resume (render_checkpoint.h, docs/architecture.md
// "Checkpoints").
#include "render_checkpoint.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "commands.h"
#include "output.h"
#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"
#include "vitrail/core/input_file.h"

namespace vitrail::app {
namespace fs = std::filesystem;

namespace {

ResumeContext* g_resume = nullptr;  // the checkpoint resumed by this process (one at most)

// The render's arguments after "render" as the process was started with them (Linux
// /proc/self/cmdline: the exact argv), or those of the checkpoint being resumed.
std::vector<std::string> job_arguments() {
    if (g_resume) return g_resume->checkpoint.job.at("args").get<std::vector<std::string>>();
    std::ifstream in("/proc/self/cmdline", std::ios::binary);
    std::vector<std::string> argv;
    for (std::string s; std::getline(in, s, '\0');) argv.push_back(s);
    const auto it = std::find(argv.begin() + std::min<size_t>(1, argv.size()), argv.end(), std::string("render"));
    if (it == argv.end()) throw std::runtime_error("checkpoint: the command line has no 'render'");
    return {it + 1, argv.end()};
}

// "0", "90", "90s", "10m", "1.5h" -> seconds (>= 0).
double parse_interval_s(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    const std::string unit = end ? std::string(end) : "";
    double k = 0;
    if (unit.empty() || unit == "s")
        k = 1;
    else if (unit == "m" || unit == "min")
        k = 60;
    else if (unit == "h")
        k = 3600;
    if (text.empty() || end == text.c_str() || k == 0 || !(v >= 0) || !std::isfinite(v * k))
        input_error("--checkpoint-every: expected a duration such as 0 (every round), 30s, 10m, 1h, got '{}'", text);
    return v * k;
}

// FNV-1a 64 of a file's bytes, read in parts.
uint64_t hash_file(const std::string& path, uint64_t h) {
    check_regular_input(path, "scene file");
    std::ifstream in(path, std::ios::binary);
    std::vector<char> buf(1 << 20);
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        h = render::fnv1a64(buf.data(), static_cast<size_t>(in.gcount()), h);
    }
    return h;
}

// The scene's fingerprint: the hash of the scene file (a partition folder's partition.json;
// the built-in nave: none) and of the loaded scene's triangle and vertex counts.
std::string scene_fingerprint(const std::string& arg, const scene::Scene& scene) {
    uint64_t h = render::fnv1a64(nullptr, 0);
    std::error_code ec;
    if (!arg.empty()) {
        const bool dir = fs::is_directory(arg, ec);
        h = hash_file(dir ? (fs::path(arg) / "partition.json").string() : arg, h);
    }
    const uint64_t counts[2] = {scene.stats.triangles, scene.stats.vertices};
    h = render::fnv1a64(counts, sizeof counts, h);
    return fmt::format("{:016x}", h);
}

}  // namespace

std::string render_scene_fingerprint(const std::string& scene_arg, const scene::Scene& scene) {
    return scene_fingerprint(scene_arg, scene);
}

void add_checkpoint_options(CLI::App& cmd, CheckpointArgs& a) {
    cmd.add_option("--checkpoint", a.file,
                   "Write the render's state to FILE from time to time and when interrupted (see --resume)");
    cmd.add_option("--checkpoint-every", a.every, "Interval between checkpoints: 30s, 10m, 1h; 0: after every round")
        ->capture_default_str();
    cmd.add_option("--resume", a.resume,
                   "Continue the render of a checkpoint (its scene, options and output); only --threads and -q "
                   "may be given with it");
    cmd.add_option("--round-samples", a.round_samples,
                   "Samples per pixel of a camera round (0: automatic); the image does not depend on it (tests)")
        ->check(CLI::Range(0, 1 << 20));
}

const ResumeContext* active_resume() { return g_resume; }

void resume_render(const CLI::App& cmd, const std::string& file, int threads, bool quiet) {
    for (const CLI::Option* o : cmd.get_options()) {
        if (o->count() == 0) continue;
        const std::string name = o->get_name();
        if (name == "--resume" || name == "--threads" || name == "--quiet" || name == "-q") continue;
        input_error(
            "--resume {}: {} cannot be given with it (the render takes the options of its checkpoint; only "
            "--threads and -q may be given)",
            file, o->get_positional() ? "a scene" : name);
    }
    std::error_code ec;
    static ResumeContext ctx;
    ctx.file = fs::absolute(file, ec).string();
    if (ec) ctx.file = file;
    ctx.checkpoint = render::read_checkpoint(ctx.file);
    ctx.threads = threads;
    ctx.quiet = quiet;
    std::vector<std::string> args;
    std::string cwd;
    try {
        args = ctx.checkpoint.job.at("args").get<std::vector<std::string>>();
        cwd = ctx.checkpoint.job.at("cwd").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
        input_error("{}: checkpoint job is malformed: {}", ctx.file, e.what());
    }
    // Relative paths of the command line are those of the folder the render was started in.
    fs::current_path(cwd, ec);
    if (ec) input_error("{}: the render's folder {} cannot be entered: {}", ctx.file, cwd, ec.message());
    g_resume = &ctx;
    CLI::App again;
    again.require_subcommand(1);
    add_render_command(again);
    std::vector<std::string> reversed{"render"};
    reversed.insert(reversed.end(), args.begin(), args.end());
    std::reverse(reversed.begin(), reversed.end());  // CLI11 takes them last first
    try {
        again.parse(reversed);
    } catch (const CLI::ParseError& e) {
        input_error("{}: the checkpoint's options are not accepted: {}", ctx.file, e.what());
    }
}

double check_checkpoint_args(const CheckpointArgs& a, const std::string& output, bool time_range) {
    if (a.file.empty()) {
        if (a.every != "10m") input_error("--checkpoint-every: needs --checkpoint FILE");
        return 0;
    }
    if (time_range) input_error("--checkpoint: cannot be given with --time-range (one image per checkpoint)");
    std::error_code ec;
    if (fs::weakly_canonical(a.file, ec) == fs::weakly_canonical(output, ec))
        input_error("--checkpoint {}: is the output image", a.file);
    check_output_file(a.file, "--checkpoint");
    return parse_interval_s(a.every);
}

void setup_checkpoints(render::RenderOptions& ro, const CheckpointArgs& a, double every_s, const std::string& scene_arg,
                       const scene::Scene& scene, const std::string& output, std::shared_ptr<std::string> written) {
    ro.round_samples = a.round_samples;
    const std::string fingerprint = scene_fingerprint(scene_arg, scene);
    if (g_resume) {
        const auto& job = g_resume->checkpoint.job;
        const std::string stored = job.value("scene_fingerprint", std::string());
        if (stored != fingerprint)
            input_error("{}: the scene {} changed since the checkpoint was written (fingerprint {}, now {})",
                        g_resume->file, scene_arg.empty() ? std::string("(built-in nave)") : scene_arg, stored,
                        fingerprint);
        ro.resume = &g_resume->checkpoint.state;
    }
    if (a.file.empty()) return;
    std::error_code ec;
    nlohmann::json job;
    job["args"] = job_arguments();
    job["cwd"] = fs::current_path(ec).string();
    job["scene"] = scene_arg;
    job["scene_fingerprint"] = fingerprint;
    job["output"] = output;
    const std::string path = a.file;
    ro.checkpoint_every_s = every_s;
    ro.on_checkpoint = [job, path, written](const render::CheckpointState& state) {
        render::write_checkpoint(path, job, state);
        *written = path;
    };
}

void remove_checkpoint(const CheckpointArgs& a) {
    if (a.file.empty()) return;
    std::error_code ec;
    fs::remove(a.file, ec);
    remove_stale_temporaries(a.file);  // of a render of this checkpoint killed mid-write
}

}  // namespace vitrail::app
