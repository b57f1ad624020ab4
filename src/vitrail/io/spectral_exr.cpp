#include "vitrail/io/spectral_exr.h"
#include "vitrail/io/exr_memory.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <regex>

#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::io {

std::string spectral_channel_name(float wavelength_nm, int stokes) {
    std::string w = std::to_string(wavelength_nm);  // "%f": six decimals
    std::replace(w.begin(), w.end(), '.', ',');
    return fmt::format("S{}.{}nm", stokes, w);
}

bool parse_spectral_channel_name(const std::string& name, int& stokes, double& wavelength_nm) {
    // Fichet et al. 2021 §3.1: S<0-3>.<value><SI prefix>m (Hz not supported here).
    static const std::regex re(R"(^S([0-3])\.(\d*[,.]?\d*([Ee][+-]?\d+)?)(Y|Z|E|P|T|G|M|k|h|da|d|c|m|u|n|p)?m$)");
    std::smatch m;
    if (!std::regex_match(name, m, re)) return false;
    std::string v = m[2].str();
    std::replace(v.begin(), v.end(), ',', '.');
    if (v.empty() || v == ".") return false;
    const std::string prefix = m[4].str();
    static const std::pair<const char*, double> prefixes[] = {
        {"Y", 1e24}, {"Z", 1e21}, {"E", 1e18}, {"P", 1e15}, {"T", 1e12}, {"G", 1e9},
        {"M", 1e6},  {"k", 1e3},  {"h", 1e2},  {"da", 1e1}, {"", 1.0},   {"d", 1e-1},
        {"c", 1e-2}, {"m", 1e-3}, {"u", 1e-6}, {"n", 1e-9}, {"p", 1e-12}};
    double scale = 0;
    for (const auto& [p, s] : prefixes)
        if (prefix == p) scale = s;
    stokes = std::stoi(m[1].str());
    wavelength_nm = std::stod(v) * scale * 1e9;
    return std::isfinite(wavelength_nm) && wavelength_nm > 0;
}

void write_spectral_exr(const std::filesystem::path& path, const SpectralImage& img, const ImageF* rgb,
                        const color::RgbColorSpace* rgb_space) {
    if (img.width <= 0 || img.height <= 0 || img.bins() == 0 ||
        img.data.size() != static_cast<size_t>(img.width) * img.height * img.bins())
        input_error("{}: spectral image {}x{} with {} bins has inconsistent data", path.string(), img.width, img.height,
                    img.bins());
    if (!std::is_sorted(img.wavelengths_nm.begin(), img.wavelengths_nm.end()) ||
        std::adjacent_find(img.wavelengths_nm.begin(), img.wavelengths_nm.end()) != img.wavelengths_nm.end())
        input_error("{}: spectral bin wavelengths must be strictly increasing", path.string());
    if (rgb && (rgb->width != img.width || rgb->height != img.height || rgb->channels != 3))
        input_error("{}: RGB preview is {}x{}x{}, expected {}x{}x3", path.string(), rgb->width, rgb->height,
                    rgb->channels, img.width, img.height);
    MemoryExrStream stream;
    {
        try {
            Imf::Header header(img.width, img.height);
            header.compression() = Imf::ZIP_COMPRESSION;
            header.insert("spectralLayoutVersion", Imf::StringAttribute(kSpectralLayoutVersion));
            header.insert("emissiveUnits", Imf::StringAttribute(kEmissiveUnits));
            Imf::FrameBuffer fb;
            if (rgb) {
                add_chromaticities(header, rgb_space);
                const size_t xs = 3 * sizeof(float), ys = xs * static_cast<size_t>(img.width);
                const char* names[3] = {"R", "G", "B"};
                for (int c = 0; c < 3; ++c) {
                    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
                    fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(rgb->data.data() + c), xs, ys));
                }
            }
            const size_t xs = static_cast<size_t>(img.bins()) * sizeof(float), ys = xs * static_cast<size_t>(img.width);
            for (int b = 0; b < img.bins(); ++b) {
                const std::string name = spectral_channel_name(img.wavelengths_nm[static_cast<size_t>(b)]);
                header.channels().insert(name, Imf::Channel(Imf::FLOAT));
                fb.insert(name, Imf::Slice(Imf::FLOAT, (char*)(img.data.data() + b), xs, ys));
            }
            Imf::OutputFile out(stream, header);
            out.setFrameBuffer(fb);
            out.writePixels(img.height);
        } catch (const InputError&) {
            throw;
        } catch (const std::exception& e) {
            input_error("{}: cannot write spectral EXR: {}", path.string(), e.what());
        }
    }
    write_file_atomically(path, stream.bytes());
}

SpectralExr read_spectral_exr(const std::filesystem::path& path) {
    SpectralExr r;
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header& h = in.header();
        const auto dw = h.dataWindow();
        const int w = dw.max.x - dw.min.x + 1, ht = dw.max.y - dw.min.y + 1;
        std::vector<std::pair<double, std::string>> bands;
        bool has_rgb = true;
        for (const char* c : {"R", "G", "B"}) has_rgb = has_rgb && h.channels().findChannel(c) != nullptr;
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
            int stokes;
            double l;
            if (parse_spectral_channel_name(it.name(), stokes, l) && stokes == 0) bands.emplace_back(l, it.name());
        }
        if (bands.empty()) input_error("{}: no emissive spectral channels (S0.<wavelength>nm)", path.string());
        std::sort(bands.begin(), bands.end());
        std::vector<float> lambdas;
        for (const auto& b : bands) lambdas.push_back(static_cast<float>(b.first));
        r.image = SpectralImage(w, ht, lambdas);
        Imf::FrameBuffer fb;
        // Slices are addressed from the data window's origin (OpenEXR's base-pointer convention).
        const size_t n = bands.size();
        const size_t xs = n * sizeof(float), ys = xs * static_cast<size_t>(w);
        char* base = (char*)r.image.data.data() - dw.min.x * static_cast<long>(xs) - dw.min.y * static_cast<long>(ys);
        for (size_t b = 0; b < n; ++b)
            fb.insert(bands[b].second, Imf::Slice(Imf::FLOAT, base + b * sizeof(float), xs, ys));
        if (has_rgb) {
            r.rgb_preview = ImageF(w, ht, 3);
            const size_t rxs = 3 * sizeof(float), rys = rxs * static_cast<size_t>(w);
            char* rbase = (char*)r.rgb_preview.data.data() - dw.min.x * static_cast<long>(rxs) -
                          dw.min.y * static_cast<long>(rys);
            const char* names[3] = {"R", "G", "B"};
            for (int c = 0; c < 3; ++c)
                fb.insert(names[c], Imf::Slice(Imf::FLOAT, rbase + c * sizeof(float), rxs, rys));
        }
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
        if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("spectralLayoutVersion"))
            r.layout_version = a->value();
        if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("emissiveUnits")) r.emissive_units = a->value();
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        input_error("{}: cannot read spectral EXR: {}", path.string(), e.what());
    }
    return r;
}

}  // namespace vitrail::io
