#include "vitrail/scene/material_loader.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>

#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/scene/materials/registry.h"
#include "vitrail/scene/spectrum_spec.h"

namespace vitrail::scene {
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

// {"texture": "stone.png" | "stone.exr", "scale": 1, "filter": .., "wrap": .. | [u, v]}
std::shared_ptr<const SpectralTexture> parse_reflectance_texture(JsonObject& t, const std::string& base_dir) {
    const std::string file = t.string("texture");
    const std::string path = resolve_path(file, base_dir);
    const float scale = static_cast<float>(t.number_in("scale", 1.0, 0.0, 1e6));
    const TextureFilter filter = parse_filter(t, TextureFilter::kBilinear);
    const auto [wrap, wrap_v] = parse_wrap_uv(t, TextureWrap::kRepeat);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) t.fail("texture", fmt::format("texture file '{}' not found", path));
    std::shared_ptr<SpectralTexture> tex;
    try {
        if (has_extension(file, {".exr", ".mhdri"})) {
            tex = std::make_shared<SpectralTexture>(load_spectral_texture(path, scale, filter, wrap));
            if (tex->max_value() > 1.0f)
                t.fail("texture", fmt::format("a reflectance texture must stay within [0, 1] (max {:g} after scale)",
                                              tex->max_value()));
        } else if (has_extension(file, {".png", ".jpg", ".jpeg"})) {
            // "channel": one channel as a grey weight (data); else RGB upsampled, its 8-bit values
            // sRGB-encoded (default) or, "encoding": "linear", linear already.
            const std::string channel = t.string("channel", "rgb");
            static const char* kChannels[] = {"r", "g", "b", "a"};
            const auto c = std::find(std::begin(kChannels), std::end(kChannels), channel);
            if (c != std::end(kChannels)) {
                tex = std::make_shared<SpectralTexture>(
                    load_channel_texture(path, static_cast<int>(c - std::begin(kChannels)), scale, filter, wrap));
            } else if (channel == "rgb") {
                const std::string enc = t.string("encoding", "srgb");
                if (enc != "srgb" && enc != "linear")
                    t.fail("encoding", fmt::format("unknown encoding '{}' (srgb, linear)", enc));
                tex = std::make_shared<SpectralTexture>(load_rgb_texture(path, scale, filter, wrap, enc == "srgb"));
            } else {
                t.fail("channel", fmt::format("unknown channel '{}' (rgb, r, g, b, a)", channel));
            }
        } else {
            t.fail("texture", "expected a .png or .jpg (sRGB) or an .exr or .mhdri (spectral) texture");
        }
    } catch (const InputError& e) {
        if (std::string(e.what()).find(t.file()) == 0) throw;
        t.fail("texture", e.what());
    }
    tex->set_wrap(wrap, wrap_v);
    t.finish();
    return tex;
}
}  // namespace

std::string resolve_path(const std::string& file, const std::string& base_dir) {
    fs::path p(file);
    if (p.is_relative()) p = fs::path(base_dir) / p;
    return p.string();
}

bool has_extension(const std::string& file, std::initializer_list<const char*> exts) {
    const std::string e = lower(fs::path(file).extension().string());
    for (const char* x : exts)
        if (e == x) return true;
    return false;
}

// "material": a library name (metal/Au, gold, glass/BK7, ...) or a .csv / .yml file.
const optics::ComplexIor& parse_optical_constants(JsonObject& m, const std::string& key, const std::string& base_dir) {
    const std::string text = m.string(key);
    if (has_extension(text, {".csv", ".yml", ".yaml"})) {
        const std::string path = resolve_path(text, base_dir);
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) m.fail(key, fmt::format("optical constants file '{}' not found", path));
        try {
            return optics::named_material(path);
        } catch (const InputError& e) {
            m.fail(key, e.what());
        }
    }
    try {
        return optics::named_material(text);
    } catch (const InputError&) {
        std::vector<std::string> names;
        std::string known;
        for (const auto& e : optics::material_library()) {
            names.emplace_back(e.name);
            known += (known.empty() ? "" : ", ") + std::string(e.name);
            std::string aliases = e.aliases, a;
            for (size_t start = 0; start <= aliases.size();) {
                const size_t comma = std::min(aliases.find(',', start), aliases.size());
                a = aliases.substr(start, comma - start);
                if (!a.empty()) names.push_back(a);
                start = comma + 1;
            }
        }
        std::vector<std::string> lowered;
        for (const auto& n : names) lowered.push_back(lower(n));
        const std::string near = nearest_word(lower(text), lowered);
        std::string hint;
        if (!near.empty())
            for (size_t i = 0; i < names.size(); ++i)
                if (lowered[i] == near) hint = " (did you mean '" + names[i] + "'?)";
        m.fail(key, fmt::format("unknown material '{}'{}; known: {}; or give a path to a .csv or .yml file", text, hint,
                                known));
    }
}

