// Daily curves and day x hour heat maps (analysis/plot.h).
#include "vitrail/analysis/plot.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "vitrail/color/develop.h"
#include "vitrail/core/bitmap_font.h"
#include "vitrail/color/tonemap.h"

namespace vitrail::analysis {

namespace {
void put(ImageF& img, int x, int y, const float* c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    float* p = img.pixel(x, y);
    for (int i = 0; i < 3; ++i) p[i] = c[i];
}
// A line two pixels thick (DDA).
void line(ImageF& img, double x0, double y0, double x1, double y1, const float* c) {
    const int n = static_cast<int>(std::ceil(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)))) + 1;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))),
                  y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
        put(img, x, y, c);
        put(img, x + 1, y, c);
        put(img, x, y + 1, c);
    }
}
// 1, 2 or 5 times a power of ten, at least v.
double nice_ceiling(double v) {
    if (!(v > 0)) return 1.0;
    const double e = std::pow(10.0, std::floor(std::log10(v)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * e >= v) return m * e;
    return 10 * e;
}
}  // namespace

ImageF daily_curves(const std::vector<PlotPoint>& series, int width, int height) {
    ImageF img(width, height, 3);
    std::fill(img.data.begin(), img.data.end(), 1.0f);
    const float black[3] = {0, 0, 0}, grey[3] = {0.85f, 0.85f, 0.85f};
    const int left = 70, right = 20, top = 24, bottom = 36;
    const int pw = width - left - right, ph = height - top - bottom;
    double ymax = 0;
    int days = 1;
    for (const auto& p : series) {
        ymax = std::max(ymax, p.lux);
        days = std::max(days, p.day + 1);
    }
    ymax = nice_ceiling(ymax);
    auto X = [&](double h) { return left + h / 24.0 * pw; };
    auto Y = [&](double lux) { return top + ph - lux / ymax * ph; };
    // Grid, axes and labels: hours every 3 h, five illuminance ticks.
    for (int h = 0; h <= 24; h += 3) {
        for (int y = top; y <= top + ph; ++y) put(img, static_cast<int>(X(h)), y, grey);
        color::draw_label(img, static_cast<int>(X(h)) - (h >= 10 ? 6 : 3), top + ph + 14, fmt::format("{}", h), 1,
                          black);
    }
    for (int i = 0; i <= 5; ++i) {
        const double v = ymax * i / 5;
        for (int x = left; x <= left + pw; ++x) put(img, x, static_cast<int>(Y(v)), grey);
        const std::string label = fmt::format("{:g}", v);
        color::draw_label(img, left - 8 - 6 * static_cast<int>(label.size()), static_cast<int>(Y(v)), label, 1, black);
    }
    line(img, left, top, left, top + ph, black);
    line(img, left, top + ph, left + pw, top + ph, black);
    color::draw_label(img, 8, 10, "lux", 2, black);
    color::draw_label(img, left + pw - 4, top + ph + 28, "h", 2, black);
    // One curve per day, blue (first day) to red (last).
    std::map<int, std::vector<const PlotPoint*>> by_day;
    for (const auto& p : series) by_day[p.day].push_back(&p);
    for (auto& [day, pts] : by_day) {
        std::sort(pts.begin(), pts.end(), [](const PlotPoint* a, const PlotPoint* b) { return a->hour < b->hour; });
        const float t = days > 1 ? float(day) / (days - 1) : 0.0f;
        const float c[3] = {0.1f + 0.8f * t, 0.2f, 0.9f - 0.8f * t};
        for (size_t i = 1; i < pts.size(); ++i)
            line(img, X(pts[i - 1]->hour), Y(pts[i - 1]->lux), X(pts[i]->hour), Y(pts[i]->lux), c);
    }
    return img;
}

ImageF day_hour_heat_map(const std::vector<PlotPoint>& series, int days, int rows_per_day) {
    days = std::max(days, 1);
    rows_per_day = std::max(rows_per_day, 1);
    const int cw = std::max(1, 730 / days), rh = std::max(1, 360 / rows_per_day);
    ImageF lum(days * cw, rows_per_day * rh, 1);
    for (const auto& p : series) {
        // 1e-6 of a row: an hour computed as 9.9999999 from a Julian day belongs to 10 h.
        const int row =
            std::clamp(static_cast<int>(std::floor(p.hour / 24.0 * rows_per_day + 1e-6)), 0, rows_per_day - 1);
        for (int y = row * rh; y < (row + 1) * rh; ++y)
            for (int x = p.day * cw; x < std::min(lum.width, (p.day + 1) * cw); ++x)
                lum.pixel(x, y)[0] = static_cast<float>(p.lux);
    }
    double lo = 1, hi = 10;
    bool lit = false;
    for (float v : lum.data) lit |= v > 0;
    if (lit) std::tie(lo, hi) = color::falsecolor_auto_range(lum);
    const ImageF map = color::falsecolor(lum, static_cast<float>(lo), static_cast<float>(hi), "lux");

    // Axes: the hours on the left (every 6 h), the days below (about eight labels, numbered
    // from 1), white on the legend's dark ground.
    const int left = 40, top = 6, bottom = 22;
    ImageF out(map.width + left, map.height + top + bottom, 3);
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x)
            for (int c = 0; c < 3; ++c) out.pixel(left + x, top + y)[c] = map.pixel(x, y)[c];
    const float white[3] = {1, 1, 1};
    for (int h = 0; h <= 24; h += 6) {
        const int y = top + std::min(lum.height - 1, h * lum.height / 24);
        for (int x = left - 4; x < left; ++x)
            for (int c = 0; c < 3; ++c) out.pixel(x, y)[c] = 1;
        const std::string label = fmt::format("{}h", h);
        color::draw_label(out, left - 6 - text_width(label), y, label, 1, white);
    }
    int step = 1;
    for (int s : {1, 2, 5, 7, 10, 14, 30, 61, 91})
        if (days / s <= 8) {
            step = s;
            break;
        }
    if (days / step > 8) step = (days + 7) / 8;
    for (int d = 0; d < days; d += step) {
        const int x = left + d * cw + cw / 2;
        for (int y = top + lum.height; y < top + lum.height + 4; ++y)
            for (int c = 0; c < 3; ++c) out.pixel(x, y)[c] = 1;
        const std::string label = fmt::format("{}", d + 1);
        color::draw_label(out, x - text_width(label) / 2, top + lum.height + 12, label, 1, white);
    }
    color::draw_label(out, 4, top + lum.height + 12, "DAY", 1, white);
    return out;
}

}  // namespace vitrail::analysis
