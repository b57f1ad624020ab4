#include "vitrail/color/rgb_to_spectrum.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "vitrail/color/illuminants.h"
#include "vitrail/color/xyz.h"
#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::color {

namespace {
constexpr char kMagic[8] = {'V', 'T', 'R', 'G', 'B', '2', 'S', 'P'};
constexpr int32_t kVersion = 2;
// The committed table (see data/color/README.md for the command that regenerates it).
constexpr const char* kSrgbTable = "color/srgb_to_spectrum_48x64.bin";
}  // namespace

float SigmoidPolynomial::max_value(float a, float b) const {
    float m = std::max((*this)(a), (*this)(b));
    if (c0 != 0.0f) {
        const float v = -c1 / (2.0f * c0);
        if (v > a && v < b) m = std::max(m, (*this)(v));
    }
    return m;
}

std::vector<float> RgbToSpectrumTable::make_z_nodes(int res) {
    auto smoothstep = [](double x) { return x * x * (3.0 - 2.0 * x); };
    std::vector<float> z(static_cast<size_t>(res));
    for (int k = 0; k < res; ++k) z[k] = static_cast<float>(smoothstep(smoothstep(double(k) / (res - 1))));
    return z;
}

std::vector<float> RgbToSpectrumTable::make_xy_nodes(int res) {
    std::vector<float> n(static_cast<size_t>(res));
    for (int k = 0; k < res; ++k) {
        const double x = double(k) / (res - 1);
        n[k] = static_cast<float>(x * x * (3.0 - 2.0 * x));
    }
    return n;
}

RgbToSpectrumTable RgbToSpectrumTable::load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) input_error("{}: cannot open RGB-to-spectrum table", path);
    char magic[8];
    int32_t version = 0, rxy = 0, rz = 0;
    in.read(magic, 8);
    in.read(reinterpret_cast<char*>(&version), 4);
    in.read(reinterpret_cast<char*>(&rxy), 4);
    in.read(reinterpret_cast<char*>(&rz), 4);
    if (!in || std::memcmp(magic, kMagic, 8) != 0 || version != kVersion || rxy < 2 || rxy > 256 || rz < 2 || rz > 256)
        input_error("{}: not a vitrail RGB-to-spectrum table (version {})", path, kVersion);
    RgbToSpectrumTable t;
    t.res_xy = rxy;
    t.res_z = rz;
    t.z_nodes.resize(static_cast<size_t>(rz));
    t.xy_nodes.resize(static_cast<size_t>(rxy));
    t.coeffs.resize(static_cast<size_t>(3) * rz * rxy * rxy * 3);
    in.read(reinterpret_cast<char*>(t.z_nodes.data()), static_cast<std::streamsize>(t.z_nodes.size() * 4));
    in.read(reinterpret_cast<char*>(t.xy_nodes.data()), static_cast<std::streamsize>(t.xy_nodes.size() * 4));
    in.read(reinterpret_cast<char*>(t.coeffs.data()), static_cast<std::streamsize>(t.coeffs.size() * 4));
    if (!in) input_error("{}: RGB-to-spectrum table is truncated", path);
    in.peek();
    if (!in.eof()) input_error("{}: RGB-to-spectrum table has trailing bytes", path);
    return t;
}

void RgbToSpectrumTable::save(const std::string& path) const {
    write_atomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) input_error("{}: cannot write", tmp.string());
        const int32_t rxy = res_xy, rz = res_z;
        out.write(kMagic, 8);
        out.write(reinterpret_cast<const char*>(&kVersion), 4);
        out.write(reinterpret_cast<const char*>(&rxy), 4);
        out.write(reinterpret_cast<const char*>(&rz), 4);
        out.write(reinterpret_cast<const char*>(z_nodes.data()), static_cast<std::streamsize>(z_nodes.size() * 4));
        out.write(reinterpret_cast<const char*>(xy_nodes.data()), static_cast<std::streamsize>(xy_nodes.size() * 4));
        out.write(reinterpret_cast<const char*>(coeffs.data()), static_cast<std::streamsize>(coeffs.size() * 4));
        out.close();
        if (!out) input_error("{}: write failed", tmp.string());
    });
}

static RgbColorSpace space_with_white(const RgbColorSpace& s, const spectral::PiecewiseLinearSpectrum& white) {
    return RgbColorSpace(s.name(), s.primary(0), s.primary(1), s.primary(2), white_xyz(white), s.transfer());
}

