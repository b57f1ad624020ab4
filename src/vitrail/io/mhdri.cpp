#include "vitrail/io/mhdri.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/paths.h"

namespace vitrail::io {

static_assert(std::endian::native == std::endian::little, ".mhdri values are written little-endian");

namespace {

// The next header line of `bytes` from `pos` (without its "\n" or "\r\n"); false at the end
// of the file or past kMhdriMaxNameBytes without a line break.
bool next_line(const std::string& bytes, size_t& pos, std::string& line) {
    const size_t limit = std::min(bytes.size(), pos + kMhdriMaxNameBytes + 2);
    const size_t nl = bytes.find('\n', pos);
    if (nl == std::string::npos || nl >= limit) return false;
    line.assign(bytes, pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    return true;
}

// "W\tH\tC" (Virtuelium reads it with fscanf "%d\t%d\t%d", so tabs or spaces between them).
bool parse_counts(const std::string& line, long long (&v)[3]) {
    const char* p = line.data();
    const char* end = p + line.size();
    for (int i = 0; i < 3; ++i) {
        while (p < end && (*p == '\t' || *p == ' ')) ++p;
        if (p == end || !std::isdigit(static_cast<unsigned char>(*p))) return false;
        const auto r = std::from_chars(p, end, v[i]);
        if (r.ec != std::errc()) return false;
        p = r.ptr;
    }
    while (p < end && (*p == '\t' || *p == ' ')) ++p;
    return p == end;
}

}  // namespace

bool has_mhdri_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".mhdri";
}

std::string mhdri_channel_name(float wavelength_nm) { return fmt::format("{}nm", wavelength_nm); }

bool parse_mhdri_channel_name(const std::string& name, double& wavelength_nm) {
    size_t b = 0, e = name.size();
    while (b < e && std::isspace(static_cast<unsigned char>(name[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(name[e - 1]))) --e;
    if (e - b < 3 || name.compare(e - 2, 2, "nm") != 0) return false;
    e -= 2;
    while (e > b && name[e - 1] == ' ') --e;
    double v = 0;
    const auto r = std::from_chars(name.data() + b, name.data() + e, v);
    if (r.ec != std::errc() || r.ptr != name.data() + e || !std::isfinite(v) || !(v > 0)) return false;
    wavelength_nm = v;
    return true;
}

std::string encode_mhdri(const MhdriImage& img, const std::string& path) {
    const size_t c = img.channels.size();
    if (img.width < 1 || img.height < 1 || img.width > kMhdriMaxSide || img.height > kMhdriMaxSide || c < 1 ||
        c > static_cast<size_t>(kMhdriMaxChannels) ||
        img.data.size() != static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * c)
        input_error("{}: .mhdri image {}x{} with {} channels has inconsistent data", path, img.width, img.height, c);
    std::string out = fmt::format("MHDRI\n{}\t{}\t{}\n", img.width, img.height, c);
    for (const auto& name : img.channels) {
        if (name.empty() || name.size() > kMhdriMaxNameBytes || name.find_first_of("\r\n") != std::string::npos)
            input_error("{}: .mhdri channel name '{}' is empty, too long or has a line break", path, name);
        out += name;
        out += '\n';
    }
    const size_t header = out.size();
    out.resize(header + img.data.size() * sizeof(float));
    std::memcpy(out.data() + header, img.data.data(), img.data.size() * sizeof(float));
    return out;
}

void write_mhdri(const std::filesystem::path& path, const MhdriImage& image) {
    write_file_atomically(path, encode_mhdri(image, path.string()));
}

void write_mhdri(const std::filesystem::path& path, const SpectralImage& image) {
    if (image.bins() == 0 || image.data.size() != static_cast<size_t>(image.width) * image.height * image.bins())
        input_error("{}: spectral image {}x{} with {} bins has inconsistent data", path.string(), image.width,
                    image.height, image.bins());
    MhdriImage m;
    m.width = image.width;
    m.height = image.height;
    for (float l : image.wavelengths_nm) m.channels.push_back(mhdri_channel_name(l));
    m.data = image.data;
    write_mhdri(path, m);
}

MhdriImage decode_mhdri(const std::string& bytes, const std::string& path) {
    size_t pos = 0;
    std::string line;
    if (!next_line(bytes, pos, line) || line != "MHDRI")
        input_error("{}: not an .mhdri image (its first line is not MHDRI)", path);
    long long n[3] = {0, 0, 0};
    if (!next_line(bytes, pos, line) || !parse_counts(line, n))
        input_error("{}: .mhdri second line must be WIDTH<TAB>HEIGHT<TAB>CHANNELS", path);
    if (n[0] < 1 || n[0] > kMhdriMaxSide || n[1] < 1 || n[1] > kMhdriMaxSide || n[2] < 1 || n[2] > kMhdriMaxChannels)
        input_error("{}: .mhdri size {} x {} x {} channels is out of range (sides 1 to {}, 1 to {} channels)", path,
                    n[0], n[1], n[2], kMhdriMaxSide, kMhdriMaxChannels);
    // Every channel name takes a line: at least 1 byte each, checked before the names are read.
    if (static_cast<unsigned long long>(n[2]) > bytes.size() - pos)
        input_error("{}: .mhdri is truncated ({} channel names announced, {} bytes left)", path, n[2],
                    bytes.size() - pos);
    MhdriImage img;
    img.width = static_cast<int>(n[0]);
    img.height = static_cast<int>(n[1]);
    img.channels.reserve(static_cast<size_t>(n[2]));
    for (long long c = 0; c < n[2]; ++c) {
        if (!next_line(bytes, pos, line))
            input_error("{}: .mhdri channel name {} of {} is missing or longer than {} bytes", path, c + 1, n[2],
                        kMhdriMaxNameBytes);
        img.channels.push_back(line);
    }
    // Sides up to 2^20 and 2^16 channels: the product fits in 64 bits.
    const uint64_t values = uint64_t(n[0]) * uint64_t(n[1]) * uint64_t(n[2]);
    const uint64_t left = bytes.size() - pos;
    if (left != values * sizeof(float))
        input_error("{}: .mhdri of {} x {} x {} float32 needs {} bytes of values, the file has {}", path, n[0], n[1],
                    n[2], values * sizeof(float), left);
    img.data.resize(values);
    std::memcpy(img.data.data(), bytes.data() + pos, values * sizeof(float));
    for (uint64_t i = 0; i < values; ++i)
        if (!std::isfinite(img.data[i])) {
            const uint64_t px = i / uint64_t(n[2]);
            input_error("{}: .mhdri value at pixel ({}, {}) channel '{}' is not finite", path, px % uint64_t(n[0]),
                        px / uint64_t(n[0]), img.channels[i % uint64_t(n[2])]);
        }
    return img;
}

MhdriImage read_mhdri(const std::filesystem::path& path) {
    const std::string p = path.string();
    return decode_mhdri(read_input_file(p, ".mhdri image", kMaxBinaryFileBytes), p);
}

SpectralImage to_spectral_image(const MhdriImage& m, const std::string& path) {
    std::vector<float> lambdas;
    for (const auto& name : m.channels) {
        double l = 0;
        if (!parse_mhdri_channel_name(name, l))
            input_error("{}: .mhdri channel '{}' is not a wavelength such as 380nm (not a spectral image)", path, name);
        if (!lambdas.empty() && !(static_cast<float>(l) > lambdas.back()))
            input_error("{}: .mhdri channel wavelengths must strictly increase ('{}' after {}nm)", path, name,
                        lambdas.back());
        lambdas.push_back(static_cast<float>(l));
    }
    SpectralImage s(m.width, m.height, std::move(lambdas));
    s.data = m.data;
    return s;
}

SpectralImage read_spectral_mhdri(const std::filesystem::path& path) {
    return to_spectral_image(read_mhdri(path), path.string());
}

}  // namespace vitrail::io
