// Tregenza / Reinhart MF:m sky patches (analysis/sky_patches.h).
#include "vitrail/analysis/sky_patches.h"

#include <algorithm>
#include <cmath>

#include "vitrail/core/error.h"

namespace vitrail::analysis {

namespace {
constexpr int kTregenza[7] = {30, 30, 24, 24, 18, 12, 6};
constexpr double kBandDeg = 12.0, kCapDeg = 84.0;
}  // namespace

SkyPatches::SkyPatches(int m) : m_m(m) {
    if (m < 1 || m > 16) input_error("sky patch subdivision {} is outside 1-16", m);
    const double deg = kPiD / 180.0;
    int first = 0;
    for (int b = 0; b < 7 * m; ++b) {
        Band band{b * kBandDeg / m * deg, (b + 1) * kBandDeg / m * deg, kTregenza[b / m] * m};
        m_bands.push_back(band);
        m_first.push_back(first);
        first += band.count;
    }
    m_first.push_back(first);  // the cap
}

uint32_t SkyPatches::index(Vec3f d) const {
    const double alt = std::asin(std::clamp(static_cast<double>(d.z), -1.0, 1.0));
    const double band_w = kBandDeg / m_m * kPiD / 180.0;
    const int b = static_cast<int>(alt / band_w);
    if (b >= static_cast<int>(m_bands.size())) return static_cast<uint32_t>(m_first.back());
    double az = std::atan2(static_cast<double>(d.x), static_cast<double>(d.y));
    if (az < 0) az += 2 * kPiD;
    const int n = m_bands[std::max(b, 0)].count;
    const int k = std::min(n - 1, static_cast<int>(az / (2 * kPiD) * n));
    return static_cast<uint32_t>(m_first[std::max(b, 0)] + k);
}

double SkyPatches::solid_angle(uint32_t p) const {
    if (p == static_cast<uint32_t>(m_first.back())) return 2 * kPiD * (1.0 - std::sin(kCapDeg * kPiD / 180.0));
    const size_t b =
        static_cast<size_t>(std::upper_bound(m_first.begin(), m_first.end() - 1, int(p)) - m_first.begin()) - 1;
    const Band& band = m_bands[b];
    return 2 * kPiD * (std::sin(band.alt_hi) - std::sin(band.alt_lo)) / band.count;
}

std::vector<Vec3f> SkyPatches::points(uint32_t p, int n) const {
    double z_lo, z_hi, az_lo, az_hi;
    if (p == static_cast<uint32_t>(m_first.back())) {
        z_lo = std::sin(kCapDeg * kPiD / 180.0), z_hi = 1.0, az_lo = 0, az_hi = 2 * kPiD;
    } else {
        const size_t b =
            static_cast<size_t>(std::upper_bound(m_first.begin(), m_first.end() - 1, int(p)) - m_first.begin()) - 1;
        const Band& band = m_bands[b];
        const int k = static_cast<int>(p) - m_first[b];
        z_lo = std::sin(band.alt_lo), z_hi = std::sin(band.alt_hi);
        az_lo = 2 * kPiD * k / band.count, az_hi = 2 * kPiD * (k + 1) / band.count;
    }
    std::vector<Vec3f> out;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            // Midpoints in (z, azimuth): equal solid angle each.
            const double z = z_lo + (i + 0.5) / n * (z_hi - z_lo), az = az_lo + (j + 0.5) / n * (az_hi - az_lo);
            const double r = std::sqrt(std::max(0.0, 1 - z * z));
            out.push_back(
                {static_cast<float>(r * std::sin(az)), static_cast<float>(r * std::cos(az)), static_cast<float>(z)});
        }
    return out;
}

}  // namespace vitrail::analysis
