#pragma once
// Virtuelium's `.mhdri` spectral images (docs/virtuelium.md, "Spectral images (.mhdri)"), read
// and written byte for byte in its layout:
//   MHDRI\n
//   W\tH\tC\n
//   C lines, one channel name each ("380nm", "385nm", ... for a spectral image)
//   W*H*C float32, little-endian, pixel-interleaved, row-major, top row first.
// The file carries no units; vitrail writes spectral radiance in W m^-2 sr^-1 nm^-1 (the
// film's, io/spectral_exr.h), one channel per film bin named by its centre wavelength.
#include <filesystem>
#include <string>
#include <vector>

#include "vitrail/io/spectral_exr.h"

namespace vitrail::io {

// Any .mhdri image: named channels, values stored [y][x][channel].
struct MhdriImage {
    int width = 0, height = 0;
    std::vector<std::string> channels;
    std::vector<float> data;
};

// Limits of what is read: the header's counts, checked against the file's size before anything
// is allocated, and a channel name's length (Virtuelium's reader reads 1023 characters).
inline constexpr int kMhdriMaxSide = 1 << 20;
inline constexpr int kMhdriMaxChannels = 1 << 16;
inline constexpr size_t kMhdriMaxNameBytes = 1023;

// True when the path ends in .mhdri (any case): the extension Virtuelium selects the format by.
bool has_mhdri_extension(const std::filesystem::path& path);

// "380nm" for 380 nm, "374.6875nm" for 374.6875 nm (the shortest text that reads back the same
// float).
std::string mhdri_channel_name(float wavelength_nm);
// The wavelength of a name "<number>nm" (spaces around allowed); false for anything else.
bool parse_mhdri_channel_name(const std::string& name, double& wavelength_nm);

// The bytes of a file, and the file written atomically (core/paths.h write_file_atomically).
// InputError naming the path for inconsistent sizes or a channel name with a line break.
std::string encode_mhdri(const MhdriImage& image, const std::string& path);
void write_mhdri(const std::filesystem::path& path, const MhdriImage& image);
// A spectral image, one channel per bin named mhdri_channel_name(its wavelength).
void write_mhdri(const std::filesystem::path& path, const SpectralImage& image);

// Reads a file; InputError naming it (one line) when the header is not Virtuelium's, a count is
// out of range or disagrees with the file's size, or a value is not finite. Header lines may end
// in "\r\n".
MhdriImage decode_mhdri(const std::string& bytes, const std::string& path);
MhdriImage read_mhdri(const std::filesystem::path& path);
// A spectral .mhdri: every channel a wavelength ("380nm"), strictly increasing; InputError
// otherwise.
SpectralImage read_spectral_mhdri(const std::filesystem::path& path);
SpectralImage to_spectral_image(const MhdriImage& image, const std::string& path);

}  // namespace vitrail::io
