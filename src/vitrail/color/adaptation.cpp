#include "vitrail/color/adaptation.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "vitrail/color/illuminants.h"
#include "vitrail/core/error.h"

namespace vitrail::color {

namespace {
Mat3d rows(std::array<double, 3> a, std::array<double, 3> b, std::array<double, 3> c) {
    Mat3d m;
    m[0] = a;
    m[1] = b;
    m[2] = c;
    return m;
}
std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}
// "X,Y,Z": three finite numbers and nothing else (spaces allowed around them).
std::optional<Vec3d> parse_xyz_triple(const std::string& s) {
    Vec3d v{};
    const char* p = s.c_str();
    for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        v[i] = std::strtod(p, &end);
        if (end == p || !std::isfinite(v[i])) return std::nullopt;
        p = end;
        while (*p == ' ') ++p;
        if (i < 2) {
            if (*p != ',') return std::nullopt;
            ++p;
        }
    }
    if (*p != '\0') return std::nullopt;
    return v;
}

// The whites of the CIE fluorescent illuminants F1-F12, (x, y) to five decimals for the 1931
// and the 1964 observers (CIE 15:2004, the colorimetric tables of the F illuminants; the same
// values as Wikipedia's "Standard illuminant" white-point table). Only their whites are known
// to vitrail, not their spectra (docs/color.md §2).
std::optional<Vec3d> fluorescent_white(const std::string& upper, spectral::Observer::Kind observer) {
    static const double xy[12][4] = {
        {0.31310, 0.33727, 0.31811, 0.33559}, {0.37208, 0.37529, 0.37925, 0.36733},
        {0.40910, 0.39430, 0.41761, 0.38324}, {0.44018, 0.40329, 0.44920, 0.39074},
        {0.31379, 0.34531, 0.31975, 0.34246}, {0.37790, 0.38835, 0.38660, 0.37847},
        {0.31292, 0.32933, 0.31569, 0.32960}, {0.34588, 0.35875, 0.34902, 0.35939},
        {0.37417, 0.37281, 0.37829, 0.37045}, {0.34609, 0.35986, 0.35090, 0.35444},
        {0.38052, 0.37713, 0.38541, 0.37123}, {0.43695, 0.40441, 0.44256, 0.39717}};
    if (upper.size() < 2 || upper.size() > 3 || upper[0] != 'F' || upper[1] == '0') return std::nullopt;
    for (size_t i = 1; i < upper.size(); ++i)
        if (!std::isdigit(static_cast<unsigned char>(upper[i]))) return std::nullopt;
    const int n = std::atoi(upper.c_str() + 1);
    if (n < 1 || n > 12) return std::nullopt;
    const int o = observer == spectral::Observer::Kind::Cie1964_10deg ? 2 : 0;
    const double x = xy[n - 1][o], y = xy[n - 1][o + 1];
    return Vec3d{x / y, 1.0, (1.0 - x - y) / y};
}

}  // namespace

Adaptation parse_adaptation(const std::string& name) {
    const std::string n = lower(name);
    if (n == "none") return Adaptation::None;
    if (n == "bradford") return Adaptation::Bradford;
    if (n == "cat02") return Adaptation::Cat02;
    if (n == "vonkries" || n == "von-kries" || n == "von_kries") return Adaptation::VonKries;
    if (n == "xyz-scaling") return Adaptation::XyzScaling;
    input_error("unknown chromatic adaptation '{}' (expected bradford, cat02, vonkries, xyz-scaling or none)", name);
}

const Mat3d& cone_matrix(Adaptation a) {
    static const Mat3d bradford = rows({0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296});
    static const Mat3d cat02 = rows({0.7328, 0.4296, -0.1624}, {-0.7036, 1.6975, 0.0061}, {0.0030, 0.0136, 0.9834});
    static const Mat3d hpe = rows({0.4002, 0.7076, -0.0808}, {-0.2263, 1.1653, 0.0457}, {0.0, 0.0, 0.9182});
    static const Mat3d id = Mat3d::identity();
    switch (a) {
        case Adaptation::Bradford: return bradford;
        case Adaptation::Cat02: return cat02;
        case Adaptation::VonKries: return hpe;
        case Adaptation::XyzScaling:
        case Adaptation::None: break;
    }
    return id;
}

Mat3d adaptation_matrix(Adaptation a, const Vec3d& src, const Vec3d& dst) {
    if (a == Adaptation::None) return Mat3d::identity();
    const Mat3d& m = cone_matrix(a);
    const Vec3d s = m * src, d = m * dst;
    return m.inverse() * Mat3d::diag({d[0] / s[0], d[1] / s[1], d[2] / s[2]}) * m;
}

std::optional<Vec3d> white_balance_source(const std::string& setting, const spectral::PiecewiseLinearSpectrum* scene,
                                          spectral::Observer::Kind observer) {
    const spectral::Observer& obs = spectral::Observer::get(observer);
    const std::string n = lower(setting);
    if (n == "none") return std::nullopt;
    if (n == "auto") {
        if (!scene) input_error("white balance 'auto' needs the scene's dominant illuminant, and there is none");
        return white_xyz(*scene, obs);
    }
    if (const auto xyz = parse_xyz_triple(setting)) {
        if (!((*xyz)[1] > 0) || (*xyz)[0] < 0 || (*xyz)[2] < 0)
            input_error("white balance '{}': a white X,Y,Z needs Y > 0 and X, Z >= 0", setting);
        return Vec3d{(*xyz)[0] / (*xyz)[1], 1.0, (*xyz)[2] / (*xyz)[1]};
    }
    std::string upper = setting;
    std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char c) { return std::toupper(c); });
    if (const auto f = fluorescent_white(upper, observer)) return f;
    try {
        return white_xyz(illuminant_by_name(setting), obs);
    } catch (const InputError& e) {
        input_error("white balance: {} (or auto, none)", e.what());
    }
}

}  // namespace vitrail::color
