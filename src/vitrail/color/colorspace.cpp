#include "vitrail/color/colorspace.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "vitrail/core/error.h"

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

std::vector<std::string> RgbColorSpace::names() { return {"srgb", "display-p3", "rec2020", "acescg"}; }

const RgbColorSpace& RgbColorSpace::by_name(const std::string& name) {
    std::string n = name;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    if (n == "srgb") return srgb();
    if (n == "display-p3" || n == "p3") return display_p3();
    if (n == "rec2020" || n == "rec.2020" || n == "bt2020") return rec2020();
    if (n == "acescg") return acescg();
    input_error("unknown colour space '{}' (expected srgb, display-p3, rec2020 or acescg)", name);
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

double encode(Transfer t, double v) {
    switch (t) {
        case Transfer::Srgb: return srgb_encode(v);
        case Transfer::Rec2020: return rec2020_encode(v);
        case Transfer::Linear: return std::max(0.0, v);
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
