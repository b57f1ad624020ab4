#include "vitrail/scene/texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "vitrail/color/colorspace.h"
#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/io/mhdri.h"
#include "vitrail/io/spectral_exr.h"

#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_NO_STDIO_WARNINGS
#include <stb/stb_image.h>

namespace vitrail::scene {

namespace {
constexpr int kN = spectral::kSpectrumSamples;
constexpr int64_t kMaxTexels = int64_t(1) << 26;  // 64 Mtexel (12 bytes each once fitted)
}  // namespace

SpectralTexture SpectralTexture::tabulated(int width, int height, float lambda0_nm, float step_nm, int bins,
                                           std::vector<float> values, TextureFilter filter, TextureWrap wrap,
                                           std::string source) {
    if (width < 1 || height < 1 || bins < 1 || !(step_nm > 0) ||
        values.size() != static_cast<size_t>(width) * height * bins)
        input_error("{}: inconsistent spectral texture size", source);
    SpectralTexture t;
    t.m_width = width;
    t.m_height = height;
    t.m_lambda0 = lambda0_nm;
    t.m_step = step_nm;
    t.m_inv_step = 1.0f / step_nm;
    t.m_bins = bins;
    t.m_values = std::move(values);
    t.m_filter = filter;
    t.set_wrap(wrap, wrap);
    t.m_source = std::move(source);
    t.update_max();
    return t;
}

SpectralTexture SpectralTexture::sigmoid(int width, int height, std::vector<color::SigmoidPolynomial> coeffs,
                                         TextureFilter filter, TextureWrap wrap, std::string source) {
    if (width < 1 || height < 1 || coeffs.size() != static_cast<size_t>(width) * height)
        input_error("{}: inconsistent texture size", source);
    SpectralTexture t;
    t.m_width = width;
    t.m_height = height;
    t.m_sigmoids = std::move(coeffs);
    t.m_filter = filter;
    t.set_wrap(wrap, wrap);
    t.m_source = std::move(source);
    t.update_max();
    return t;
}

void SpectralTexture::update_max() {
    m_max = 0.0f;
    for (float v : m_values) m_max = std::max(m_max, v);
    for (const auto& s : m_sigmoids) m_max = std::max(m_max, s.max_value());
}

int SpectralTexture::wrap_index(int i, int n, TextureWrap wrap) {
    if (wrap == TextureWrap::kClamp) return std::clamp(i, 0, n - 1);
    if (wrap == TextureWrap::kMirror) {  // ..., 1, 0 | 0, 1, ..., n - 1 | n - 1, n - 2, ...
        i %= 2 * n;
        if (i < 0) i += 2 * n;
        return i < n ? i : 2 * n - 1 - i;
    }
    i %= n;
    return i < 0 ? i + n : i;
}

float SpectralTexture::texel(int x, int y, float lambda_nm) const {
    const size_t t = texel_index(x, y);
    if (!m_sigmoids.empty()) return m_sigmoids[t](lambda_nm);
    const float b = std::clamp((lambda_nm - m_lambda0) * m_inv_step, 0.0f, static_cast<float>(m_bins - 1));
    const int i = std::min(static_cast<int>(b), m_bins - 2 < 0 ? 0 : m_bins - 2);
    const float f = m_bins > 1 ? b - static_cast<float>(i) : 0.0f;
    const float* v = m_values.data() + t * m_bins;
    return m_bins > 1 ? v[i] + f * (v[i + 1] - v[i]) : v[0];
}

SampledSpectrum SpectralTexture::lookup(Vec2f uv, const SampledWavelengths& w) const {
    SampledSpectrum r(0.0f);
    if (m_width == 0) return r;
    // Into [0, 1] first (keeps the float -> int conversions in range; NaN -> 0).
    auto fold = [](float x, TextureWrap wrap) {
        if (!std::isfinite(x)) return 0.0f;
        if (wrap == TextureWrap::kMirror) {
            const float m = x - 2.0f * std::floor(0.5f * x);  // [0, 2)
            return m <= 1.0f ? m : 2.0f - m;
        }
        return wrap == TextureWrap::kRepeat ? x - std::floor(x) : std::clamp(x, 0.0f, 1.0f);
    };
    uv = {fold(uv.x, m_wrap_u), fold(uv.y, m_wrap_v)};
    // Texel coordinates: x right, y down from the top (v = 1).
    const float fx = uv.x * static_cast<float>(m_width), fy = (1.0f - uv.y) * static_cast<float>(m_height);
    int xs[4], ys[4];
    float ws[4];
    int taps = 1;
    if (m_filter == TextureFilter::kNearest) {
        xs[0] = static_cast<int>(std::floor(fx));
        ys[0] = static_cast<int>(std::floor(fy));
        ws[0] = 1.0f;
    } else {
        const float gx = fx - 0.5f, gy = fy - 0.5f;
        const float x0 = std::floor(gx), y0 = std::floor(gy);
        const float tx = gx - x0, ty = gy - y0;
        const int ix = static_cast<int>(x0), iy = static_cast<int>(y0);
        xs[0] = ix, ys[0] = iy, ws[0] = (1 - tx) * (1 - ty);
        xs[1] = ix + 1, ys[1] = iy, ws[1] = tx * (1 - ty);
        xs[2] = ix, ys[2] = iy + 1, ws[2] = (1 - tx) * ty;
        xs[3] = ix + 1, ys[3] = iy + 1, ws[3] = tx * ty;
        taps = 4;
    }
    if (!m_sigmoids.empty()) {
        for (int k = 0; k < taps; ++k) {
            if (ws[k] == 0.0f) continue;
            const auto& s = m_sigmoids[texel_index(xs[k], ys[k])];
            for (int j = 0; j < kN; ++j) r[j] += ws[k] * s(w.lambda[j]);
        }
        return r;
    }
    // Bin index and fraction per wavelength, once for all taps.
    int bi[kN];
    float bf[kN];
    for (int j = 0; j < kN; ++j) {
        const float b = std::clamp((w.lambda[j] - m_lambda0) * m_inv_step, 0.0f, static_cast<float>(m_bins - 1));
        bi[j] = m_bins > 1 ? std::min(static_cast<int>(b), m_bins - 2) : 0;
        bf[j] = m_bins > 1 ? b - static_cast<float>(bi[j]) : 0.0f;
    }
    for (int k = 0; k < taps; ++k) {
        if (ws[k] == 0.0f) continue;
        const float* v = m_values.data() + texel_index(xs[k], ys[k]) * m_bins;
        for (int j = 0; j < kN; ++j) {
            const float a = v[bi[j]], b = m_bins > 1 ? v[bi[j] + 1] : a;
            r[j] += ws[k] * (a + bf[j] * (b - a));
        }
    }
    return r;
}

float SpectralTexture::lookup(Vec2f uv, float lambda_nm) const {
    SampledWavelengths w;
    w.lambda.fill(lambda_nm);
    w.pdf.fill(1.0f);
    return lookup(uv, w)[0];
}

namespace {
// An 8-bit PNG or JPEG with `channels` channels per texel (stb_image; freed by the caller).
unsigned char* load_8bit(const std::string& path, int channels, int& w, int& h) {
    check_regular_input(path, "texture file");
    int n = 0;
    if (!stbi_info(path.c_str(), &w, &h, &n))
        input_error("{}: not a readable PNG or JPEG image ({})", path, stbi_failure_reason());
    if (static_cast<int64_t>(w) * h > kMaxTexels)
        input_error("{}: {} x {} texels is more than the limit of {} texels", path, w, h, kMaxTexels);
    unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, channels);
    if (!px) input_error("{}: not a readable PNG or JPEG image ({})", path, stbi_failure_reason());
    return px;
}
}  // namespace

