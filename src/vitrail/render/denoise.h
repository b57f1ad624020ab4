#pragma once
// A denoised copy of a camera render's image, for display (docs/color.md §10): non-local means
// with the variance of each pixel's mean (Rousselle, Knaus & Zwicker 2012, "Adaptive rendering
// with non-local means filtering", ACM TOG 31(6), eqs. 2-5; Buades, Coll & Morel 2005). Each
// pixel becomes a weighted mean of the pixels q of a (2r+1)^2 window, with weight
// exp(-max(0, D(p, q))) and D the mean over a (2f+1)^2 patch of the per-pixel distance
//   d^2(p, q) = ((u_p - u_q)^2 - alpha (v_p + min(v_p, v_q))) / (eps + k^2 (v_p + v_q)),
// u the pixel's mean luminance, v the variance of that mean, estimated from the film's two
// halves (render/noise.h) and smoothed over 3 x 3 pixels. Pixels that differ by more than
// their noise are not mixed (a sun patch's edge stays sharp); the weights are computed on the
// luminance and applied to X, Y and Z (docs/color.md §10). It is for the eye: the measured
// values (EXR, luminance maps, sensors) are never filtered unless asked. Deterministic: each
// pixel's sums are taken in a fixed order of offsets, whatever the threads.
#include "vitrail/core/image.h"
#include "vitrail/render/film.h"

namespace vitrail::render {

struct DenoiseSettings {
    int radius = 7;      // r: the search window is (2r + 1)^2 pixels
    int patch = 3;       // f: patches of (2f + 1)^2 pixels
    double k = 0.45;     // the distance's tolerance, in standard deviations (Rousselle et al.)
    double alpha = 0.5;  // the variance cancellation (Rousselle et al.)
};

// Whether denoise_xyz can filter this film: camera halves (not sppm) and two samples or more in
// every pixel.
bool can_denoise(const Film& film, int nominal_spp);

// The film's mean XYZ image (xyz(nominal_spp)) filtered as above; the unfiltered image when
// !can_denoise.
ImageF denoise_xyz(const Film& film, int nominal_spp, const DenoiseSettings& settings = {});

}  // namespace vitrail::render
