#pragma once
// Image files: 8-bit sRGB-encoded PNG (libpng) and linear float EXR (OpenEXR). Both are
// encoded in memory and committed with write_file_atomically (core/paths.h): a failed or
// killed write leaves no file behind. libpng prints nothing (its errors become the one
// InputError line). Readers open regular files only (core/input_file.h).
#include <array>
#include <optional>
#include <string>

#include "vitrail/color/colorspace.h"
#include "vitrail/core/image.h"

namespace vitrail::io {

// Colour tags. `space` is the RGB space the pixels are in (null: sRGB), and the file says so,
// so that a viewer shows an Adobe RGB or ProPhoto image as such (docs/color.md §3):
//  - PNG: sRGB gets the sRGB chunk (with its gAMA and cHRM, PNG 1.2 §4.2.2.3); any other
//    space gets cHRM (its primaries and white) and gAMA (the exponent its transfer
//    approximates: 1/2.2 for the sRGB curve, 0.45 for Rec.2020's, 256/563 for Adobe RGB,
//    1/1.8 for ProPhoto, 1 for linear); a primary cHRM cannot hold (x or y < 0, x + y > 1:
//    ACES AP0's blue) leaves cHRM out;
//  - EXR with R, G, B channels: the `chromaticities` attribute (OpenEXR's standard attribute;
//    readers take Rec.709/sRGB primaries and D65 when it is absent).

// rgb: 3 channels in [0,1] (display-encoded already); values are clipped and rounded.
void write_png8(const std::string& path, const ImageF& rgb, const color::RgbColorSpace* space = nullptr);
// Any channel count: names given, or R,G,B(,A) / Y by default.
void write_exr(const std::string& path, const ImageF& image, const std::vector<std::string>& channel_names = {},
               const color::RgbColorSpace* space = nullptr);

// The colour tags of a file (for tests and tools): chromaticities r, g, b, white; for PNG
// also whether it has the sRGB chunk and its gAMA.
struct ColorTags {
    std::optional<std::array<color::Chromaticity, 4>> chromaticities;
    bool srgb = false;
    std::optional<double> gamma;
};
ColorTags read_png_color_tags(const std::string& path);
ColorTags read_exr_color_tags(const std::string& path);
// Reads an EXR's channels (in the given order; all channels if empty) as float.
ImageF read_exr(const std::string& path, std::vector<std::string>* channel_names = nullptr);
// Reads an 8-bit PNG as floats in [0,1] (no decoding of the transfer curve).
ImageF read_png(const std::string& path);

}  // namespace vitrail::io
