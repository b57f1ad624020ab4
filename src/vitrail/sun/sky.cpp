// CIE standard clear sky (CIE S 011/E:2003, type 12) carrying the SPCTRAL2 diffuse spectrum.
#include "vitrail/sun/sky.h"

#include <array>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "vitrail/core/error.h"

namespace vitrail::sun {

SkyModel::SkyModel(Vec3f sun_dir_enu, const spectral::PiecewiseLinearSpectrum& diffuse_horizontal,
                   const CieSkyParameters& p)
    : m_sun(normalize(sun_dir_enu)), m_p(p) {
    m_indicatrix_offset = std::exp(m_p.d * kPiD / 2.0);
    // Dense 1 nm copy (zero outside the source's range) for cheap lookups in the hot path.
    const float lo = diffuse_horizontal.min_nm(), hi = diffuse_horizontal.max_nm();
    m_diffuse = spectral::DenseSpectrum::from_function(
        [&](float l) { return (l < lo || l > hi) ? 0.0f : diffuse_horizontal(l); });
    if (m_sun.z <= 0.0f || m_diffuse.max_value() <= 0.0f) return;

    // Int g cos dw over the upper hemisphere, midpoint rule in (mu = cos theta, phi) with
    // dw = dmu dphi. g is symmetric about the sun's vertical plane, so integrate phi over
    // [0, pi] relative to the sun's azimuth and double it. 128 x 128 cells: the integrand is
    // smooth apart from the cusp of exp(d chi) at the sun; tests/sun check this against an
    // independent quadrature.
    constexpr int kMu = 128, kPhi = 128;
    const double sun_az = std::atan2(static_cast<double>(m_sun.x), static_cast<double>(m_sun.y));
    double sum = 0.0;
    for (int i = 0; i < kMu; ++i) {
        const double mu = (i + 0.5) / kMu;
        const double s = std::sqrt(1.0 - mu * mu);
        for (int j = 0; j < kPhi; ++j) {
            const double phi = sun_az + (j + 0.5) / kPhi * kPiD;
            const Vec3f d(static_cast<float>(s * std::sin(phi)), static_cast<float>(s * std::cos(phi)),
                          static_cast<float>(mu));
            sum += shape(d) * mu;
        }
    }
    m_norm = 2.0 * sum * (1.0 / kMu) * (kPiD / kPhi);
    m_inv_norm = 1.0 / m_norm;
    m_active = true;
}

double SkyModel::shape(Vec3f dir_enu) const {
    if (m_p.moon_spencer) return (1.0 + 2.0 * std::max(static_cast<double>(dir_enu.z), 0.0)) / 3.0;
    const double cos_z = std::max(static_cast<double>(dir_enu.z), 1e-6);
    const double cos_chi = std::clamp(static_cast<double>(dot(dir_enu, m_sun)), -1.0, 1.0);
    const double chi = std::acos(cos_chi);
    const double gradation = 1.0 + m_p.a * std::exp(m_p.b / cos_z);
    const double indicatrix = 1.0 + m_p.c * (std::exp(m_p.d * chi) - m_indicatrix_offset) + m_p.e * cos_chi * cos_chi;
    return gradation * indicatrix;
}

CieSkyParameters cie_general_sky(int type) {
    // CIE S 011/E:2003 (ISO 15469:2004), table 1: six gradation groups (a, b) and six
    // indicatrix groups (c, d, e); type = gradation group . indicatrix group.
    struct Row {
        double a, b, c, d, e;
    };
    static constexpr std::array<Row, 15> kTypes{{
        {4.0, -0.70, 0, -1.0, 0.00},    // 1  I.1   overcast, steep gradation, azimuthal uniformity
        {4.0, -0.70, 2, -1.5, 0.15},    // 2  I.2   overcast, steep gradation, slight brightening to the sun
        {1.1, -0.80, 0, -1.0, 0.00},    // 3  II.1  overcast, moderate gradation, azimuthal uniformity
        {1.1, -0.80, 2, -1.5, 0.15},    // 4  II.2  overcast, moderate gradation, slight brightening
        {0.0, -1.00, 0, -1.0, 0.00},    // 5  III.1 sky of uniform luminance
        {0.0, -1.00, 2, -1.5, 0.15},    // 6  III.2 partly cloudy, no gradation, slight brightening
        {0.0, -1.00, 5, -2.5, 0.30},    // 7  III.3 partly cloudy, no gradation, brighter circumsolar
        {0.0, -1.00, 10, -3.0, 0.45},   // 8  III.4 partly cloudy, no gradation, distinct solar corona
        {-1.0, -0.55, 2, -1.5, 0.15},   // 9  IV.2  partly cloudy, obscured sun
        {-1.0, -0.55, 5, -2.5, 0.30},   // 10 IV.3  partly cloudy, brighter circumsolar region
        {-1.0, -0.55, 10, -3.0, 0.45},  // 11 IV.4  white-blue sky, distinct solar corona
        {-1.0, -0.32, 10, -3.0, 0.45},  // 12 V.4   CIE standard clear sky, low luminance turbidity
        {-1.0, -0.32, 16, -3.0, 0.30},  // 13 V.5   CIE standard clear sky, polluted atmosphere
        {-1.0, -0.15, 16, -3.0, 0.30},  // 14 VI.5  cloudless turbid sky, broad solar corona
        {-1.0, -0.15, 24, -2.8, 0.15},  // 15 VI.6  white-blue turbid sky, broad solar corona
    }};
    if (type < 1 || type > 15) input_error("CIE general sky type {} is outside 1-15", type);
    const Row& r = kTypes[static_cast<size_t>(type - 1)];
    CieSkyParameters p;
    p.a = r.a;
    p.b = r.b;
    p.c = r.c;
    p.d = r.d;
    p.e = r.e;
    return p;
}

CieSkyParameters SkySpec::parameters() const {
    switch (kind) {
        case Kind::Clear: return cie_general_sky(12);
        case Kind::Cie: return cie_general_sky(cie_type);
        case Kind::Overcast: break;
    }
    CieSkyParameters p;
    p.moon_spencer = true;
    return p;
}

std::string SkySpec::name() const {
    switch (kind) {
        case Kind::Clear: return "clear";
        case Kind::Overcast: return "overcast";
        case Kind::Cie: break;
    }
    return fmt::format("cie:{}", cie_type);
}

SkySpec parse_sky_kind(const std::string& text, const std::string& what) {
    SkySpec s;
    if (text == "clear") return s;
    if (text == "overcast") {
        s.kind = SkySpec::Kind::Overcast;
        return s;
    }
    if (text.rfind("cie:", 0) == 0 && text.size() > 4 && text.size() <= 6) {
        char* end = nullptr;
        const long n = std::strtol(text.c_str() + 4, &end, 10);
        if (end && *end == '\0' && n >= 1 && n <= 15) {
            s.kind = SkySpec::Kind::Cie;
            s.cie_type = static_cast<int>(n);
            return s;
        }
    }
    input_error("{}: unknown sky '{}' (clear, overcast, or cie:N with N from 1 to 15)", what, text);
}

double overcast_horizontal_illuminance_lux(double sun_elevation_deg) {
    if (!(sun_elevation_deg > 0)) return 0.0;
    return 300.0 + 21000.0 * std::sin(sun_elevation_deg * kPiD / 180.0);
}

}  // namespace vitrail::sun
