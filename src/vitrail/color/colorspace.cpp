#include "vitrail/color/colorspace.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"

namespace vitrail::color {

Vec3d xy_to_xyz(Chromaticity c, double Y) {
    if (c.y == 0) return {0, 0, 0};
    return {c.x * Y / c.y, Y, (1.0 - c.x - c.y) * Y / c.y};
}

Chromaticity xyz_to_xy(const Vec3d& xyz) {
    const double s = xyz[0] + xyz[1] + xyz[2];
    if (s == 0) return {0, 0};
    return {xyz[0] / s, xyz[1] / s};
}

RgbColorSpace::RgbColorSpace(std::string name, Chromaticity r, Chromaticity g, Chromaticity b, Vec3d white_xyz,
                             Transfer transfer)
    : m_name(std::move(name)), m_primaries{r, g, b}, m_white(white_xyz), m_transfer(transfer) {
    // SMPTE RP 177 §3.3: the columns are the primaries' XYZ (Y = 1), each scaled so that
    // their sum is the white: P * S = W  ->  S = P^-1 W, M = P diag(S).
    const Mat3d p = Mat3d::from_columns(xy_to_xyz(r), xy_to_xyz(g), xy_to_xyz(b));
    const Vec3d s = p.inverse() * white_xyz;
    m_rgb_to_xyz = p * Mat3d::diag(s);
    m_xyz_to_rgb = m_rgb_to_xyz.inverse();
}

namespace {
const Vec3d kD65 = xy_to_xyz({0.3127, 0.3290});
}

const RgbColorSpace& RgbColorSpace::srgb() {
    static const RgbColorSpace s("srgb", {0.640, 0.330}, {0.300, 0.600}, {0.150, 0.060}, kD65, Transfer::Srgb);
    return s;
}
const RgbColorSpace& RgbColorSpace::display_p3() {
    static const RgbColorSpace s("display-p3", {0.680, 0.320}, {0.265, 0.690}, {0.150, 0.060}, kD65, Transfer::Srgb);
    return s;
}
const RgbColorSpace& RgbColorSpace::rec2020() {
    static const RgbColorSpace s("rec2020", {0.708, 0.292}, {0.170, 0.797}, {0.131, 0.046}, kD65, Transfer::Rec2020);
    return s;
}
const RgbColorSpace& RgbColorSpace::acescg() {
    static const RgbColorSpace s("acescg", {0.713, 0.293}, {0.165, 0.830}, {0.128, 0.044},
                                 xy_to_xyz({0.32168, 0.33767}), Transfer::Linear);
    return s;
}

const RgbColorSpace& RgbColorSpace::adobe_rgb() {
    static const RgbColorSpace s("adobe-rgb", {0.64, 0.33}, {0.21, 0.71}, {0.15, 0.06}, kD65, Transfer::AdobeRgb);
    return s;
}
const RgbColorSpace& RgbColorSpace::prophoto_rgb() {
    static const RgbColorSpace s("prophoto-rgb", {0.7347, 0.2653}, {0.1596, 0.8404}, {0.0366, 0.0001},
                                 xy_to_xyz({0.3457, 0.3585}), Transfer::ProPhoto);
    return s;
}

std::vector<std::string> RgbColorSpace::names() {
    return {"srgb", "display-p3", "rec2020", "acescg", "adobe-rgb", "prophoto-rgb"};
}

RgbColorSpace RgbColorSpace::from_matrix(std::string name, const Mat3d& xyz_to_rgb, Transfer transfer) {
    const Mat3d rgb_to_xyz = xyz_to_rgb.inverse();
    const Vec3d white = rgb_to_xyz * Vec3d{1, 1, 1};
    Chromaticity p[3];
    for (int i = 0; i < 3; ++i) p[i] = xyz_to_xy({rgb_to_xyz[0][i], rgb_to_xyz[1][i], rgb_to_xyz[2][i]});
    // White with Y = 1, as the constructor takes it (a profile's (1, 1, 1) may have another Y).
    RgbColorSpace s(std::move(name), p[0], p[1], p[2], {white[0] / white[1], 1.0, white[2] / white[1]}, transfer);
    // Keep the profile's own matrices (the constructor's are the same up to that scale and rounding).
    s.m_rgb_to_xyz = rgb_to_xyz;
    s.m_xyz_to_rgb = xyz_to_rgb;
    return s;
}

const RgbColorSpace& RgbColorSpace::from_profile(const std::string& path) {
    static std::mutex mutex;
    static std::map<std::string, std::unique_ptr<RgbColorSpace>> loaded;
    // Read each time, kept by path and text: a file changed since is read anew.
    const std::string text = read_text_input(path, "RGB profile");
    const std::string key = path + '\0' + text;
    const std::lock_guard<std::mutex> lock(mutex);
    if (auto it = loaded.find(key); it != loaded.end()) return *it->second;
    std::istringstream in(text);
    std::vector<double> m;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] == '#') continue;  // '#' only at the start of a line
        std::istringstream ls(line);
        std::string tok;
        while (ls >> tok) {
            char* end = nullptr;
            const double v = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0' || !std::isfinite(v))
                input_error("{}: '{}' is not a number (an RGB profile is nine numbers, the XYZ to RGB matrix)", path,
                            tok);
            m.push_back(v);
        }
    }
    if (m.size() != 9)
        input_error("{}: an RGB profile is nine numbers (the XYZ to RGB matrix), this one has {}", path, m.size());
    Mat3d mat;
    for (int i = 0; i < 9; ++i) mat[i / 3][i % 3] = m[i];
    const double det = mat.determinant();
    if (!(std::fabs(det) > 1e-9) || !std::isfinite(det)) input_error("{}: the RGB profile's matrix is singular", path);
    RgbColorSpace s = from_matrix(path, mat, Transfer::Linear);
    if (!(s.white_xyz()[1] > 0)) input_error("{}: the RGB profile's white (RGB 1, 1, 1) has no luminance", path);
    return *loaded.emplace(key, std::make_unique<RgbColorSpace>(std::move(s))).first->second;
}