RgbToSpectrum::RgbToSpectrum(RgbToSpectrumTable table, const RgbColorSpace& space,
                             spectral::PiecewiseLinearSpectrum white)
    : m_table(std::move(table)), m_space(space_with_white(space, white)), m_white(std::move(white)) {}

const RgbToSpectrum& RgbToSpectrum::srgb() {
    static const RgbToSpectrum r(RgbToSpectrumTable::load(data_file(kSrgbTable).string()), RgbColorSpace::srgb(),
                                 illuminant_d65());
    return r;
}

SigmoidPolynomial RgbToSpectrum::fit(float r, float g, float b) const {
    float rgb[3] = {std::clamp(r, 0.0f, 1.0f), std::clamp(g, 0.0f, 1.0f), std::clamp(b, 0.0f, 1.0f)};
    if (!(rgb[0] == rgb[0]) || !(rgb[1] == rgb[1]) || !(rgb[2] == rgb[2])) return {0, 0, 0};  // NaN
    if (rgb[0] == rgb[1] && rgb[1] == rgb[2]) {
        // A flat spectrum: s(c2) = v  <=>  c2 = (v - 1/2) / sqrt(v (1 - v)) (+-inf at 0 and 1).
        const float v = rgb[0];
        return {0, 0, (v - 0.5f) / std::sqrt(v * (1.0f - v))};
    }
    const int l = rgb[0] > rgb[1] ? (rgb[0] > rgb[2] ? 0 : 2) : (rgb[1] > rgb[2] ? 1 : 2);
    const float z = rgb[l];
    const float x = rgb[(l + 1) % 3] / z;
    const float y = rgb[(l + 2) % 3] / z;
    // Interval and fraction of v on an increasing node axis.
    auto locate = [](const std::vector<float>& n, float v, int& i, float& f) {
        i = static_cast<int>(std::upper_bound(n.begin(), n.end(), v) - n.begin()) - 1;
        i = std::clamp(i, 0, static_cast<int>(n.size()) - 2);
        f = std::clamp((v - n[i]) / (n[i + 1] - n[i]), 0.0f, 1.0f);
    };
    int xi, yi, zi;
    float dx, dy, dz;
    locate(m_table.xy_nodes, x, xi, dx);
    locate(m_table.xy_nodes, y, yi, dy);
    locate(m_table.z_nodes, z, zi, dz);
    float c[3];
    for (int i = 0; i < 3; ++i) {
        auto co = [&](int dzi, int dyi, int dxi) {
            return m_table.coeffs[m_table.index(l, zi + dzi, yi + dyi, xi + dxi) + i];
        };
        auto lx = [&](int dzi, int dyi) { return co(dzi, dyi, 0) + dx * (co(dzi, dyi, 1) - co(dzi, dyi, 0)); };
        const float a0 = lx(0, 0) + dy * (lx(0, 1) - lx(0, 0));
        const float a1 = lx(1, 0) + dy * (lx(1, 1) - lx(1, 0));
        c[i] = a0 + dz * (a1 - a0);
    }
    return {c[0], c[1], c[2]};
}

spectral::DenseSpectrum rgb_reflectance(float r, float g, float b) {
    const SigmoidPolynomial p = RgbToSpectrum::srgb().fit(r, g, b);
    return spectral::DenseSpectrum::from_function([&](float l) { return p(l); });
}

spectral::DenseSpectrum rgb_unbounded(float r, float g, float b) {
    const float m = std::max({r, g, b});
    if (!(m > 0.0f)) return spectral::DenseSpectrum(0.0f);
    const float scale = 2.0f * m;
    const SigmoidPolynomial p = RgbToSpectrum::srgb().fit(r / scale, g / scale, b / scale);
    return spectral::DenseSpectrum::from_function([&](float l) { return scale * p(l); });
}

spectral::DenseSpectrum rgb_illuminant(float r, float g, float b) {
    static const spectral::DenseSpectrum white = [] {
        const auto& d65 = RgbToSpectrum::srgb().illuminant();
        const auto& obs = spectral::Observer::cie1931();
        const double y = cmf_sum([&](float l) { return d65(l); }, obs)[1];
        spectral::DenseSpectrum w(d65);
        w *= static_cast<float>(obs.ybar_sum() / y);
        return w;
    }();
    return rgb_unbounded(r, g, b) * white;
}

}  // namespace vitrail::color
