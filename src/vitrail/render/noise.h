#pragma once
// The noise of a camera render and adaptive sampling (docs/architecture.md, "Noise and adaptive
// sampling"). Each pixel's samples are split in two halves, the even- and the odd-numbered ones
// (Film keeps the luminance of the odd half): two estimates Y_a, Y_b of the pixel, independent
// but for the wavelength strata they share out (render/kernels.cpp; the estimate then errs on
// the high side), whose difference estimates the variance of the pixel's mean,
//   v_p = (Y_a - Y_b)^2 (1/n) / (1/n_a + 1/n_b)          (Var Y_a - Y_b = s^2 (1/n_a + 1/n_b)),
// with n = n_a + n_b the pixel's samples. The image's noise is sppm's (docs/photon-mapping.md,
// "Stopping rules"): the relative standard error of the mean image,
//   E = sqrt(mean_p v_p) / mean_p Ybar_p.
// Adaptive sampling (--noise-target X) gives tiles of kNoiseTile x kNoiseTile pixels the samples
// that reach E = X with the fewest samples: with s_t the per-sample standard deviation of tile t
// (s_t^2 = n_t mean_{p in t} v_p) and P_t its pixels, minimising sum_t P_t n_t under
// sum_t P_t s_t^2 / n_t = P (X M)^2 gives n_t = s_t sum_u P_u s_u / (P (X M)^2) (Neyman 1934,
// "On the two different aspects of the representative method", optimum allocation, eq. 39).
// Everything is computed from the film's integer sums in a fixed order: the same decisions on
// every rank, for any thread count or decomposition.
#include <cstdint>
#include <vector>

#include "vitrail/core/image.h"
#include "vitrail/render/film.h"

namespace vitrail::render {

inline constexpr int kNoiseTile = 8;

// The tiles of an image of width x height pixels, row by row.
struct NoiseTiles {
    int width = 0, height = 0, tiles_x = 0, tiles_y = 0;
    NoiseTiles(int w, int h)
        : width(w), height(h), tiles_x((w + kNoiseTile - 1) / kNoiseTile), tiles_y((h + kNoiseTile - 1) / kNoiseTile) {}
    int count() const { return tiles_x * tiles_y; }
    int tile_of(int x, int y) const { return (y / kNoiseTile) * tiles_x + x / kNoiseTile; }
    int pixels(int t) const;  // pixels of tile t (edge tiles are smaller)
    // Per pixel, its tile's value.
    std::vector<uint32_t> per_pixel(const std::vector<uint32_t>& per_tile) const;
};

struct NoiseEstimate {
    double relative_error = 0;  // E (NaN: no estimate, a pixel with fewer than 2 samples or a black image)
    double mean_luminance = 0;  // M = mean_p Ybar_p, cd/m^2
    std::vector<double> pixel_variance;  // v_p, (cd/m^2)^2
    std::vector<double> tile_sigma;      // s_t, cd/m^2
};

// The estimate of a film with halves whose tile t holds tile_samples[t] samples per pixel.
NoiseEstimate estimate_noise(const Film& film, const NoiseTiles& tiles, const std::vector<uint32_t>& tile_samples);

// The samples per pixel each tile needs for E to reach `target` (Neyman's allocation above);
// UINT32_MAX everywhere when the estimate has none (e.g. a black image).
std::vector<uint32_t> tile_targets(const NoiseEstimate& e, const NoiseTiles& tiles, double target);

// The --error-map image: channel "error", sqrt(v_p) / M (its RMS over the pixels is E), and
// channel "spp", the pixel's samples (sppm: passes).
ImageF error_map(const std::vector<double>& pixel_variance, double mean_luminance,
                 const std::vector<uint32_t>& pixel_samples, int width, int height);

}  // namespace vitrail::render
