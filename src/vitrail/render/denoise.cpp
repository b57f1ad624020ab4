#include "vitrail/render/denoise.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace vitrail::render {

bool can_denoise(const Film& film, int nominal_spp) {
    if (!film.has_halves() || nominal_spp < 1) return false;
    const size_t n = size_t(film.width()) * film.height();
    for (size_t p = 0; p < n; ++p)
        if (film.samples_held(p, nominal_spp) < 2) return false;
    return true;
}

namespace {

// The mean over a (2f+1)^2 box of `in` (W x H), the box clipped at the image's edges; rows in
// parallel, each sum taken in one order.
void box_mean(const std::vector<float>& in, std::vector<float>& tmp, std::vector<float>& out, int w, int h, int f) {
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
            const float* row = &in[size_t(y) * w];
            float* t = &tmp[size_t(y) * w];
            for (int x = 0; x < w; ++x) {
                const int x0 = std::max(0, x - f), x1 = std::min(w - 1, x + f);
                double s = 0;
                for (int i = x0; i <= x1; ++i) s += row[i];
                t[x] = static_cast<float>(s / (x1 - x0 + 1));
            }
        }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
            const int y0 = std::max(0, y - f), y1 = std::min(h - 1, y + f);
            for (int x = 0; x < w; ++x) {
                double s = 0;
                for (int j = y0; j <= y1; ++j) s += tmp[size_t(j) * w + x];
                out[size_t(y) * w + x] = static_cast<float>(s / (y1 - y0 + 1));
            }
        }
    });
}

}  // namespace

ImageF denoise_xyz(const Film& film, int nominal_spp, const DenoiseSettings& s) {
    ImageF xyz = film.xyz(nominal_spp);
    if (!can_denoise(film, nominal_spp)) return xyz;
    const int w = film.width(), h = film.height();
    const size_t n = size_t(w) * h;
    // u: the mean luminance; v: the variance of that mean from the two halves (render/noise.h),
    // smoothed over 3 x 3 pixels (one degree of freedom per pixel is too rough to weigh by).
    std::vector<float> u(n), v_raw(n), v(n), tmp(n), d(n), dbar(n);
    for (size_t p = 0; p < n; ++p) {
        const double held = film.samples_held(p, nominal_spp);
        const double nb = std::floor(held / 2), na = held - nb;
        const double total = film.luminance_sum(p), odd = film.odd_luminance_sum(p);
        const double diff = (total - odd) / na - odd / nb;
        u[p] = xyz.data[3 * p + 1];
        v_raw[p] = static_cast<float>(diff * diff / (held * (1.0 / na + 1.0 / nb)));
    }
    box_mean(v_raw, tmp, v, w, h, 1);
    std::vector<double> acc(3 * n, 0.0), wsum(n, 0.0);
    const float k2 = static_cast<float>(s.k * s.k), alpha = static_cast<float>(s.alpha);
    constexpr float kEps = 1e-20f;
    for (int dy = -s.radius; dy <= s.radius; ++dy)
        for (int dx = -s.radius; dx <= s.radius; ++dx) {
            // The per-pixel distance to the pixel at this offset (clamped to the image), then its
            // patch mean, then the weight.
            tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
                for (int y = rows.begin(); y < rows.end(); ++y) {
                    const int qy = std::clamp(y + dy, 0, h - 1);
                    for (int x = 0; x < w; ++x) {
                        const size_t p = size_t(y) * w + x, q = size_t(qy) * w + std::clamp(x + dx, 0, w - 1);
                        const float du = u[p] - u[q], vp = v[p], vq = v[q];
                        d[p] = (du * du - alpha * (vp + std::min(vp, vq))) / (kEps + k2 * (vp + vq));
                    }
                }
            });
            box_mean(d, tmp, dbar, w, h, s.patch);
            tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
                for (int y = rows.begin(); y < rows.end(); ++y) {
                    const int qy = y + dy;
                    for (int x = 0; x < w; ++x) {
                        const int qx = x + dx;
                        if (qx < 0 || qx >= w || qy < 0 || qy >= h) continue;
                        const size_t p = size_t(y) * w + x, q = size_t(qy) * w + qx;
                        const double wt = std::exp(-std::max(0.0f, dbar[p]));
                        wsum[p] += wt;
                        for (int c = 0; c < 3; ++c) acc[3 * p + c] += wt * xyz.data[3 * q + c];
                    }
                }
            });
        }
    ImageF out(w, h, 3);
    for (size_t p = 0; p < n; ++p)
        for (int c = 0; c < 3; ++c) out.data[3 * p + c] = static_cast<float>(acc[3 * p + c] / wsum[p]);
    return out;
}

}  // namespace vitrail::render
