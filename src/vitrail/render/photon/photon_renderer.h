#pragma once
// Photon mapping integrators (docs/photon-mapping.md):
//  - `photon`: Jensen's two-pass method (Jensen 1996, "Global Illumination using Photon Maps",
//    EGWR; Jensen 2001, ch. 9): one photon pass builds a global and a caustic map; the camera
//    pass ray traces direct light and specular chains (the `direct` kernels), adds the caustic
//    map's radiance estimate at the first diffuse hit, and the indirect diffuse light by final
//    gathering (cosine rays whose hits read the global map).
//  - `sppm`: progressive photon mapping in the probabilistic formulation of Knaus & Zwicker
//    2011 ("Progressive Photon Mapping: A Probabilistic Approach", ACM TOG 30(3)): independent
//    passes (a photon pass and a camera pass each) whose radii shrink on a global schedule
//    r_i^2 = r_1^2 prod_{k=1}^{i-1} (k + alpha) / (k + 1) (their eq. 15), averaged; stopped by
//    --passes, --time-limit or --noise-target.
// Both normalise by photons emitted, and give the same image bit for bit for any thread count.
#include <memory>
#include <vector>

#include "vitrail/render/backend.h"
#include "vitrail/render/film.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render::photon {

// The `photon` and `sppm` integrators of the render driver (render/renderer.h `render`, which
// calls them) over a backend: photon passes, maps, camera passes; the film comes from
// make_film. Errors (InputError) on bad photon settings.
std::unique_ptr<Film> render_photon(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats,
                                    Backend& backend);
std::unique_ptr<Film> render_sppm(const scene::Scene& scene, const RenderOptions& options, RenderStats& stats,
                                  Backend& backend);
// Validates the photon settings (InputError).
void check_photon_settings(const scene::Scene& scene);

// The radius of pass `pass` (0-based) for initial radius r1: Knaus & Zwicker 2011, eq. 15.
double sppm_radius(double r1, double alpha, int pass);
// Relative standard error of the mean image over n passes from per-pixel sums of a pass
// image's luminance (s1) and of its square (s2): sqrt(mean_p var_p / n) / mean_p(mean), with
// var_p the unbiased variance across passes; NaN for n < 2 or a black image.
double relative_standard_error(const std::vector<double>& s1, const std::vector<double>& s2, int n);

}  // namespace vitrail::render::photon
