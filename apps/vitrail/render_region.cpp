#include "render_region.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "output.h"
#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::app {

PixelRect parse_pixel_rect(const std::string& text, const char* option, int width, int height) {
    PixelRect r;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%d:%d:%d:%d%c", &r.x0, &r.y0, &r.x1, &r.y1, &tail) != 4)
        input_error("{}: expected X0:Y0:X1:Y1 in pixels, got '{}'", option, text);
    if (!(0 <= r.x0 && r.x0 < r.x1 && r.x1 <= width && 0 <= r.y0 && r.y0 < r.y1 && r.y1 <= height))
        input_error("{} {}: expected 0 <= X0 < X1 <= {} and 0 <= Y0 < Y1 <= {} (the frame)", option, text, width,
                    height);
    return r;
}

void add_region_options(CLI::App& cmd, RegionArgs& a) {
    cmd.add_option("--crop", a.crop, "X0:Y0:X1:Y1: render only these pixels of the frame (equal to the full render's)");
    cmd.add_option("--spectrophotometer", a.spectro_rect,
                   "X0:Y0:X1:Y1: mean spectral radiance over these pixels of the frame, to --spectro-out");
    cmd.add_option("--spectro-out", a.spectro_out, "CSV of the spectrophotometer (wavelength_nm, W m^-2 sr^-1 nm^-1)");
    cmd.add_option("--spectro-bins", a.spectro_bins, "Wavelength bins of the spectrophotometer (default 47)");
}

void apply_crop(const RegionArgs& a, scene::Camera& cam) {
    if (a.crop.empty()) return;
    const PixelRect r = parse_pixel_rect(a.crop, "--crop", cam.full_width(), cam.full_height());
    if (const char* why = cam.set_crop(r.x0, r.y0, r.x1, r.y1); *why) input_error("--crop {}: {}", a.crop, why);
}

namespace {

// Whether frame pixel (x, y) has a camera ray: at its top-left corner for a camera whose
// samples all go through it (Virtuelium's rays), else at its centre. A fisheye's pixels outside
// its circle have none, and the spectrophotometer leaves them out of its mean, as Virtuelium's.
bool pixel_has_ray(const scene::Camera& cam, int x, int y) {
    const float off = cam.pixel_sampling == scene::PixelSampling::Corner ? 0.0f : 0.5f;
    vitrail::Vec3f o, d;
    return cam.ray(static_cast<float>(x) + off, static_cast<float>(y) + off, o, d);
}

}  // namespace

int spectro_film_bins(const RegionArgs& a, const scene::Camera& cam, int image_bins) {
    if (a.spectro_rect.empty()) {
        if (!a.spectro_out.empty() || a.spectro_bins)
            input_error("--spectro-out/--spectro-bins: give the pixel rectangle with --spectrophotometer");
        return image_bins;
    }
    if (a.spectro_out.empty()) input_error("--spectrophotometer: give the CSV file with --spectro-out");
    if (std::filesystem::path(a.spectro_out).extension() != ".csv")
        input_error("--spectro-out {}: expected a .csv file", a.spectro_out);
    check_output_file(a.spectro_out, "--spectro-out");
    const PixelRect r = parse_pixel_rect(a.spectro_rect, "--spectrophotometer", cam.full_width(), cam.full_height());
    if (r.x0 < cam.crop_x0 || r.y0 < cam.crop_y0 || r.x1 > cam.crop_x0 + cam.width || r.y1 > cam.crop_y0 + cam.height)
        input_error("--spectrophotometer {}: outside the --crop rectangle", a.spectro_rect);
    bool seen = false;
    for (int y = r.y0; y < r.y1 && !seen; ++y)
        for (int x = r.x0; x < r.x1 && !seen; ++x) seen = pixel_has_ray(cam, x, y);
    if (!seen) input_error("--spectrophotometer {}: no pixel of it has a camera ray (outside the fisheye's circle)",
                           a.spectro_rect);
    if (a.spectro_bins && (*a.spectro_bins < 1 || *a.spectro_bins > 1000))
        input_error("--spectro-bins: {} is outside [1, 1000]", *a.spectro_bins);
    if (image_bins > 0) {
        if (a.spectro_bins && *a.spectro_bins != image_bins)
            input_error("--spectro-bins {}: the spectral image has {} bins (--bins); they share the film's bins",
                        *a.spectro_bins, image_bins);
        return image_bins;
    }
    return a.spectro_bins.value_or(47);
}

void write_spectrophotometer(const RegionArgs& a, const render::Film& film, const scene::Scene& scene) {
    if (a.spectro_rect.empty()) return;
    const auto& cam = scene.camera;
    const PixelRect r = parse_pixel_rect(a.spectro_rect, "--spectrophotometer", cam.full_width(), cam.full_height());
    const ImageF spec = film.spectral(scene.settings.spp);
    const int bins = film.spectral_bins();
    std::vector<double> sum(static_cast<size_t>(bins), 0.0);
    double n = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            if (!pixel_has_ray(cam, x, y)) continue;
            const float* p = spec.pixel(x - cam.crop_x0, y - cam.crop_y0);
            for (int b = 0; b < bins; ++b) sum[static_cast<size_t>(b)] += p[b];
            n += 1;
        }
    const auto centers = film.bin_centers_nm();
    const float width_nm = film.range().width() / static_cast<float>(bins);
    std::string csv = "wavelength_nm,bin_min_nm,bin_max_nm,radiance_W_m2_sr_nm\n";
    for (int b = 0; b < bins; ++b) {
        const float c = centers[static_cast<size_t>(b)];
        csv += fmt::format("{:.4f},{:.4f},{:.4f},{:.9g}\n", c, c - 0.5f * width_nm, c + 0.5f * width_nm,
                           sum[static_cast<size_t>(b)] / n);
    }
    write_file_atomically(a.spectro_out, csv);
}

}  // namespace vitrail::app
