#include "output.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "vitrail/color/adaptation.h"
#include "vitrail/color/develop.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/color/tonemap.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/io/image_io.h"
#include "vitrail/io/mhdri.h"
#include "vitrail/io/spectral_exr.h"
#include "vitrail/render/denoise.h"

namespace vitrail::app {

void add_output_options(CLI::App& cmd, OutputArgs& a) {
    cmd.add_option("--exposure", a.exposure,
                   "PNG exposure: EV100, auto (key 0.18), or auto-per-frame (--time-range); default: the "
                   "scene's, else auto (one for a whole --time-range sequence)");
    cmd.add_option("--tonemap", a.tonemap,
                   "PNG tone mapping: none (clip), reinhard, aces; default: the scene's, else aces");
    cmd.add_option("--colorspace", a.colorspace,
                   "Output RGB: srgb, display-p3, rec2020, acescg, adobe-rgb, prophoto-rgb, or an RGB profile file (9 "
                   "numbers: the XYZ to linear RGB matrix); default: the scene's, else srgb");
    cmd.add_option("--adaptation", a.adaptation,
                   "Chromatic adaptation: bradford, cat02, vonkries, xyz-scaling, none; default: the scene's, else "
                   "bradford");
    cmd.add_option("--white-balance", a.white_balance,
                   "Observer adapted to: none, auto (the scene's dominant light), D65, A, D50, F1..F12, <CCT>K, a "
                   "CSV, or the white's X,Y,Z; default: the scene's, else none");
    cmd.add_option("--luminance-map", a.luminance_map, "Also write luminance (cd/m^2) to this EXR");
    cmd.add_option("--falsecolor", a.falsecolor, "Also write a false-colour luminance PNG with a cd/m^2 legend");
    cmd.add_option("--falsecolor-range", a.falsecolor_range,
                   "False-colour scale MIN,MAX in cd/m^2 (default: from the image)");
    cmd.add_flag("--spectral", a.spectral, "With -o X.exr: spectral radiance channels (Fichet et al. 2021 layout)");
    cmd.add_option("--bins", a.bins, "Spectral bins for --spectral and for -o X.mhdri")->capture_default_str();
    cmd.add_option("--observer", a.observer, "CIE observer: 2 (1931) or 10 (1964); default: the scene's (2)");
    cmd.add_option("--denoise", a.denoise,
                   "Filter the -o image (non-local means over each pixel's noise): on, off; default: on for a PNG, "
                   "off for EXR and .mhdri (measured values); never the luminance map or sensors");
    cmd.add_flag("--crop-frame", a.crop_frame,
                 "With --crop: write -o, --luminance-map and --falsecolor at the full frame's size, black outside "
                 "the crop (Virtuelium's -a)");
}

static bool parse_float(const std::string& s, double& v) {
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return !s.empty() && *end == '\0' && std::isfinite(v);
}

static void parse_range(const std::string& s, double& lo, double& hi) {
    const auto comma = s.find(',');
    if (comma == std::string::npos || !parse_float(s.substr(0, comma), lo) || !parse_float(s.substr(comma + 1), hi) ||
        !(lo > 0 && hi > lo))
        input_error("--falsecolor-range: expected MIN,MAX with 0 < MIN < MAX (cd/m^2), got '{}'", s);
}

void check_output_file(const std::string& path, const char* option) {
    namespace fs = std::filesystem;
    const fs::path p(path);
    const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    if (!fs::is_directory(parent, ec)) input_error("{} {}: folder '{}' does not exist", option, path, parent.string());
    if (fs::is_directory(p, ec)) input_error("{} {}: is a folder, not a file", option, path);
    if (fs::exists(p, ec) && !fs::is_regular_file(p, ec))
        input_error("{} {}: exists and is not a regular file (not replaced)", option, path);
    if (::access(parent.c_str(), W_OK | X_OK) != 0)
        input_error("{} {}: folder '{}' is not writable", option, path, parent.string());
}

static void check_parent(const std::string& path, const char* option) { check_output_file(path, option); }

// The options given, else the scene's "render" keys (`scene`: null before it is loaded), else
// DevelopChoice's defaults.
static color::DevelopChoice develop_choice(const OutputArgs& a, const scene::Scene* scene) {
    color::DevelopChoice c;
    // "auto-per-frame" (a --time-range sequence, apps/vitrail/sequence.h) is auto for each image.
    c.exposure = a.exposure == "auto-per-frame" ? "auto" : a.exposure;
    auto pick = [](std::string& to, const std::string& option, const std::string* key) {
        if (!option.empty())
            to = option;
        else if (key && !key->empty())
            to = *key;
    };
    const scene::RenderSettings* s = scene ? &scene->settings : nullptr;
    pick(c.tonemap, a.tonemap, s ? &s->tonemap : nullptr);
    pick(c.colorspace, a.colorspace, s ? &s->colorspace : nullptr);
    pick(c.adaptation, a.adaptation, s ? &s->adaptation : nullptr);
    pick(c.white_balance, a.white_balance, s ? &s->white_balance : nullptr);
    return c;
}

void validate_output_args(const OutputArgs& a, OutputKind kind) {
    color::validate(develop_choice(a, nullptr));
    if (a.spectral && kind == OutputKind::Png)
        input_error("--spectral: needs an .exr output (-o X.exr; an .mhdri output is always spectral)");
    if (a.bins < 1 || a.bins > 512) input_error("--bins: {} is outside [1, 512]", a.bins);
    if (!a.denoise.empty() && a.denoise != "on" && a.denoise != "off")
        input_error("--denoise: expected on or off, got '{}'", a.denoise);
    if (a.denoise == "on" && (a.spectral || kind == OutputKind::Mhdri))
        input_error("--denoise: not for spectral images (--spectral, .mhdri)");
    if (a.observer != 0 && a.observer != 2 && a.observer != 10)
        input_error("--observer: expected 2 or 10, got {}", a.observer);
    if (!a.luminance_map.empty()) {
        if (output_kind(a.luminance_map, "--luminance-map") != OutputKind::Exr)
            input_error("--luminance-map: expected an .exr file");
        check_parent(a.luminance_map, "--luminance-map");
    }
    if (!a.falsecolor.empty()) {
        if (output_kind(a.falsecolor, "--falsecolor") != OutputKind::Png)
            input_error("--falsecolor: expected a .png file");
        check_parent(a.falsecolor, "--falsecolor");
    }
    if (!a.falsecolor_range.empty()) {
        double lo, hi;
        parse_range(a.falsecolor_range, lo, hi);
    }
}

OutputKind output_kind(const std::string& path, const char* option) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".png") return OutputKind::Png;
    if (ext == ".exr") return OutputKind::Exr;
    if (ext == ".mhdri") return OutputKind::Mhdri;
    input_error("{} {}: unsupported image type (use .png, .exr or .mhdri)", option, path);
}

