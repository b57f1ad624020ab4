#pragma once
// `vitrail render` options that pick pixels of the frame: --crop (render a sub-rectangle only;
// its pixels equal the full render's) and the spectrophotometer (--spectrophotometer RECT
// --spectro-out FILE.csv: the mean spectral radiance over a pixel rectangle, per wavelength bin;
// docs/scene-format.md, "Outputs").
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "vitrail/render/film.h"
#include "vitrail/scene/scene.h"

namespace vitrail::app {

struct RegionArgs {
    std::string crop;          // X0:Y0:X1:Y1 of the frame
    std::string spectro_rect;  // X0:Y0:X1:Y1 of the frame
    std::string spectro_out;   // CSV
    std::optional<int> spectro_bins;
};

struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
// "X0:Y0:X1:Y1" -> a rectangle with 0 <= X0 < X1 <= width, 0 <= Y0 < Y1 <= height; InputError
// naming the option otherwise.
PixelRect parse_pixel_rect(const std::string& text, const char* option, int width, int height);

void add_region_options(CLI::App& cmd, RegionArgs& args);
// After the camera is final (width, height, prepare()): the crop. InputError on a bad rectangle.
void apply_crop(const RegionArgs& args, scene::Camera& camera);
// Validates the spectrophotometer options against the (cropped) camera and the film's spectral
// bins of the image outputs (0: none); returns the bins the film needs.
int spectro_film_bins(const RegionArgs& args, const scene::Camera& camera, int image_bins);
// Writes the CSV (when asked for): wavelength bin, mean spectral radiance over the rectangle.
void write_spectrophotometer(const RegionArgs& args, const render::Film& film, const scene::Scene& scene);

}  // namespace vitrail::app