// A real function of wavelength for eta, k or ior: a number or a CSV file "wavelength_nm,value".
optics::IorSpectrum parse_real_spectrum(JsonObject& m, const std::string& key, const std::string& base_dir,
                                        bool positive) {
    const Json& j = m.required(key);
    const char* need = positive ? "must be > 0" : "must be >= 0";
    if (j.is_number()) {
        const double v = j.get<double>();
        if (!std::isfinite(v) || (positive ? v <= 0 : v < 0)) m.fail(key, fmt::format("{} {}", key, need));
        return optics::IorSpectrum(static_cast<float>(v));
    }
    if (j.is_string()) {
        const std::string path = resolve_path(j.get<std::string>(), base_dir);
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) m.fail(key, fmt::format("spectrum file '{}' not found", path));
        const spectral::PiecewiseLinearSpectrum s = spectral::read_spectrum_csv(path, 1, true);
        for (size_t i = 0; i < s.values().size(); ++i) {
            const float v = s.values()[i];
            if (!std::isfinite(v) || (positive ? v <= 0 : v < 0))
                m.fail(key, fmt::format("{} at {} nm in '{}': {} {}", key, s.lambdas()[i], path, v, need));
        }
        return optics::IorSpectrum(spectral::DenseSpectrum(s), s.min_nm(), s.max_nm(), path);
    }
    m.fail(key, "expected a number or a CSV file \"wavelength_nm,value\"");
}

float parse_roughness(JsonObject& m) { return static_cast<float>(m.number_in("roughness", 0.0, 0.0, 1.0)); }
TextureFilter parse_filter(JsonObject& o, TextureFilter fallback) {
    const std::string f = o.string("filter", fallback == TextureFilter::kNearest ? "nearest" : "bilinear");
    if (f == "nearest") return TextureFilter::kNearest;
    if (f == "bilinear") return TextureFilter::kBilinear;
    o.fail("filter", fmt::format("unknown filter '{}' (nearest, bilinear)", f));
}
namespace {
TextureWrap wrap_named(JsonObject& o, const std::string& w) {
    if (w == "repeat") return TextureWrap::kRepeat;
    if (w == "clamp") return TextureWrap::kClamp;
    if (w == "mirror") return TextureWrap::kMirror;
    o.fail("wrap", fmt::format("unknown wrap '{}' (repeat, clamp, mirror)", w));
}
}  // namespace
TextureWrap parse_wrap(JsonObject& o, TextureWrap fallback) {
    return wrap_named(o, o.string("wrap", fallback == TextureWrap::kRepeat ? "repeat" : "clamp"));
}
std::pair<TextureWrap, TextureWrap> parse_wrap_uv(JsonObject& o, TextureWrap fallback) {
    const Json* w = o.find("wrap");
    if (!w || !w->is_array()) {
        const TextureWrap both = parse_wrap(o, fallback);
        return {both, both};
    }
    if (w->size() != 2 || !(*w)[0].is_string() || !(*w)[1].is_string())
        o.fail("wrap", "expected a wrap name or [u, v], two of repeat, clamp, mirror");
    return {wrap_named(o, (*w)[0].get<std::string>()), wrap_named(o, (*w)[1].get<std::string>())};
}
Reflectance parse_reflectance(JsonObject& m, const std::string& key, const std::string& base_dir, float fallback) {
    Reflectance r;
    r.spectrum = DenseSpectrum(fallback);
    if (const Json* j = m.find(key); j && j->is_object() && j->contains("texture")) {
        JsonObject t = m.object(key);
        r.texture = parse_reflectance_texture(t, base_dir);
    } else if (j) {
        r.spectrum = parse_spectrum(m, key, SpectrumUsage::Reflectance, base_dir);
    }
    return r;
}

Material parse_material(JsonObject& m, const std::string& name, const std::string& base_dir) {
    Material mat;
    mat.name = name;
    const std::string type = m.string("type", "diffuse");
    const materials::Type* t = materials::find_type(type);
    if (!t) {
        std::vector<std::string> names;
        std::string known;
        for (const materials::Type& k : materials::types()) {
            names.emplace_back(k.name);
            known += (known.empty() ? "" : ", ") + names.back();
        }
        const std::string near = nearest_word(type, names);
        m.fail("type", fmt::format("unknown material type '{}'{} ({})", type,
                                   near.empty() ? "" : " (did you mean '" + near + "'?)", known));
    }
    mat.model = t->parse(m, materials::ParseContext{name, base_dir});
    if (!mat.model || std::string(mat.model->type_name()) != t->name)
        throw std::logic_error(fmt::format("material type '{}' parsed into a model named '{}'", t->name,
                                           mat.model ? mat.model->type_name() : "(null)"));
    if (m.has("emission")) {
        mat.emission = parse_spectrum(m, "emission", SpectrumUsage::Emission, base_dir);
        mat.emissive = mat.emission.max_value() > 0;
    }
    mat.two_sided_emission = m.boolean("two_sided", false);
    const std::string vis = m.string("visibility", "all");
    if (vis == "camera_only")
        mat.visibility = geometry::Visibility::CameraOnly;
    else if (vis == "hidden_from_camera")
        mat.visibility = geometry::Visibility::HiddenFromCamera;
    else if (vis != "all")
        m.fail("visibility", fmt::format("'{}': expected all, camera_only or hidden_from_camera", vis));
    m.finish();
    return mat;
}

}  // namespace vitrail::scene
