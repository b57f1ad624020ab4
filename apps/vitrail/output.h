#pragma once
// From the film to files: the colour options of `vitrail render` (docs/color.md) and the
// writers they drive. Everything is validated before the render starts.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "vitrail/color/colorspace.h"
#include "vitrail/render/film.h"
#include "vitrail/scene/scene.h"
#include "vitrail/spectral/observer.h"

namespace vitrail::app {

enum class OutputKind { Png, Exr, Mhdri };  // Mhdri: Virtuelium's spectral image (io/mhdri.h)

struct OutputArgs {
    std::string exposure;          // EV100, "auto" (key 0.18), "auto-per-frame"; empty: the scene's, else auto
    // The development (color::DevelopChoice); "": the scene's "render" key of that name, else
    // DevelopChoice's default (aces, srgb, bradford, none).
    std::string tonemap;        // none | reinhard | aces (PNG only)
    std::string colorspace;     // srgb | ... | a profile file
    std::string adaptation;     // bradford | cat02 | vonkries | xyz-scaling | none
    std::string white_balance;  // auto | none | D65 | A | <CCT>K | ...
    std::string luminance_map;           // EXR of luminance, cd/m^2
    std::string falsecolor;              // PNG of luminance in false colour with a legend
    std::string falsecolor_range;        // "MIN,MAX" cd/m^2 (default: from the image)
    bool spectral = false;               // -o X.exr --spectral: per-wavelength channels
    int bins = 16;
    int observer = 0;  // 2 (CIE 1931) or 10 (CIE 1964); 0: the scene's
    std::string denoise;  // on | off; "": on for a PNG (display), off for EXR and .mhdri (render/denoise.h)
    bool crop_frame = false;  // with --crop: the images at the full frame's size, black outside the crop
};

// An output path checked before rendering: its folder exists and is writable, and the path
// is not a folder. InputError "OPTION PATH: ..." otherwise.
void check_output_file(const std::string& path, const char* option);

void add_output_options(CLI::App& cmd, OutputArgs& args);
void validate_output_args(const OutputArgs& args, OutputKind kind);
OutputKind output_kind(const std::string& path, const char* option = "-o");
int spectral_bins_for(const OutputArgs& args, OutputKind kind);
spectral::Observer::Kind observer_kind(const OutputArgs& args, const scene::Scene& scene);
void write_outputs(const std::string& path, OutputKind kind, const render::Film& film, const scene::Scene& scene,
                   const OutputArgs& args);

// The pieces of write_outputs, for an image sequence that develops its frames together:
// the PNG development of an absolute XYZ image (`ev100` fixes the exposure; nullopt: the
// args', else the scene's, else auto), the exposure fixed by the args or the scene (nullopt:
// auto), the RGB space of the developed images (their files' colour tag, io/image_io.h), the
// --luminance-map and --falsecolor files, and the film's finite check.
ImageF develop_display(const ImageF& xyz, const scene::Scene& scene, const OutputArgs& args,
                       std::optional<double> ev100 = std::nullopt, double* used_ev100 = nullptr);
std::optional<double> fixed_exposure_ev100(const scene::Scene& scene, const OutputArgs& args);
const color::RgbColorSpace* output_colorspace(const scene::Scene& scene, const OutputArgs& args);
// camera: the images' placement in the frame (--crop-frame; null: as they are).
void write_luminance_outputs(const ImageF& xyz, const OutputArgs& args, const scene::Camera* camera = nullptr);
void check_finite(const ImageF& xyz);
// The film's XYZ image for -o: denoised (render/denoise.h) when --denoise says so for this kind
// of output and the film has its two halves, else film.xyz(spp).
ImageF output_xyz(const render::Film& film, const scene::Scene& scene, const OutputArgs& args, OutputKind kind);

}  // namespace vitrail::app
