#include "vitrail/color/tonemap.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fmt/format.h>

#include "vitrail/core/bitmap_font.h"
#include "vitrail/core/error.h"

namespace vitrail::color {

Tonemap parse_tonemap(const std::string& name) {
    std::string n = name;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    if (n == "none" || n == "clip") return Tonemap::None;
    if (n == "reinhard") return Tonemap::Reinhard;
    if (n == "aces") return Tonemap::Aces;
    input_error("unknown tone map '{}' (expected none, reinhard or aces)", name);
}

double tonemap_reinhard(double l) { return l > 0 ? l / (1.0 + l) : 0.0; }

double tonemap_aces(double x) {
    if (!(x > 0)) return 0.0;
    const double v = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
    return std::clamp(v, 0.0, 1.0);
}

double exposure_scale(double ev100) { return 1.0 / (1.2 * std::exp2(ev100)); }

double log_average_luminance(const ImageF& img) {
    const int ch = img.channels == 1 ? 0 : 1;
    const double delta = 1e-4;
    double sum = 0;
    size_t n = 0;
    for (size_t i = static_cast<size_t>(ch); i < img.data.size(); i += static_cast<size_t>(img.channels)) {
        const double l = img.data[i];
        // Pixels with no light at all (the void past a model, the night sky) carry no
        // information about the scene's key and would drag the average to 0: skip them.
        if (!std::isfinite(l) || !(l > 0.0)) continue;
        sum += std::log(delta + l);
        ++n;
    }
    return n ? std::exp(sum / static_cast<double>(n)) : 0.0;
}

double auto_exposure_ev100(const ImageF& xyz, double key) {
    const double lavg = std::max(log_average_luminance(xyz), 1e-4);
    // key = lavg / (1.2 * 2^EV)  ->  EV = log2(lavg / (1.2 key))
    return std::log2(lavg / (1.2 * key));
}

namespace {
Mat3d xyz_to_output(const DevelopSettings& s) {
    const RgbColorSpace& cs = *s.colorspace;
    if (!s.white_balance_xyz) return cs.xyz_to_rgb();
    return cs.xyz_to_rgb() * adaptation_matrix(s.adaptation, *s.white_balance_xyz, cs.white_xyz());
}
void check_xyz(const ImageF& img) {
    if (img.channels != 3) input_error("expected a 3-channel XYZ image, got {} channels", img.channels);
}
}  // namespace

ImageF to_linear_rgb(const ImageF& xyz, const DevelopSettings& s) {
    check_xyz(xyz);
    const Mat3d m = xyz_to_output(s);
    ImageF out(xyz.width, xyz.height, 3);
    for (size_t i = 0; i < xyz.data.size(); i += 3) m.apply(&xyz.data[i], &out.data[i]);
    return out;
}

ImageF develop(const ImageF& xyz, const DevelopSettings& s, double* used_ev100) {
    check_xyz(xyz);
    const RgbColorSpace& cs = *s.colorspace;
    const Mat3d m = xyz_to_output(s);
    const double ev = s.exposure_ev100 ? *s.exposure_ev100 : auto_exposure_ev100(xyz, s.auto_key);
    if (used_ev100) *used_ev100 = ev;
    const double k = exposure_scale(ev) * std::exp2(s.compensation_ev);
    const auto& yrow = cs.rgb_to_xyz()[1];
    ImageF out(xyz.width, xyz.height, 3);
    for (size_t i = 0; i < xyz.data.size(); i += 3) {
        float rgb[3];
        m.apply(&xyz.data[i], rgb);
        double v[3];
        for (int c = 0; c < 3; ++c) v[c] = std::isfinite(rgb[c]) ? std::max(0.0, rgb[c] * k) : 0.0;
        switch (s.tonemap) {
            case Tonemap::None: break;
            case Tonemap::Reinhard: {
                const double l = yrow[0] * v[0] + yrow[1] * v[1] + yrow[2] * v[2];
                const double f = l > 0 ? tonemap_reinhard(l) / l : 0.0;
                for (double& c : v) c *= f;
                break;
            }
            case Tonemap::Aces:
                for (double& c : v) c = tonemap_aces(c);
                break;
        }
        for (int c = 0; c < 3; ++c) out.data[i + c] = static_cast<float>(encode(cs.transfer(), std::min(1.0, v[c])));
    }
    return out;
}

ImageF luminance_of(const ImageF& xyz) {
    check_xyz(xyz);
    ImageF out(xyz.width, xyz.height, 1);
    for (size_t i = 0, j = 0; i < xyz.data.size(); i += 3, ++j) out.data[j] = xyz.data[i + 1];
    return out;
}

// ---- false colour ----------------------------------------------------------------------------

namespace {
void put(ImageF& img, int x, int y, const float* rgb) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    float* p = img.pixel(x, y);
    for (int c = 0; c < 3; ++c) p[c] = rgb[c];
}

// Palette from dark blue (min) through blue, cyan, green, yellow, red to white (max).
void palette(double t, float* rgb) {
    static const double stops[][4] = {{0.00, 0.0, 0.0, 0.5}, {0.17, 0.0, 0.0, 1.0}, {0.34, 0.0, 1.0, 1.0},
                                      {0.50, 0.0, 1.0, 0.0}, {0.67, 1.0, 1.0, 0.0}, {0.84, 1.0, 0.0, 0.0},
                                      {1.00, 1.0, 1.0, 1.0}};
    t = std::clamp(t, 0.0, 1.0);
    int i = 0;
    while (i < 5 && t > stops[i + 1][0]) ++i;
    const double f = (t - stops[i][0]) / (stops[i + 1][0] - stops[i][0]);
    for (int c = 0; c < 3; ++c)
        rgb[c] = static_cast<float>(stops[i][c + 1] + f * (stops[i + 1][c + 1] - stops[i][c + 1]));
}

std::string tick_label(double v) {
    std::string s = fmt::format("{:g}", v);
    return s;
}
}  // namespace

