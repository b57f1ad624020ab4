#include "vitrail/scene/light.h"

#include <algorithm>
#include <cmath>

#include "vitrail/color/xyz.h"
#include "vitrail/spectral/observer.h"

namespace vitrail::scene {

size_t AreaLights::pick(float u) const {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
    return std::min(static_cast<size_t>(it - cdf.begin()), triangles.size() - 1);
}

void EnvironmentLight::set_constant(const DenseSpectrum& r) {
    present = true;
    is_sky = false;
    is_image = false;
    radiance = r;
}

void EnvironmentLight::set_image(int width, int height, const std::vector<float>& rgb, float scale) {
    present = true;
    is_sky = false;
    is_image = true;
    m_width = width;
    m_height = height;
    // rgb_illuminant's white: D65 scaled to a relative luminance of 1 (color/rgb_to_spectrum.h).
    const auto& d65 = color::RgbToSpectrum::srgb().illuminant();
    const auto& obs = spectral::Observer::cie1931();
    m_white = DenseSpectrum(d65);
    m_white *= static_cast<float>(obs.ybar_sum() / color::cmf_sum([&](float l) { return d65(l); }, obs)[1]);
    m_texels.assign(size_t(width) * height, {});
    std::vector<double> w(m_texels.size());
    double mean[3] = {0, 0, 0}, sin_sum = 0;
    for (int y = 0; y < height; ++y) {
        const double sin_t = std::sin(kPiD * (y + 0.5) / height);
        for (int x = 0; x < width; ++x) {
            const size_t i = size_t(y) * width + x;
            const float r = rgb[3 * i] * scale, g = rgb[3 * i + 1] * scale, b = rgb[3 * i + 2] * scale;
            // rgb_unbounded (color/rgb_to_spectrum.h): 2m sigmoid(fit(rgb / 2m)), m = max(r, g, b).
            const float m = std::max({r, g, b});
            if (m > 0) m_texels[i] = {color::RgbToSpectrum::srgb().fit(r / (2 * m), g / (2 * m), b / (2 * m)), 2 * m};
            w[i] = (double(r) + g + b) * sin_t;
            mean[0] += r * sin_t;
            mean[1] += g * sin_t;
            mean[2] += b * sin_t;
            sin_sum += sin_t;
        }
    }
    // A texel of light never gets a zero pdf (a floor of 1e-6 of the mean weight).
    double total = 0;
    for (double v : w) total += v;
    const double floor = total > 0 ? 1e-6 * total / double(w.size()) : 1.0;
    for (double& v : w) v = std::max(v, floor);
    m_cells = AliasTable(w);
    radiance = color::rgb_illuminant(float(mean[0] / sin_sum), float(mean[1] / sin_sum), float(mean[2] / sin_sum));
}

uint32_t EnvironmentLight::texel_of(Vec3f d) const {
    float u = 0.5f - std::atan2(d.y, d.x) / (2 * kPi);
    if (u < 0) u += 1;
    const float v = std::acos(std::clamp(d.z, -1.0f, 1.0f)) / kPi;
    const int x = std::clamp(static_cast<int>(u * m_width), 0, m_width - 1);
    const int y = std::clamp(static_cast<int>(v * m_height), 0, m_height - 1);
    return static_cast<uint32_t>(y * m_width + x);
}

void EnvironmentLight::set_sky(const sun::SkyModel& s) {
    present = true;
    is_sky = true;
    is_image = false;
    sky = s;
    std::vector<double> w(kPhi * kZ);
    for (int iz = 0; iz < kZ; ++iz)
        for (int ip = 0; ip < kPhi; ++ip) {
            // The cell's maximum over a 3 x 3 stencil, so that no bright cell gets a tiny pdf.
            double m = 0;
            for (int a = 0; a <= 2; ++a)
                for (int b = 0; b <= 2; ++b) {
                    const float z = std::min((iz + a * 0.5f) / kZ, 0.999f);
                    const float phi = 2 * kPi * (ip + b * 0.5f) / kPhi;
                    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
                    m = std::max(m, double(s.relative({r * std::cos(phi), r * std::sin(phi), std::max(z, 1e-4f)})));
                }
            w[iz * kPhi + ip] = m + 1e-6;
        }
    m_cells = AliasTable(w);
}

Vec3f EnvironmentLight::sample(float u_cell, float u1, float u2, float* pdf) const {
    if (is_image) {  // a texel by its weight, uniform in its (u, v) rectangle
        const uint32_t cell = m_cells.sample(u_cell);
        const int x = static_cast<int>(cell % m_width), y = static_cast<int>(cell / m_width);
        const float theta = kPi * (y + u2) / m_height, phi = 2 * kPi * (0.5f - (x + u1) / m_width);
        const float st = std::sin(theta);
        *pdf = st > 1e-7f ? m_cells.pmf(cell) * float(m_width) * float(m_height) / (2 * kPi * kPi * st) : 0.0f;
        return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
    }
    if (!is_sky) {  // uniform sphere
        const float z = 1.0f - 2.0f * u1;
        const float r = safe_sqrt(1.0f - z * z), phi = 2.0f * kPi * u2;
        *pdf = 1.0f / (4.0f * kPi);
        return {r * std::cos(phi), r * std::sin(phi), z};
    }
    const uint32_t cell = m_cells.sample(u_cell);
    const float u1r = u1;
    const int iz = static_cast<int>(cell / kPhi), ip = static_cast<int>(cell % kPhi);
    const float z = (iz + u1r) / kZ;
    const float phi = 2 * kPi * (ip + u2) / kPhi;
    const float r = safe_sqrt(1 - z * z);
    *pdf = m_cells.pmf(cell) * (kPhi * kZ) / (2 * kPi);
    return {r * std::cos(phi), r * std::sin(phi), z};
}

float EnvironmentLight::pdf(Vec3f d) const {
    if (is_image) {
        const float st = safe_sqrt(1 - d.z * d.z);
        return st > 1e-7f ? m_cells.pmf(texel_of(d)) * float(m_width) * float(m_height) / (2 * kPi * kPi * st) : 0.0f;
    }
    if (!is_sky) return 1.0f / (4.0f * kPi);
    if (d.z <= 0) return 0.0f;
    const int iz = std::min(kZ - 1, static_cast<int>(d.z * kZ));
    float phi = std::atan2(d.y, d.x);
    if (phi < 0) phi += 2 * kPi;
    const int ip = std::min(kPhi - 1, static_cast<int>(phi / (2 * kPi) * kPhi));
    return m_cells.pmf(static_cast<uint32_t>(iz * kPhi + ip)) * (kPhi * kZ) / (2 * kPi);
}

double EnvironmentLight::horizontal_illuminance_lux() const {
    // E_v = 683 lm/W x integral of E_h(lambda) ybar, E_h = pi L (constant) or D_h (sky).
    const DenseSpectrum& s = is_sky ? sky.diffuse_horizontal() : radiance;
    const auto& obs = spectral::Observer::cie1931();
    double y = 0;
    for (int l = spectral::Observer::kFirstNm; l <= spectral::Observer::kLastNm; ++l)
        y += s(float(l)) * obs.table()[l - spectral::Observer::kFirstNm][1];
    return spectral::kMaxLuminousEfficacy * (is_sky ? 1.0 : kPiD) * y;
}

const char* BeamLight::prepare() {
    const Vec3f n = cross(u, v);
    const float area = length(n);
    if (!(area > 0) || !std::isfinite(area)) return "the rectangle's edges u and v must span an area";
    if (!(length(direction) > 0)) return "direction must not be zero";
    direction = normalize(direction);
    normal = n / area;
    cross_section = area * std::fabs(dot(normal, direction));
    if (!(cross_section > 1e-6f * area)) return "the beam's direction lies in the plane of its rectangle";
    return "";
}

bool BeamLight::reaches(Vec3f p, float* dist) const {
    // p - t direction = corner + a u + b v, t > 0: t from the plane, then (a, b) in [0,1]^2.
    const float dn = dot(direction, normal);
    const float t = dot(p - corner, normal) / dn;
    if (!(t > 0)) return false;
    const Vec3f q = p - direction * t - corner;
    // Coordinates of q in the (u, v) basis (Gram matrix, u and v need not be orthogonal).
    const float uu = dot(u, u), uv = dot(u, v), vv = dot(v, v), qu = dot(q, u), qv = dot(q, v);
    const float det = uu * vv - uv * uv;
    const float a = (qu * vv - qv * uv) / det, b = (qv * uu - qu * uv) / det;
    if (!(a >= 0 && a <= 1 && b >= 0 && b <= 1)) return false;
    *dist = t;
    return true;
}

namespace {
double luminance_of_spectrum(const DenseSpectrum& s) {
    const auto& obs = spectral::Observer::cie1931();
    double y = 0;
    for (int l = spectral::Observer::kFirstNm; l <= spectral::Observer::kLastNm; ++l)
        y += s(float(l)) * obs.table()[l - spectral::Observer::kFirstNm][1];
    return spectral::kMaxLuminousEfficacy * y;
}
}  // namespace

double LocalLights::reference_luminance(const Bounds3f& bounds) const {
    double ref = 0;
    const double d = bounds.empty() ? 1.0 : std::max(0.5 * double(length(bounds.diagonal())), 1e-3);
    for (const auto& p : points) ref = std::max(ref, luminance_of_spectrum(p.intensity) / (d * d) / kPiD);
    for (const auto& b : beams) ref = std::max(ref, luminance_of_spectrum(b.irradiance) / kPiD);
    return ref;
}

const DenseSpectrum* LocalLights::dominant() const {
    const DenseSpectrum* best = nullptr;
    double best_power = 0;
    for (const auto& p : points) {
        const double w = luminance_of_spectrum(p.intensity) * p.power_per_intensity();
        if (!best || w > best_power) best = &p.intensity, best_power = w;
    }
    for (const auto& b : beams) {
        const double w = luminance_of_spectrum(b.irradiance) * b.cross_section;
        if (!best || w > best_power) best = &b.irradiance, best_power = w;
    }
    return best;
}

}  // namespace vitrail::scene