const RgbColorSpace& RgbColorSpace::by_name_or_profile(const std::string& choice) {
    std::string n = choice;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const auto& name : names())
        if (n == name) return by_name(choice);
    std::error_code ec;
    if (std::filesystem::is_regular_file(choice, ec)) return from_profile(choice);
    return by_name(choice);  // the unknown-name error
}

const RgbColorSpace& RgbColorSpace::by_name(const std::string& name) {
    std::string n = name;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    if (n == "srgb") return srgb();
    if (n == "display-p3" || n == "p3") return display_p3();
    if (n == "rec2020" || n == "rec.2020" || n == "bt2020") return rec2020();
    if (n == "acescg") return acescg();
    if (n == "adobe-rgb" || n == "adobergb") return adobe_rgb();
    if (n == "prophoto-rgb" || n == "prophoto" || n == "romm") return prophoto_rgb();
    input_error(
        "unknown colour space '{}' (expected srgb, display-p3, rec2020, acescg, adobe-rgb, prophoto-rgb, or an RGB "
        "profile file)",
        name);
}

double srgb_encode(double v) {
    if (!(v > 0.0)) return 0.0;
    if (v <= 0.0031308) return 12.92 * v;
    return 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

double srgb_decode(double e) {
    if (!(e > 0.0)) return 0.0;
    if (e <= 0.04045) return e / 12.92;
    return std::pow((e + 0.055) / 1.055, 2.4);
}

double rec2020_encode(double v) {
    constexpr double alpha = 1.09929682680944, beta = 0.018053968510807;
    if (!(v > 0.0)) return 0.0;
    if (v < beta) return 4.5 * v;
    return alpha * std::pow(v, 0.45) - (alpha - 1.0);
}

double adobe_rgb_encode(double v) {
    if (!(v > 0.0)) return 0.0;
    return std::pow(v, 256.0 / 563.0);
}

double prophoto_encode(double v) {
    if (!(v > 0.0)) return 0.0;
    if (v < 1.0 / 512.0) return 16.0 * v;
    return std::pow(v, 1.0 / 1.8);
}

double encode(Transfer t, double v) {
    switch (t) {
        case Transfer::Srgb: return srgb_encode(v);
        case Transfer::Rec2020: return rec2020_encode(v);
        case Transfer::Linear: return std::max(0.0, v);
        case Transfer::AdobeRgb: return adobe_rgb_encode(v);
        case Transfer::ProPhoto: return prophoto_encode(v);
    }
    return v;
}

int to_8bit(double e) {
    if (!(e > 0.0)) return 0;
    return static_cast<int>(std::clamp(std::lround(e * 255.0), 0L, 255L));
}

Vec3d xyz_to_lab(const Vec3d& xyz, const Vec3d& w) {
    // CIE 015:2018 eqs. 8.2-8.6 with the linear segment below (6/29)^3.
    auto f = [](double t) {
        constexpr double d = 6.0 / 29.0;
        return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
    };
    const double fx = f(xyz[0] / w[0]), fy = f(xyz[1] / w[1]), fz = f(xyz[2] / w[2]);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

}  // namespace vitrail::color