int spectral_bins_for(const OutputArgs& a, OutputKind kind) {
    return (a.spectral && kind == OutputKind::Exr) || kind == OutputKind::Mhdri ? a.bins : 0;
}

spectral::Observer::Kind observer_kind(const OutputArgs& a, const scene::Scene& scene) {
    const int o = a.observer != 0 ? a.observer : scene.settings.observer;
    return o == 10 ? spectral::Observer::Kind::Cie1964_10deg : spectral::Observer::Kind::Cie1931_2deg;
}

static color::DevelopSettings develop_settings(const OutputArgs& a, const scene::Scene& scene) {
    const color::DevelopChoice c = develop_choice(a, &scene);
    const auto dominant = c.white_balance == "auto" ? scene.dominant_illuminant() : std::nullopt;
    return color::develop_settings(c, dominant ? &*dominant : nullptr, scene.settings.exposure_ev,
                                   observer_kind(a, scene));
}

ImageF develop_display(const ImageF& xyz, const scene::Scene& scene, const OutputArgs& a, std::optional<double> ev100,
                      double* used_ev100) {
    color::DevelopSettings d = develop_settings(a, scene);
    if (ev100) d.exposure_ev100 = ev100;
    return color::develop(xyz, d, used_ev100);
}

std::optional<double> fixed_exposure_ev100(const scene::Scene& scene, const OutputArgs& a) {
    return develop_settings(a, scene).exposure_ev100;
}

