#include "vitrail/color/develop.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "vitrail/color/adaptation.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/core/error.h"

namespace vitrail::color {
namespace {

bool parse_ev(const std::string& s, double& v) {
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return !s.empty() && *end == '\0' && std::isfinite(v);
}

}  // namespace

void validate(const DevelopChoice& c) {
    double v;
    if (!c.exposure.empty() && c.exposure != "auto" && !parse_ev(c.exposure, v))
        input_error("--exposure: expected EV100 or auto, got '{}'", c.exposure);
    try {
        parse_tonemap(c.tonemap);
    } catch (const InputError& e) {
        input_error("--tonemap: {}", e.what());
    }
    try {
        RgbColorSpace::by_name_or_profile(c.colorspace);
    } catch (const InputError& e) {
        input_error("--colorspace: {}", e.what());
    }
    try {
        parse_adaptation(c.adaptation);
    } catch (const InputError& e) {
        input_error("--adaptation: {}", e.what());
    }
    if (c.white_balance != "auto" && c.white_balance != "none") {
        try {
            white_balance_source(c.white_balance);
        } catch (const InputError& e) {
            input_error("--white-balance: {}", e.what());
        }
    }
}

DevelopSettings develop_settings(const DevelopChoice& c, const spectral::PiecewiseLinearSpectrum* dominant,
                                 std::optional<double> scene_ev, spectral::Observer::Kind observer) {
    DevelopSettings d;
    d.colorspace = &RgbColorSpace::by_name_or_profile(c.colorspace);
    d.adaptation = parse_adaptation(c.adaptation);
    d.tonemap = parse_tonemap(c.tonemap);
    if (c.white_balance == "auto") {
        if (!dominant) input_error("--white-balance auto: the scene has no light to adapt to");
        d.white_balance_xyz = white_balance_source("auto", dominant, observer);
    } else {
        d.white_balance_xyz = white_balance_source(c.white_balance, nullptr, observer);
    }
    double ev = 0;
    if (!c.exposure.empty() && c.exposure != "auto" && parse_ev(c.exposure, ev)) d.exposure_ev100 = ev;
    else if (c.exposure.empty() && scene_ev) d.exposure_ev100 = *scene_ev;
    return d;
}

std::pair<double, double> falsecolor_auto_range(const ImageF& lum) {
    std::vector<float> v;
    for (float y : lum.data)
        if (y > 0) v.push_back(y);
    std::sort(v.begin(), v.end());
    double lo = v.empty() ? 1.0 : v[v.size() / 100];
    double hi = v.empty() ? 10.0 : v[v.size() - 1 - v.size() / 100];
    lo = std::pow(10.0, std::floor(std::log10(std::max(lo, 1e-6))));
    hi = std::pow(10.0, std::ceil(std::log10(std::max(hi, lo * 10))));
    return {lo, hi};
}

}  // namespace vitrail::color
