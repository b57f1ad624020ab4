#include "vitrail/io/image_io.h"

#include <ImfChannelList.h>
#include <ImfStandardAttributes.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/paths.h"
#include "vitrail/io/exr_memory.h"

namespace vitrail::io {

namespace {

// libpng's errors end in a longjmp back to write_png8 with the message kept (nothing is
// printed: the one line on stderr is vitrail's); its warnings are dropped.
struct PngState {
    std::string bytes;
    std::string error;
};

void png_error_handler(png_structp png, png_const_charp message) {
    auto* st = static_cast<PngState*>(png_get_error_ptr(png));
    if (st) st->error = message ? message : "unknown error";
    png_longjmp(png, 1);
}

void png_warning_handler(png_structp, png_const_charp) {}

void png_write_memory(png_structp png, png_bytep data, png_size_t n) {
    auto* st = static_cast<PngState*>(png_get_io_ptr(png));
    st->bytes.append(reinterpret_cast<const char*>(data), n);
}

void png_flush_memory(png_structp) {}

}  // namespace

// The exponent a PNG gAMA chunk gives for a transfer (image_io.h): encoded = linear^gamma.
static double png_gamma(color::Transfer t) {
    switch (t) {
        case color::Transfer::Srgb: return 1.0 / 2.2;
        case color::Transfer::Rec2020: return 0.45;
        case color::Transfer::AdobeRgb: return 256.0 / 563.0;
        case color::Transfer::ProPhoto: return 1.0 / 1.8;
        case color::Transfer::Linear: return 1.0;
    }
    return 1.0 / 2.2;
}

static std::array<color::Chromaticity, 4> chromaticities_of(const color::RgbColorSpace& cs) {
    return {cs.primary(0), cs.primary(1), cs.primary(2), color::xyz_to_xy(cs.white_xyz())};
}

void write_png8(const std::string& path, const ImageF& rgb, const color::RgbColorSpace* space) {
    if (rgb.channels != 3) throw std::logic_error("write_png8 needs 3 channels");
    PngState st;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, png_error_handler, png_warning_handler);
    if (!png) input_error("{}: PNG write failed (out of memory)", path);
    png_infop info = png_create_info_struct(png);
    std::vector<unsigned char> row(size_t(rgb.width) * 3);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        input_error("{}: PNG write failed: {}", path, st.error);
    }
    if (!info) png_error(png, "out of memory");
    png_set_write_fn(png, &st, png_write_memory, png_flush_memory);
    png_set_IHDR(png, info, rgb.width, rgb.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (!space || space == &color::RgbColorSpace::srgb()) {
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    } else {
        // cHRM holds chromaticities with x, y >= 0 and x + y <= 1 (PNG 1.2 §4.2.2.1, as libpng
        // checks them); a space with a primary outside that (ACES AP0's blue has y < 0) gets gAMA
        // only: the file is written all the same (image_io.h).
        const auto c = chromaticities_of(*space);
        bool storable = true;
        for (const auto& p : c) storable &= p.x >= 0 && p.y >= 0 && p.x + p.y <= 1;
        if (storable) {
            png_set_benign_errors(png, 1);  // a triangle libpng still refuses: no cHRM, no failure
            png_set_cHRM(png, info, c[3].x, c[3].y, c[0].x, c[0].y, c[1].x, c[1].y, c[2].x, c[2].y);
        }
        png_set_gAMA(png, info, png_gamma(space->transfer()));
    }
    png_write_info(png, info);
    for (int y = 0; y < rgb.height; ++y) {
        const float* p = rgb.pixel(0, y);
        for (int i = 0; i < rgb.width * 3; ++i) {
            const float v = std::isfinite(p[i]) ? std::clamp(p[i], 0.0f, 1.0f) : 0.0f;
            row[size_t(i)] = static_cast<unsigned char>(std::lround(v * 255.0f));
        }
        png_write_row(png, row.data());
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    write_file_atomically(path, st.bytes);
}

static std::vector<std::string> default_names(int channels) {
    switch (channels) {
        case 1: return {"Y"};
        case 3: return {"R", "G", "B"};
        case 4: return {"R", "G", "B", "A"};
        default: {
            std::vector<std::string> n;
            for (int i = 0; i < channels; ++i) n.push_back(fmt::format("C{}", i));
            return n;
        }
    }
}

void add_chromaticities(Imf::Header& header, const color::RgbColorSpace* space) {
    const auto c = chromaticities_of(space ? *space : color::RgbColorSpace::srgb());
    const auto v = [](color::Chromaticity x) { return Imath::V2f(float(x.x), float(x.y)); };
    Imf::addChromaticities(header, Imf::Chromaticities(v(c[0]), v(c[1]), v(c[2]), v(c[3])));
}

void write_exr(const std::string& path, const ImageF& image, const std::vector<std::string>& names_in,
               const color::RgbColorSpace* space) {
    const auto names = names_in.empty() ? default_names(image.channels) : names_in;
    if (static_cast<int>(names.size()) != image.channels) throw std::logic_error("write_exr: channel names");
    MemoryExrStream stream;
    try {
        Imf::Header header(image.width, image.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        if (std::find(names.begin(), names.end(), "R") != names.end()) add_chromaticities(header, space);
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(float) * image.channels, ys = xs * image.width;
        for (int c = 0; c < image.channels; ++c) {
            header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(image.data.data() + c), xs, ys));
        }
        Imf::OutputFile out(stream, header);
        out.setFrameBuffer(fb);
        out.writePixels(image.height);
    } catch (const std::exception& e) {
        input_error("{}: cannot write EXR: {}", path, e.what());
    }
    write_file_atomically(path, stream.bytes());
}

