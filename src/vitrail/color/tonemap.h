#pragma once
// From absolute XYZ (Y in cd/m^2) to display values: white balance (chromatic adaptation to
// the output space's white), XYZ -> linear RGB, exposure, tone mapping, transfer encoding.
//
// Exposure (camera model of ISO 12232 saturation-based speed, as in Lagarde & de Rousiers 2014,
// "Moving Frostbite to Physically Based Rendering 3.0", §4.2): a linear value is
//   v = L / (1.2 * 2^EV100) * 2^compensation_ev
// so that a luminance of 1.2 * 2^EV100 cd/m^2 maps to 1. Auto exposure picks EV100 so that the
// log-average luminance L_w (Reinhard et al. 2002, "Photographic Tone Reproduction for Digital
// Images", SIGGRAPH, eq. 1: exp(mean log(delta + L))) maps to the key a = 0.18 (eq. 2).
// Tone maps:
//   none:     clip to [0,1]
//   reinhard: Reinhard et al. 2002 eq. 3, L_d = L / (1 + L), applied to the luminance of the
//             linear RGB with the colour scaled by L_d / L (hue and saturation kept)
//   aces:     K. Narkowicz 2015, "ACES Filmic Tone Mapping Curve" (blog post), the rational fit
//             x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) per channel, clipped to [0,1]
#include <optional>
#include <string>

#include "vitrail/color/adaptation.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/core/image.h"

namespace vitrail::color {

enum class Tonemap { None, Reinhard, Aces };
Tonemap parse_tonemap(const std::string& name);  // "none"/"clip", "reinhard", "aces"

double tonemap_reinhard(double l);
double tonemap_aces(double x);

struct DevelopSettings {
    const RgbColorSpace* colorspace = &RgbColorSpace::srgb();
    Adaptation adaptation = Adaptation::Bradford;
    // The source white (Y = 1) to adapt from, e.g. white_balance_source(...); nullopt: none.
    std::optional<Vec3d> white_balance_xyz;
    std::optional<double> exposure_ev100;  // nullopt: auto exposure (key 0.18)
    double compensation_ev = 0.0;
    Tonemap tonemap = Tonemap::Aces;
    double auto_key = 0.18;
};

// Exposure scale for an EV100: 1 / (1.2 * 2^EV100).
double exposure_scale(double ev100);
// Reinhard et al. 2002 eq. 1 with delta = 1e-4 cd/m^2 over an image's luminance (channel 1 of
// an XYZ image, or the single channel of a luminance image).
double log_average_luminance(const ImageF& img);
// The EV100 that maps the log-average luminance to `key`.
double auto_exposure_ev100(const ImageF& xyz_absolute, double key = 0.18);

// XYZ (3 channels, absolute) -> linear RGB in the settings' space after white balance; no
// exposure: scene-referred, Y of the result in cd/m^2 (for EXR output).
ImageF to_linear_rgb(const ImageF& xyz_absolute, const DevelopSettings& s);
// The whole chain: display RGB in [0,1], transfer-encoded, before 8-bit quantisation. If
// used_ev100 is given it receives the exposure actually used.
ImageF develop(const ImageF& xyz_absolute, const DevelopSettings& s, double* used_ev100 = nullptr);

// Luminance of an absolute XYZ image (its Y channel), one channel.
ImageF luminance_of(const ImageF& xyz_absolute);
// A false-colour view of luminance (cd/m^2) on a log scale between min and max, as in lighting
// analysis tools, with a legend bar and tick labels (one per decade, plus the ends) drawn on the
// right: 3-channel display RGB in [0,1] (already encoded). The image is widened by the legend.
// unit: the legend's title ("lux" for an illuminance map, analysis/illuminance_map.h).
ImageF falsecolor(const ImageF& luminance, float min_cd_m2, float max_cd_m2, const char* unit = "cd/m2");
// Writes text in the legend's 5x7 font (core/bitmap_font.h), glyphs scaled by `scale`, its left
// edge at x and vertical centre at yc (the plots of analysis/plot.h).
void draw_label(ImageF& rgb, int x, int yc, const std::string& text, int scale, const float* color);

}  // namespace vitrail::color
