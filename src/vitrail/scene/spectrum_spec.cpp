#include "vitrail/scene/spectrum_spec.h"

#include <filesystem>

#include "vitrail/color/illuminants.h"
#include "vitrail/color/rgb_to_spectrum.h"
#include "vitrail/core/error.h"

namespace vitrail::scene {
namespace fs = std::filesystem;

static spectral::PiecewiseLinearSpectrum named_or_file(const JsonObject& o, const std::string& key,
                                                       const std::string& text, const std::string& base_dir) {
    const bool looks_like_file = text.find('.') != std::string::npos || text.find('/') != std::string::npos;
    if (looks_like_file) {
        fs::path p(text);
        if (p.is_relative()) p = fs::path(base_dir) / p;
        std::error_code ec;
        if (!fs::exists(p, ec)) o.fail(key, fmt::format("spectrum file '{}' not found", p.string()));
        return spectral::read_spectrum_csv(p.string());
    }
    try {
        return color::illuminant_by_name(text);
    } catch (const InputError& e) {
        o.fail(key, e.what());
    }
}

static spectral::DenseSpectrum parse_value(JsonObject& o, const std::string& key, const Json& j, SpectrumUsage usage,
                                           const std::string& base_dir) {
    if (j.is_number()) {
        const double v = j.get<double>();
        if (!std::isfinite(v) || v < 0) o.fail(key, "a spectrum value must be finite and >= 0");
        if (usage == SpectrumUsage::Reflectance && v > 1) o.fail(key, "a reflectance must be in [0, 1]");
        return spectral::DenseSpectrum(static_cast<float>(v));
    }
    if (j.is_array()) {
        if (j.size() != 3) o.fail(key, "an RGB triple needs 3 numbers");
        float rgb[3];
        for (int i = 0; i < 3; ++i) {
            if (!j[i].is_number()) o.fail(key, "an RGB triple needs 3 numbers");
            rgb[i] = j[i].get<float>();
            if (!std::isfinite(rgb[i]) || rgb[i] < 0) o.fail(key, "RGB values must be finite and >= 0");
            if (usage == SpectrumUsage::Reflectance && rgb[i] > 1)
                o.fail(key, "reflectance RGB values must be in [0, 1]");
        }
        if (usage == SpectrumUsage::Reflectance) return color::rgb_reflectance(rgb[0], rgb[1], rgb[2]);
        return color::rgb_illuminant(rgb[0], rgb[1], rgb[2]);
    }
    if (j.is_string()) {
        auto s = named_or_file(o, key, j.get<std::string>(), base_dir);
        if (usage == SpectrumUsage::Reflectance)
            for (float v : s.values())
                if (v > 1.0f) o.fail(key, "a reflectance spectrum must stay within [0, 1]");
        return spectral::DenseSpectrum(s);
    }
    if (j.is_object()) {
        JsonObject sub(j, o.file(), o.pointer() + "/" + key);
        const Json& inner = sub.required("spectrum");
        if (inner.is_object()) sub.fail("spectrum", "expected a number, an RGB triple, a name or a file");
        spectral::DenseSpectrum d = parse_value(sub, "spectrum", inner, usage, base_dir);
        const double scale = sub.number("scale", 1.0);
        if (scale < 0) sub.fail("scale", "must be >= 0");
        d *= static_cast<float>(scale);
        const bool want_lum = sub.has("luminance_cd_m2"), want_lux = sub.has("illuminance_lux");
        if (want_lum && usage != SpectrumUsage::Emission)
            sub.fail("luminance_cd_m2", "only for emission spectra (use illuminance_lux for a sun)");
        if (want_lux && usage != SpectrumUsage::Irradiance)
            sub.fail("illuminance_lux", "only for irradiance spectra (use luminance_cd_m2 for emitters)");
        if (want_lum || want_lux) {
            const std::string k = want_lum ? "luminance_cd_m2" : "illuminance_lux";
            const double target = sub.number(k);
            if (target < 0) sub.fail(k, "must be >= 0");
            // 683 lm/W x integral of S ybar over 360-830 nm at 1 nm (CIE 015).
            std::vector<float> l, v;
            for (int nm = 360; nm <= 830; ++nm) {
                l.push_back(static_cast<float>(nm));
                v.push_back(d(static_cast<float>(nm)));
            }
            const double lum = color::luminous_integral(spectral::PiecewiseLinearSpectrum(l, v));
            if (!(lum > 0)) sub.fail("spectrum", "has no visible power to scale");
            d *= static_cast<float>(target / lum);
        }
        sub.finish();
        return d;
    }
    o.fail(key, "expected a number, an RGB triple, a name, a file or an object {\"spectrum\": ...}");
}

spectral::DenseSpectrum parse_spectrum(JsonObject& parent, const std::string& key, SpectrumUsage usage,
                                       const std::string& base_dir) {
    const Json& j = parent.required(key);
    return parse_value(parent, key, j, usage, base_dir);
}

}  // namespace vitrail::scene