SpectralTexture load_channel_texture(const std::string& path, int channel, float scale, TextureFilter filter,
                                     TextureWrap wrap) {
    int w = 0, h = 0;
    unsigned char* px = load_8bit(path, 4, w, h);
    std::vector<float> values(static_cast<size_t>(w) * h);
    for (size_t i = 0; i < values.size(); ++i) values[i] = std::min(px[4 * i + channel] / 255.0f * scale, 1.0f);
    stbi_image_free(px);
    return SpectralTexture::tabulated(w, h, 360.0f, 1.0f, 1, std::move(values), filter, wrap, path);
}

SpectralTexture load_rgb_texture(const std::string& path, float scale, TextureFilter filter, TextureWrap wrap,
                                 bool srgb) {
    int w = 0, h = 0;
    unsigned char* px = load_8bit(path, 3, w, h);
    // sRGB decode (or not) through a 256-entry table, then one fit per distinct texel value.
    float lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = srgb ? static_cast<float>(color::srgb_decode(i / 255.0)) : i / 255.0f;
    const auto& up = color::RgbToSpectrum::srgb();
    std::vector<color::SigmoidPolynomial> coeffs(static_cast<size_t>(w) * h);
    for (size_t i = 0; i < coeffs.size(); ++i) {
        const unsigned char* p = px + 3 * i;
        coeffs[i] = up.fit(std::min(lut[p[0]] * scale, 1.0f), std::min(lut[p[1]] * scale, 1.0f),
                           std::min(lut[p[2]] * scale, 1.0f));
    }
    stbi_image_free(px);
    return SpectralTexture::sigmoid(w, h, std::move(coeffs), filter, wrap, path);
}