void draw_label(ImageF& rgb, int x, int yc, const std::string& text, int scale, const float* color) {
    draw_text_centred(rgb, x, yc, text, color, scale);
}

ImageF falsecolor(const ImageF& lum, float min_cd_m2, float max_cd_m2, const char* unit) {
    if (!(min_cd_m2 > 0.0f) || !(max_cd_m2 > min_cd_m2))
        input_error("false colour range {}..{} cd/m^2: need 0 < min < max", min_cd_m2, max_cd_m2);
    if (lum.channels != 1) input_error("false colour needs a 1-channel luminance image, got {} channels", lum.channels);
    const double lmin = std::log10(min_cd_m2), lmax = std::log10(max_cd_m2);
    auto t_of = [&](double l) { return l > 0 ? (std::log10(l) - lmin) / (lmax - lmin) : 0.0; };

    const int s = std::max(1, std::min(4, lum.height / 160));  // glyph scale
    const int margin = 8 * s, bar_w = 14 * s, label_w = 6 * s * 7;
    const int panel_w = margin + bar_w + 4 * s + label_w + margin;
    const int height = std::max(lum.height, 40 * 7 * s / 4 + 2 * margin + 24 * s);
    ImageF out(lum.width + panel_w, height, 3);
    for (int y = 0; y < lum.height; ++y)
        for (int x = 0; x < lum.width; ++x) {
            const float l = lum.pixel(x, y)[0];
            palette(std::isfinite(l) ? t_of(l) : 1.0, out.pixel(x, y));
        }
    // Legend: title, bar from max (top) to min (bottom), ticks at each decade and the ends.
    const float white[3] = {1, 1, 1};
    const int x0 = lum.width + margin;
    const int top = margin + 12 * s, bottom = height - margin - 4 * s;
    draw_text_centred(out, x0, margin + 3 * s, unit, white, s);
    for (int y = top; y <= bottom; ++y) {
        float rgb[3];
        palette(1.0 - double(y - top) / (bottom - top), rgb);
        for (int x = x0; x < x0 + bar_w; ++x) put(out, x, y, rgb);
    }
    auto tick = [&](double v) {
        const double t = (std::log10(v) - lmin) / (lmax - lmin);
        const int y = bottom - static_cast<int>(std::lround(t * (bottom - top)));
        for (int x = x0 + bar_w; x < x0 + bar_w + 3 * s; ++x)
            for (int dy = 0; dy < s; ++dy) put(out, x, y + dy, white);
        draw_text_centred(out, x0 + bar_w + 4 * s, y, tick_label(v), white, s);
    };
    std::vector<double> ticks{min_cd_m2};
    for (int e = static_cast<int>(std::ceil(lmin + 1e-9)); e <= static_cast<int>(std::floor(lmax - 1e-9)); ++e)
        ticks.push_back(std::pow(10.0, e));
    ticks.push_back(max_cd_m2);
    // Skip labels that would overlap the previous one (at least 9 glyph rows apart).
    int last_y = 1 << 30;
    for (double v : ticks) {
        const double t = (std::log10(v) - lmin) / (lmax - lmin);
        const int y = bottom - static_cast<int>(std::lround(t * (bottom - top)));
        if (std::abs(last_y - y) < 9 * s && v != ticks.back()) continue;
        if (v == ticks.back() && std::abs(last_y - y) < 9 * s) continue;
        tick(v);
        last_y = y;
    }
    return out;
}

}  // namespace vitrail::color
