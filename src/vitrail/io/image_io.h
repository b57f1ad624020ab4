#pragma once
// Image files: 8-bit sRGB-encoded PNG (libpng) and linear float EXR (OpenEXR). Both are
// encoded in memory and committed with write_file_atomically (core/paths.h): a failed or
// killed write leaves no file behind. libpng prints nothing (its errors become the one
// InputError line). Readers open regular files only (core/input_file.h).
#include <string>

#include "vitrail/core/image.h"

namespace vitrail::io {

// rgb: 3 channels in [0,1] (display-encoded already); values are clipped and rounded.
void write_png8(const std::string& path, const ImageF& rgb);
// Any channel count: names given, or R,G,B(,A) / Y by default.
void write_exr(const std::string& path, const ImageF& image, const std::vector<std::string>& channel_names = {});
// Reads an EXR's channels (in the given order; all channels if empty) as float.
ImageF read_exr(const std::string& path, std::vector<std::string>* channel_names = nullptr);
// Reads an 8-bit PNG as floats in [0,1] (no decoding of the transfer curve).
ImageF read_png(const std::string& path);

}  // namespace vitrail::io