SpectralTexture load_spectral_texture(const std::string& path, float scale, TextureFilter filter, TextureWrap wrap) {
    check_regular_input(path, "spectral texture file");
    // A Virtuelium .mhdri (io/mhdri.h) or a spectral EXR, by extension.
    const io::SpectralImage im =
        io::has_mhdri_extension(path) ? io::read_spectral_mhdri(path) : io::read_spectral_exr(path).image;
    const auto& l = im.wavelengths_nm;
    if (l.empty()) input_error("{}: no spectral channels", path);
    float step = 5.0f;
    for (size_t i = 1; i < l.size(); ++i) step = std::min(step, l[i] - l[i - 1]);
    step = std::max(step, 1.0f);
    const float lo = l.front(), hi = l.back();
    const int bins = l.size() == 1 ? 1 : static_cast<int>(std::ceil((hi - lo) / step - 1e-3f)) + 1;
    if (bins > 1) step = (hi - lo) / static_cast<float>(bins - 1);
    std::vector<float> values(static_cast<size_t>(im.width) * im.height * bins);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const float* src = im.pixel(x, y);
            float* dst = values.data() + (static_cast<size_t>(y) * im.width + x) * bins;
            size_t k = 0;
            for (int b = 0; b < bins; ++b) {
                const float lambda = lo + static_cast<float>(b) * step;
                while (k + 2 < l.size() && l[k + 1] < lambda) ++k;
                float v = src[k];
                if (l.size() > 1) {
                    const float t = std::clamp((lambda - l[k]) / (l[k + 1] - l[k]), 0.0f, 1.0f);
                    v = src[k] + t * (src[k + 1] - src[k]);
                }
                if (!std::isfinite(v) || v < 0)
                    input_error("{}: texel ({}, {}) has a negative or non-finite value", path, x, y);
                dst[b] = v * scale;
            }
        }
    return SpectralTexture::tabulated(im.width, im.height, lo, step, bins, std::move(values), filter, wrap, path);
}

SpectralTexture texture_from_points(const std::vector<MeasuredPoint>& points, PointInterpolation mode, int resolution,
                                    float power, TextureWrap wrap, std::string source) {
    if (points.empty()) input_error("{}: no measured points", source);
    constexpr float kLo = 300.0f, kStep = 5.0f;
    constexpr int kBins = 161;  // 300-1100 nm
    // The points' spectra on the bin grid, once.
    std::vector<float> pts(points.size() * kBins);
    for (size_t i = 0; i < points.size(); ++i)
        for (int b = 0; b < kBins; ++b) pts[i * kBins + b] = points[i].spectrum(kLo + kStep * static_cast<float>(b));
    const int res = resolution;
    std::vector<float> values(static_cast<size_t>(res) * res * kBins, 0.0f);
    std::vector<double> wts(points.size());
    SpectralTexture probe = SpectralTexture::tabulated(res, res, kLo, kStep, 1, std::vector<float>(size_t(res) * res),
                                                       TextureFilter::kNearest, wrap, source);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            const Vec2f c = probe.texel_center(x, y);
            float* dst = values.data() + (static_cast<size_t>(y) * res + x) * kBins;
            size_t nearest = 0;
            double best = 1e30, wsum = 0.0;
            int exact = -1;
            for (size_t i = 0; i < points.size(); ++i) {
                double du = std::fabs(c.x - points[i].uv.x), dv = std::fabs(c.y - points[i].uv.y);
                if (wrap == TextureWrap::kRepeat) {
                    du = std::min(du, 1.0 - du);
                    dv = std::min(dv, 1.0 - dv);
                }
                const double d2 = du * du + dv * dv;
                if (d2 < best) best = d2, nearest = i;
                if (d2 < 1e-14) exact = static_cast<int>(i);
                wts[i] = d2 > 0 ? std::pow(d2, -0.5 * power) : 0.0;
                wsum += wts[i];
            }
            if (mode == PointInterpolation::kNearest || exact >= 0) {
                const size_t i = exact >= 0 ? static_cast<size_t>(exact) : nearest;
                std::copy_n(pts.data() + i * kBins, kBins, dst);
                continue;
            }
            for (size_t i = 0; i < points.size(); ++i) {
                const float wi = static_cast<float>(wts[i] / wsum);
                for (int b = 0; b < kBins; ++b) dst[b] += wi * pts[i * kBins + b];
            }
        }
    const TextureFilter filter =
        mode == PointInterpolation::kNearest ? TextureFilter::kNearest : TextureFilter::kBilinear;
    return SpectralTexture::tabulated(res, res, kLo, kStep, kBins, std::move(values), filter, wrap, std::move(source));
}

}  // namespace vitrail::scene