ImageF read_exr(const std::string& path, std::vector<std::string>* channel_names) {
    check_regular_input(path, "EXR file");
    try {
        Imf::InputFile in(path.c_str());
        const auto dw = in.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        std::vector<std::string> names;
        if (channel_names && !channel_names->empty()) {
            names = *channel_names;
        } else {
            for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it)
                names.push_back(it.name());
        }
        ImageF img(w, h, static_cast<int>(names.size()));
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(float) * img.channels, ys = xs * w;
        for (int c = 0; c < img.channels; ++c) {
            if (!in.header().channels().findChannel(names[c])) input_error("{}: no channel '{}'", path, names[c]);
            char* base = (char*)(img.data.data() + c) - (dw.min.x * xs + dw.min.y * ys);
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, base, xs, ys));
        }
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
        if (channel_names) *channel_names = names;
        return img;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        input_error("{}: cannot read EXR: {}", path, e.what());
    }
}

ImageF read_png(const std::string& path) {
    check_regular_input(path, "PNG file");
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str())) input_error("{}: cannot read PNG", path);
    image.format = PNG_FORMAT_RGB;
    std::vector<unsigned char> buf(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, buf.data(), 0, nullptr)) {
        png_image_free(&image);
        input_error("{}: cannot decode PNG", path);
    }
    ImageF img(static_cast<int>(image.width), static_cast<int>(image.height), 3);
    for (size_t i = 0; i < buf.size(); ++i) img.data[i] = buf[i] / 255.0f;
    return img;
}

ColorTags read_png_color_tags(const std::string& path) {
    check_regular_input(path, "PNG file");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) input_error("{}: cannot open PNG file", path);
    PngState st;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, png_error_handler, png_warning_handler);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    ColorTags tags;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        std::fclose(f);
        input_error("{}: not a readable PNG file: {}", path, st.error);
    }
    png_init_io(png, f);
    png_read_info(png, info);
    int intent = 0;
    tags.srgb = png_get_sRGB(png, info, &intent) != 0;
    double g = 0;
    if (png_get_gAMA(png, info, &g)) tags.gamma = g;
    double wx, wy, rx, ry, gx, gy, bx, by;
    if (png_get_cHRM(png, info, &wx, &wy, &rx, &ry, &gx, &gy, &bx, &by))
        tags.chromaticities = std::array<color::Chromaticity, 4>{{{rx, ry}, {gx, gy}, {bx, by}, {wx, wy}}};
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return tags;
}

ColorTags read_exr_color_tags(const std::string& path) {
    check_regular_input(path, "EXR file");
    ColorTags tags;
    try {
        Imf::InputFile in(path.c_str());
        if (Imf::hasChromaticities(in.header())) {
            const Imf::Chromaticities& c = Imf::chromaticities(in.header());
            tags.chromaticities = std::array<color::Chromaticity, 4>{
                {{c.red.x, c.red.y}, {c.green.x, c.green.y}, {c.blue.x, c.blue.y}, {c.white.x, c.white.y}}};
        }
    } catch (const std::exception& e) {
        input_error("{}: not a readable EXR file: {}", path, e.what());
    }
    return tags;
}

}  // namespace vitrail::io
