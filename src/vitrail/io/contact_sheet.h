#pragma once
// A contact sheet: the frames of a sequence as thumbnails in a grid, each with its label (the
// hour) underneath, as `vitrail render --time-range` writes it (README "A day as a film").
#include <string>
#include <vector>

#include "vitrail/core/image.h"

namespace vitrail::io {

struct ContactSheetLayout {
    int thumb_width = 240;  // thumbnails are box-filtered down to this width (never up)
    int columns = 0;        // 0: about square, ceil(sqrt(n))
    int gap = 6;            // pixels between and around thumbnails
    int label_scale = 2;    // image pixels per font pixel (core/bitmap_font.h); less if a label is wider than a thumbnail
};

// `frames`: display images (3 channels in [0,1], all the same size); `labels`: one per frame.
ImageF contact_sheet(const std::vector<ImageF>& frames, const std::vector<std::string>& labels,
                     const ContactSheetLayout& layout = {});

// Box-filtered reduction of a display image to `width` pixels across (aspect kept).
ImageF downscale(const ImageF& image, int width);

}  // namespace vitrail::io
