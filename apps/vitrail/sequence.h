#pragma once
// `vitrail render --time-range START END STEP`: a day as a film (README "A day as a film",
// issue 16 item 4). The frames share one set-up and, by default, one exposure (the auto
// exposure of the brightest frame, so the evening is darker than noon, as it was);
// `--exposure auto-per-frame` exposes each frame on its own. Besides the frames OUT_0000.png
// ...: a contact sheet (OUT_contact.png, the hour under each frame) and an H.264 video
// (OUT.mp4, through ffmpeg when it is installed; the frames only otherwise).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "output.h"
#include "vitrail/render/film.h"
#include "vitrail/render/stats.h"
#include "vitrail/scene/scene.h"

namespace vitrail::app {

struct SequenceArgs {
    std::string video;          // "": OUT.mp4 when ffmpeg is installed; "none": no video
    std::string contact_sheet;  // "": OUT_contact.png; "none": no sheet
    double fps = 4;
};

void add_sequence_options(CLI::App& cmd, SequenceArgs& args);
// Checked before anything renders: option values, output folders, and that the sequence
// options are only given with --time-range (`sequence`).
void validate_sequence_args(const SequenceArgs& args, const OutputArgs& out, const std::string& output, bool sequence);

// One frame of the sequence: the sun's time (ISO 8601, local) and its render (an MPI rank
// that does not write returns no film).
struct SequenceFrame {
    std::string iso_time;
};
using RenderFrame = std::function<std::unique_ptr<render::Film>(size_t frame, render::RenderStats& stats)>;

struct SequenceResult {
    bool interrupted = false;
    render::RenderStats stats;  // of the last frame rendered
    std::string last_written;   // the last frame file written
};

// Renders and writes the frames, then the contact sheet and the video. An interruption
// stops after the frame in flight; what was rendered is written (frames and sheet).
SequenceResult render_sequence(const std::vector<SequenceFrame>& frames, const RenderFrame& render_frame,
                               const scene::Scene& scene, const std::string& output, OutputKind kind,
                               const OutputArgs& out, const SequenceArgs& args);

// "OUT_0007.png" for frame 7 of OUT.png.
std::string frame_path(const std::string& output, size_t frame);
// The label under a frame: "HH:MM" of its local time, "MM-DD HH:MM" when the sequence spans
// more than one day.
std::string frame_label(const std::string& iso_time, bool with_date);

}  // namespace vitrail::app
