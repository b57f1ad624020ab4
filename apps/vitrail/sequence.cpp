#include "sequence.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "vitrail/color/tonemap.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/io/contact_sheet.h"
#include "vitrail/io/image_io.h"
#include "vitrail/io/video.h"

namespace vitrail::app {

namespace fs = std::filesystem;

std::string frame_path(const std::string& output, size_t frame) {
    const fs::path p(output);
    return (p.parent_path() / fmt::format("{}_{:04}{}", p.stem().string(), frame, p.extension().string())).string();
}

std::string frame_label(const std::string& iso, bool with_date) {
    const size_t t = iso.find('T');
    if (t == std::string::npos || t < 5 || iso.size() < t + 6) return iso;
    const std::string hm = iso.substr(t + 1, 5);
    return with_date ? iso.substr(t - 5, 5) + " " + hm : hm;
}

namespace {

std::string sibling(const std::string& output, const char* suffix, const char* ext) {
    const fs::path p(output);
    return (p.parent_path() / (p.stem().string() + suffix + ext)).string();
}

std::string video_path(const SequenceArgs& s, const std::string& output) {
    if (s.video == "none") return {};
    if (!s.video.empty()) return s.video;
    return io::find_ffmpeg().empty() ? std::string() : sibling(output, "", ".mp4");
}

std::string sheet_path(const SequenceArgs& s, const std::string& output) {
    if (s.contact_sheet == "none") return {};
    return s.contact_sheet.empty() ? sibling(output, "_contact", ".png") : s.contact_sheet;
}

std::string extension_of(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

}  // namespace

void add_sequence_options(CLI::App& cmd, SequenceArgs& a) {
    cmd.add_option("--video", a.video,
                   "With --time-range: H.264 video of the frames (default OUT.mp4 when ffmpeg is installed; none)");
    cmd.add_option("--contact-sheet", a.contact_sheet,
                   "With --time-range: the frames in a grid, the hour under each (default OUT_contact.png; none)");
    cmd.add_option("--fps", a.fps, "With --time-range: frames per second of the video")->capture_default_str();
}

void validate_sequence_args(const SequenceArgs& a, const OutputArgs& out, const std::string& output, bool sequence) {
    if (!sequence) {
        if (out.exposure == "auto-per-frame") input_error("--exposure auto-per-frame: only with --time-range");
        if (!a.video.empty()) input_error("--video: only with --time-range");
        if (!a.contact_sheet.empty()) input_error("--contact-sheet: only with --time-range");
        return;
    }
    if (!(a.fps > 0 && a.fps <= 240)) input_error("--fps: {} is outside (0, 240]", a.fps);
    if (!a.video.empty() && a.video != "none") {
        if (extension_of(a.video) != ".mp4") input_error("--video {}: expected an .mp4 file", a.video);
        if (io::find_ffmpeg().empty())
            input_error("--video {}: ffmpeg is not installed (apt-get install ffmpeg), or give --video none", a.video);
        check_output_file(a.video, "--video");
    }
    if (!a.contact_sheet.empty() && a.contact_sheet != "none") {
        if (extension_of(a.contact_sheet) != ".png")
            input_error("--contact-sheet {}: expected a .png file", a.contact_sheet);
        check_output_file(a.contact_sheet, "--contact-sheet");
    }
    (void)output;
}

SequenceResult render_sequence(const std::vector<SequenceFrame>& frames, const RenderFrame& render_frame,
                               const scene::Scene& scene, const std::string& output, OutputKind kind,
                               const OutputArgs& out, const SequenceArgs& args) {
    const auto& cam = scene.camera;
    // Every frame's XYZ image is kept until the end: the shared exposure needs them all.
    const double bytes = double(frames.size()) * cam.width * cam.height * 3 * sizeof(float);
    if (bytes > 8.0 * (1ull << 30))
        input_error(
            "--time-range: {} frames of {} x {} need {:.1f} GiB to be developed together; give fewer frames "
            "or a smaller image",
            frames.size(), cam.width, cam.height, bytes / double(1ull << 30));
    const std::optional<double> fixed_ev = fixed_exposure_ev100(scene, out);
    const bool per_frame = out.exposure == "auto-per-frame";
    // Frames are written when rendered unless they wait for the shared exposure (PNG, auto).
    const bool deferred = kind == OutputKind::Png && !fixed_ev && !per_frame;

    SequenceResult result;
    std::vector<ImageF> xyz_frames;
    std::vector<std::string> labels;
    const bool with_date = frames.size() > 1 && frames.front().iso_time.substr(0, frames.front().iso_time.find('T')) !=
                                                    frames.back().iso_time.substr(0, frames.back().iso_time.find('T'));
    for (size_t f = 0; f < frames.size(); ++f) {
        render::RenderStats stats;
        auto film = render_frame(f, stats);
        result.stats = stats;
        if (film) {
            const std::string path = frame_path(output, f);
            OutputArgs frame_out = out;
            if (!out.luminance_map.empty()) frame_out.luminance_map = frame_path(out.luminance_map, f);
            if (!out.falsecolor.empty()) frame_out.falsecolor = frame_path(out.falsecolor, f);
            ImageF xyz = film->xyz(scene.settings.spp);
            check_finite(xyz);
            if (deferred) {
                write_luminance_outputs(xyz, frame_out);
            } else {
                write_outputs(path, kind, *film, scene, frame_out);
                result.last_written = path;
            }
            // The image the frame's PNG shows (denoised unless --denoise off; render/denoise.h).
            xyz_frames.push_back(output_xyz(*film, scene, out, kind));
            labels.push_back(frame_label(frames[f].iso_time, with_date));
            log::note(fmt::format("frame {} of {}: {} -> {}", f + 1, frames.size(), frames[f].iso_time, path));
        }
        if (stats.interrupted) {
            result.interrupted = true;
            break;
        }
    }
    if (xyz_frames.empty()) return result;  // an MPI rank that does not write

    // The shared exposure: the auto exposure of the brightest frame (the highest EV100).
    std::optional<double> ev = fixed_ev;
    if (!fixed_ev && !per_frame) {
        double key = color::DevelopSettings{}.auto_key, best = -1e300;
        for (const ImageF& xyz : xyz_frames) best = std::max(best, color::auto_exposure_ev100(xyz, key));
        ev = best;
        log::note(
            fmt::format("sequence exposure EV100 {:.2f} (the brightest frame's; --exposure auto-per-frame for "
                        "one per frame)",
                        *ev));
    }
    std::vector<ImageF> display;
    display.reserve(xyz_frames.size());
    for (size_t f = 0; f < xyz_frames.size(); ++f) {
        display.push_back(develop_display(xyz_frames[f], scene, out, per_frame ? std::nullopt : ev));
        if (deferred) {
            io::write_png8(frame_path(output, f), display.back(), output_colorspace(scene, out));
            result.last_written = frame_path(output, f);
        }
        xyz_frames[f] = ImageF();
    }
    if (const std::string sheet = sheet_path(args, output); !sheet.empty()) {
        io::write_png8(sheet, io::contact_sheet(display, labels), output_colorspace(scene, out));
        log::note(fmt::format("contact sheet -> {}", sheet));
    }
    if (result.interrupted) return result;
    if (const std::string video = video_path(args, output); !video.empty()) {
        try {
            io::write_h264(video, display, args.fps);
            log::note(fmt::format("video ({} frames, {} fps) -> {}", display.size(), args.fps, video));
        } catch (const std::runtime_error& e) {
            if (!args.video.empty()) throw;  // asked for by name: the render fails
            log::warning(fmt::format("no video: {}", e.what()));
        }
    } else if (args.video.empty()) {
        log::note("no video: ffmpeg is not installed (the frames and the contact sheet are written)");
    }
    return result;
}

}  // namespace vitrail::app
