#include "vitrail/io/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vitrail/core/bitmap_font.h"

namespace vitrail::io {

ImageF downscale(const ImageF& img, int width) {
    if (width >= img.width) return img;
    const int height = std::max(1, static_cast<int>(std::lround(double(img.height) * width / img.width)));
    ImageF out(width, height, img.channels);
    for (int y = 0; y < height; ++y) {
        const int y0 = y * img.height / height, y1 = std::max(y0 + 1, (y + 1) * img.height / height);
        for (int x = 0; x < width; ++x) {
            const int x0 = x * img.width / width, x1 = std::max(x0 + 1, (x + 1) * img.width / width);
            float* o = out.pixel(x, y);
            for (int sy = y0; sy < y1; ++sy)
                for (int sx = x0; sx < x1; ++sx) {
                    const float* p = img.pixel(sx, sy);
                    for (int c = 0; c < img.channels; ++c) o[c] += p[c];
                }
            const float n = static_cast<float>((y1 - y0) * (x1 - x0));
            for (int c = 0; c < img.channels; ++c) o[c] /= n;
        }
    }
    return out;
}

ImageF contact_sheet(const std::vector<ImageF>& frames, const std::vector<std::string>& labels,
                     const ContactSheetLayout& layout) {
    if (frames.empty()) throw std::invalid_argument("contact_sheet: no frames");
    if (labels.size() != frames.size()) throw std::invalid_argument("contact_sheet: one label per frame");
    const int n = static_cast<int>(frames.size());
    const int cols = layout.columns > 0 ? std::min(layout.columns, n)
                                        : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    const int rows = (n + cols - 1) / cols;
    std::vector<ImageF> thumbs;
    thumbs.reserve(frames.size());
    for (const ImageF& f : frames) {
        if (f.channels != 3 || f.width != frames[0].width || f.height != frames[0].height)
            throw std::invalid_argument("contact_sheet: frames of different sizes");
        thumbs.push_back(downscale(f, std::max(1, layout.thumb_width)));
    }
    const int tw = thumbs[0].width, th = thumbs[0].height, gap = layout.gap;
    // Labels as large as asked, but no wider than a thumbnail (the widest label decides).
    int scale = std::max(1, layout.label_scale);
    for (const std::string& label : labels)
        while (scale > 1 && text_width(label, scale) > tw) --scale;
    const int label_h = kGlyphHeight * scale + 2 * gap;
    ImageF sheet(gap + cols * (tw + gap), gap + rows * (th + label_h), 3);
    std::fill(sheet.data.begin(), sheet.data.end(), 0.12f);  // dark grey paper
    const float white[3] = {0.95f, 0.95f, 0.95f};
    for (int i = 0; i < n; ++i) {
        const int x0 = gap + (i % cols) * (tw + gap), y0 = gap + (i / cols) * (th + label_h);
        for (int y = 0; y < th; ++y)
            for (int x = 0; x < tw; ++x) {
                const float* p = thumbs[size_t(i)].pixel(x, y);
                float* o = sheet.pixel(x0 + x, y0 + y);
                for (int c = 0; c < 3; ++c) o[c] = p[c];
            }
        const std::string& label = labels[size_t(i)];
        const int lx = x0 + (tw - text_width(label, scale)) / 2;
        draw_text(sheet, lx, y0 + th + gap, label, white, scale);
    }
    return sheet;
}

}  // namespace vitrail::io
