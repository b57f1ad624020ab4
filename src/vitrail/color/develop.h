#pragma once
// Image development chosen by name (docs/color.md): the exposure, tone map, colour space,
// adaptation and white balance that `vitrail render` takes as --exposure, --tonemap,
// --colorspace, --adaptation and --white-balance, turned into DevelopSettings in one place, so
// that a library user, a test and the command line make the same PNG from the same film.
#include <optional>
#include <string>
#include <utility>

#include "vitrail/color/tonemap.h"
#include "vitrail/core/image.h"
#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::color {

struct DevelopChoice {
    std::string exposure;                // EV100, "auto" (key 0.18), or "": the scene's, else auto
    std::string tonemap = "aces";        // none | reinhard | aces (PNG)
    std::string colorspace = "srgb";     // a name (srgb, adobe-rgb, ...) or an RGB profile file (colorspace.h)
    std::string adaptation = "bradford"; // bradford | cat02 | vonkries | none
    std::string white_balance = "none";  // none | auto (the scene's dominant light) | D65 | A | <CCT>K | a CSV
};

// InputError naming the option ("--tonemap: ...") for a choice that cannot be developed.
void validate(const DevelopChoice& choice);

// The settings of a choice. `dominant`: the scene's dominant illuminant (scene::dominant_illuminant),
// needed only for white_balance "auto"; `scene_ev`: the scene's own exposure (EV100), used when
// choice.exposure is empty; `observer`: the film's, for which a named white is computed.
DevelopSettings develop_settings(const DevelopChoice& choice, const spectral::PiecewiseLinearSpectrum* dominant,
                                 std::optional<double> scene_ev,
                                 spectral::Observer::Kind observer = spectral::Observer::Kind::Cie1931_2deg);

// The false-colour scale (cd/m^2) of a luminance image when none is given: from the 1st to the
// 99th percentile of its lit pixels, widened to whole decades.
std::pair<double, double> falsecolor_auto_range(const ImageF& luminance);

}  // namespace vitrail::color
