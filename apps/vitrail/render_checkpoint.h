#pragma once
// `vitrail render` checkpoints: --checkpoint FILE [--checkpoint-every 10m] and --resume FILE
// (docs/architecture.md, "Checkpoints"). A checkpoint holds the render driver's state
// (render/checkpoint.h) and the job: the render's command line as given, the folder it was
// started in, the scene's fingerprint and the output path. --resume parses that command line
// again (through the same options as `vitrail render`) and the render goes on from the state.
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "vitrail/render/checkpoint.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene.h"

namespace vitrail::app {

struct CheckpointArgs {
    std::string file;           // --checkpoint
    std::string every = "10m";  // --checkpoint-every
    std::string resume;         // --resume
    int round_samples = 0;      // --round-samples (test option: samples per pixel of a round)
};
void add_checkpoint_options(CLI::App& cmd, CheckpointArgs& args);

// --resume FILE: refuses other options than --threads and -q (one line, exit 2), reads the
// checkpoint, goes to the folder the render was started in, and parses its command line with a
// new `vitrail render` command (whose run picks up the checkpoint: active_resume()).
void resume_render(const CLI::App& cmd, const std::string& file, int threads, bool quiet);

// The checkpoint being resumed (nullptr: none), and --threads / -q given with --resume.
struct ResumeContext {
    std::string file;  // absolute
    render::Checkpoint checkpoint;
    int threads = 0;
    bool quiet = false;
};
const ResumeContext* active_resume();

// Checks the options before the render: the checkpoint path (a writable place, not the output),
// the interval, no --time-range. Returns the interval in seconds.
double check_checkpoint_args(const CheckpointArgs& args, const std::string& output, bool time_range);

// Sets ro's checkpoint writer and interval, and under --resume checks that the scene is the one
// of the checkpoint (its fingerprint) and points ro.resume at the state. `scene_arg` and
// `output` as given on the command line. The writer sets *written to the file's path.
void setup_checkpoints(render::RenderOptions& ro, const CheckpointArgs& args, double every_s,
                       const std::string& scene_arg, const scene::Scene& scene, const std::string& output,
                       std::shared_ptr<std::string> written);

// The scene's fingerprint a checkpoint keeps (the scene file's hash, its triangle and vertex
// counts), also that of --save-photons files (render_photon_file.h).
std::string render_scene_fingerprint(const std::string& scene_arg, const scene::Scene& scene);

// After a complete render whose image is written: the checkpoint is no longer needed.
void remove_checkpoint(const CheckpointArgs& args);

}  // namespace vitrail::app