const color::RgbColorSpace* output_colorspace(const scene::Scene& scene, const OutputArgs& a) {
    return develop_settings(a, scene).colorspace;
}

// An image of the crop placed in the full frame, black elsewhere (--crop-frame); else itself.
static ImageF in_frame(ImageF im, const OutputArgs& a, const scene::Camera* cam) {
    if (!a.crop_frame || !cam || !cam->cropped()) return im;
    ImageF f(cam->full_width(), cam->full_height(), im.channels);
    for (int y = 0; y < im.height; ++y)
        std::copy(im.pixel(0, y), im.pixel(0, y) + size_t(im.width) * im.channels, f.pixel(cam->crop_x0, cam->crop_y0 + y));
    return f;
}

void write_luminance_outputs(const ImageF& xyz, const OutputArgs& a, const scene::Camera* cam) {
    if (a.luminance_map.empty() && a.falsecolor.empty()) return;
    const ImageF lum = color::luminance_of(xyz);
    if (!a.luminance_map.empty()) io::write_exr(a.luminance_map, in_frame(lum, a, cam), {"Y"});
    if (!a.falsecolor.empty()) {
        double lo, hi;
        if (!a.falsecolor_range.empty()) {
            parse_range(a.falsecolor_range, lo, hi);
        } else {
            std::tie(lo, hi) = color::falsecolor_auto_range(lum);
        }
        io::write_png8(a.falsecolor,
                       in_frame(color::falsecolor(lum, static_cast<float>(lo), static_cast<float>(hi)), a, cam));
    }
}

void check_finite(const ImageF& xyz) {
    for (float v : xyz.data)
        if (!std::isfinite(v)) throw std::logic_error("non-finite value in the film");
}

ImageF output_xyz(const render::Film& film, const scene::Scene& scene, const OutputArgs& a, OutputKind kind) {
    const bool on = a.denoise.empty() ? kind == OutputKind::Png : a.denoise == "on";
    const int spp = scene.settings.spp;
    if (!on) return film.xyz(spp);
    if (!render::can_denoise(film, spp)) {
        if (a.denoise == "on")
            log::note("--denoise: not applied (sppm, or a pixel with fewer than 2 samples has no noise estimate)");
        return film.xyz(spp);
    }
    return render::denoise_xyz(film, spp);
}

void write_outputs(const std::string& path, OutputKind kind, const render::Film& film, const scene::Scene& scene,
                   const OutputArgs& a) {
    const int spp = scene.settings.spp;
    const ImageF raw = film.xyz(spp);
    check_finite(raw);
    const ImageF xyz = output_xyz(film, scene, a, kind);
    const color::DevelopSettings d = develop_settings(a, scene);
    const scene::Camera* cam = &scene.camera;
    // The film's spectral bins as an image (in the frame with --crop-frame).
    const auto spectral_image = [&] {
        const ImageF s = in_frame(film.spectral(spp), a, cam);
        io::SpectralImage si(s.width, s.height, film.bin_centers_nm());
        si.data = s.data;
        return si;
    };
    if (kind == OutputKind::Mhdri) {
        // Virtuelium's spectral image: the film's bins, W m^-2 sr^-1 nm^-1 (docs/virtuelium.md).
        io::write_mhdri(path, spectral_image());
    } else if (kind == OutputKind::Exr) {
        const ImageF rgb = in_frame(color::to_linear_rgb(xyz, d), a, cam);
        if (a.spectral) {
            io::write_spectral_exr(path, spectral_image(), &rgb, d.colorspace);
        } else {
            io::write_exr(path, rgb, {}, d.colorspace);
        }
    } else {
        double ev = 0;
        io::write_png8(path, in_frame(color::develop(xyz, d, &ev), a, cam), d.colorspace);
        log::note(fmt::format("exposure EV100 {:.2f}", ev));
    }
    write_luminance_outputs(raw, a, cam);
}

}  // namespace vitrail::app
