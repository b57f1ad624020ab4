#pragma once
// Spectral OpenEXR images in the layout of Fichet, Pacanowski & Wilkie 2021, "An OpenEXR Layout
// for Spectral Images", JCGT 10(3): one FLOAT channel per wavelength named
//   S0.<wavelength with a decimal comma>nm      e.g. "S0.550,000000nm"
// (S0 = the unpolarised, emissive Stokes component; the paper's §3.1 grammar, written with
// six decimals as its reference implementation does), the header attributes
// spectralLayoutVersion = "1.0" and emissiveUnits = "W.m^-2.sr^-1" (values are spectral
// radiance per nm, as in the paper's emissive images), and R, G, B preview channels.
#include <filesystem>
#include <string>
#include <vector>

#include "vitrail/color/colorspace.h"
#include "vitrail/core/image.h"

namespace vitrail::io {

// N bins per pixel with their centre wavelengths (increasing), stored [y][x][bin].
struct SpectralImage {
    int width = 0, height = 0;
    std::vector<float> wavelengths_nm;
    std::vector<float> data;

    SpectralImage() = default;
    SpectralImage(int w, int h, std::vector<float> lambdas_nm)
        : width(w),
          height(h),
          wavelengths_nm(std::move(lambdas_nm)),
          data(static_cast<size_t>(w) * h * wavelengths_nm.size(), 0.0f) {}
    int bins() const { return static_cast<int>(wavelengths_nm.size()); }
    float* pixel(int x, int y) { return data.data() + (static_cast<size_t>(y) * width + x) * wavelengths_nm.size(); }
    const float* pixel(int x, int y) const {
        return data.data() + (static_cast<size_t>(y) * width + x) * wavelengths_nm.size();
    }
};

inline constexpr const char* kSpectralLayoutVersion = "1.0";
inline constexpr const char* kEmissiveUnits = "W.m^-2.sr^-1";

// "S0.550,000000nm" for 550 nm.
std::string spectral_channel_name(float wavelength_nm, int stokes = 0);
// Parses a spectral channel name of the paper's grammar (S0-S3, decimal comma or point,
// optional exponent, SI prefix before "m"); false for anything else (e.g. "R").
bool parse_spectral_channel_name(const std::string& name, int& stokes, double& wavelength_nm);

// Writes the image (temp file + rename). rgb_preview, if not null, must be a 3-channel image of
// the same size (e.g. the developed linear sRGB) and becomes the R, G, B channels, tagged with
// the chromaticities of rgb_space (null: sRGB; image_io.h). InputError for inconsistent sizes or
// an unwritable path.
void write_spectral_exr(const std::filesystem::path& path, const SpectralImage& image,
                        const ImageF* rgb_preview = nullptr, const color::RgbColorSpace* rgb_space = nullptr);

struct SpectralExr {
    SpectralImage image;         // the S0 channels, sorted by wavelength
    ImageF rgb_preview;          // empty (channels == 0) if the file has no R, G, B
    std::string layout_version;  // "" if the attribute is absent
    std::string emissive_units;  // "" if absent
};
// Reads the S0 channels and the preview; InputError naming the file if it is not an OpenEXR
// file or has no emissive spectral channel.
SpectralExr read_spectral_exr(const std::filesystem::path& path);

}  // namespace vitrail::io
