#include "vitrail/render/noise.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vitrail::render {

int NoiseTiles::pixels(int t) const {
    const int x0 = (t % tiles_x) * kNoiseTile, y0 = (t / tiles_x) * kNoiseTile;
    return (std::min(x0 + kNoiseTile, width) - x0) * (std::min(y0 + kNoiseTile, height) - y0);
}

std::vector<uint32_t> NoiseTiles::per_pixel(const std::vector<uint32_t>& per_tile) const {
    std::vector<uint32_t> out(size_t(width) * height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) out[size_t(y) * width + x] = per_tile[tile_of(x, y)];
    return out;
}

NoiseEstimate estimate_noise(const Film& film, const NoiseTiles& tiles, const std::vector<uint32_t>& tile_samples) {
    NoiseEstimate e;
    const size_t npx = size_t(tiles.width) * tiles.height;
    e.pixel_variance.assign(npx, 0.0);
    e.tile_sigma.assign(tiles.count(), 0.0);
    std::vector<double> tile_var(tiles.count(), 0.0);
    double var_sum = 0, mean_sum = 0;
    bool valid = film.has_halves();
    for (int y = 0; y < tiles.height && valid; ++y)
        for (int x = 0; x < tiles.width; ++x) {
            const int t = tiles.tile_of(x, y);
            const uint32_t n = tile_samples[t];
            if (n < 2) {
                valid = false;
                break;
            }
            const size_t p = size_t(y) * tiles.width + x;
            const uint32_t nb = n / 2, na = n - nb;
            const double total = film.luminance_sum(p), odd = film.odd_luminance_sum(p);
            const double d = (total - odd) / na - odd / nb;
            const double v = d * d / (double(n) * (1.0 / na + 1.0 / nb));
            e.pixel_variance[p] = v;
            tile_var[t] += v;
            var_sum += v;
            mean_sum += total / n;
        }
    e.mean_luminance = mean_sum / double(npx);
    e.relative_error = valid && e.mean_luminance > 0 ? std::sqrt(var_sum / double(npx)) / e.mean_luminance : NAN;
    for (int t = 0; t < tiles.count(); ++t)
        e.tile_sigma[t] = std::sqrt(tile_samples[t] * tile_var[t] / tiles.pixels(t));
    return e;
}

std::vector<uint32_t> tile_targets(const NoiseEstimate& e, const NoiseTiles& tiles, double target) {
    constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
    std::vector<uint32_t> n(tiles.count(), kNone);
    if (!std::isfinite(e.relative_error)) return n;
    double weighted = 0;  // sum_u P_u s_u
    for (int t = 0; t < tiles.count(); ++t) weighted += tiles.pixels(t) * e.tile_sigma[t];
    const double xm = target * e.mean_luminance;
    const double lambda = weighted / (double(tiles.width) * tiles.height * xm * xm);
    for (int t = 0; t < tiles.count(); ++t) {
        const double want = std::ceil(lambda * e.tile_sigma[t]);
        n[t] = want < double(kNone) ? static_cast<uint32_t>(want) : kNone;
    }
    return n;
}

ImageF error_map(const std::vector<double>& pixel_variance, double mean_luminance,
                 const std::vector<uint32_t>& pixel_samples, int width, int height) {
    ImageF img(width, height, 2);
    const double k = mean_luminance > 0 ? 1.0 / mean_luminance : 0.0;
    for (size_t p = 0; p < size_t(width) * height; ++p) {
        img.data[2 * p] = static_cast<float>(std::sqrt(pixel_variance[p]) * k);
        img.data[2 * p + 1] = static_cast<float>(pixel_samples[p]);
    }
    return img;
}

}  // namespace vitrail::render
