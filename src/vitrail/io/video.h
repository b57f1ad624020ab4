#pragma once
// H.264 video through Debian's ffmpeg, the one wrapper of that (optional) program: frames are
// piped to it raw (rgb24), so no temporary images are written. The video is written under a
// temporary name in the target folder and renamed when ffmpeg succeeded; nothing is left
// behind otherwise.
#include <string>
#include <vector>

#include "vitrail/core/image.h"

namespace vitrail::io {

// The ffmpeg program on PATH, or "" when there is none.
std::string find_ffmpeg();

// `frames`: display images (3 channels in [0,1], all the same size), `fps` > 0. Odd sizes are
// padded by one black row/column (H.264 4:2:0 needs even sizes). Throws std::runtime_error
// with ffmpeg's exit status when it fails or is missing.
void write_h264(const std::string& path, const std::vector<ImageF>& frames, double fps);

}  // namespace vitrail::io
