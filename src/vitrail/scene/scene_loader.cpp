#include "vitrail/scene/scene_loader.h"

#include <stb/stb_image.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "vitrail/color/rgb_to_spectrum.h"
#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/log.h"
#include "vitrail/color/adaptation.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/color/tonemap.h"
#include "vitrail/io/image_io.h"
#include "vitrail/scene/normal_map.h"
#include "vitrail/io/mesh_import.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/nave.h"
#include "vitrail/scene/spectrum_spec.h"
#include "vitrail/sun/spctral2.h"

namespace vitrail::scene {
namespace fs = std::filesystem;

namespace {

// Column-major-free 3x4 affine transform (row i: m[i][0..2] linear, m[i][3] translation).
struct Affine {
    float m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
    Vec3f point(Vec3f p) const {
        return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
                m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
                m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
    }
    Vec3f linear(Vec3f p) const {
        return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z, m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z,
                m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z};
    }
    // Normals transform by the inverse transpose: the cofactor matrix (same direction).
    Vec3f normal(Vec3f n) const {
        const Vec3f c0{m[0][0], m[1][0], m[2][0]}, c1{m[0][1], m[1][1], m[2][1]}, c2{m[0][2], m[1][2], m[2][2]};
        const Vec3f r0 = cross(c1, c2), r1 = cross(c2, c0), r2 = cross(c0, c1);
        return r0 * n.x + r1 * n.y + r2 * n.z;
    }
    float det() const {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    }
    Affine then(const Affine& b) const {  // b * this
        Affine r;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 4; ++j) {
                r.m[i][j] = b.m[i][0] * m[0][j] + b.m[i][1] * m[1][j] + b.m[i][2] * m[2][j] + (j == 3 ? b.m[i][3] : 0);
            }
        return r;
    }
};

Affine y_up_to_z_up() {
    Affine a;  // (x, y, z) -> (x, -z, y)
    a.m[0][0] = 1;
    a.m[0][1] = 0;
    a.m[0][2] = 0;
    a.m[1][0] = 0;
    a.m[1][1] = 0;
    a.m[1][2] = -1;
    a.m[2][0] = 0;
    a.m[2][1] = 1;
    a.m[2][2] = 0;
    return a;
}

Affine rotation(int axis, float deg) {
    const float r = degrees_to_radians(deg), c = std::cos(r), s = std::sin(r);
    Affine a;
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    a.m[i][i] = c;
    a.m[i][j] = -s;
    a.m[j][i] = s;
    a.m[j][j] = c;
    return a;
}

bool looks_like_glass(const io::ImportedMaterial& m) {
    std::string n = m.name;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const char* word : {"glass", "glas", "verre", "vitr", "staklo", "window", "pane"})
        if (n.find(word) != std::string::npos) return true;
    return m.opacity < 0.5f;
}

Material default_material(const io::ImportedMaterial* im, const std::string& name) {
    Material mat;
    mat.name = name;
    if (im && looks_like_glass(*im)) {
        const float* tf = im->transmission_rgb;
        const bool coloured = tf[0] + tf[1] + tf[2] > 0.3f && !(tf[0] == tf[1] && tf[1] == tf[2]);
        mat.model = make_thin_glass(
            coloured ? color::rgb_reflectance(std::min(tf[0], 0.92f), std::min(tf[1], 0.92f), std::min(tf[2], 0.92f))
                     : DenseSpectrum(0.85f),
            DenseSpectrum(0.08f));
        return mat;
    }
    DenseSpectrum reflectance(0.5f);
    if (im && im->has_diffuse) {
        float c[3];
        for (int i = 0; i < 3; ++i) c[i] = std::clamp(im->diffuse_rgb[i], 0.0f, 0.9f);
        reflectance = color::rgb_reflectance(c[0], c[1], c[2]);
    }
    mat.model = make_diffuse(reflectance);
    return mat;
}

// A mirror-ball sphere map (Virtuelium's Spherical environment, docs/scene-format.md "Lights")
// resampled to a lat-long image of 2H x H texels: the texel of direction d is u = d_x/(2m) + 1/2,
// v = d_y/(2m) + 1/2, m = |d + (0, 0, 1)|, v counted in rows from the top, bilinear between the
// sphere map's texel centres (the direction -z, m = 0, is the rim: its texel at u = 1, v = 1/2).
std::vector<float> sphere_map_to_latlong(const std::vector<float>& rgb, int w, int h, int out_w, int out_h) {
    std::vector<float> out(size_t(out_w) * out_h * 3);
    auto texel = [&](int x, int y, int k) {
        x = std::clamp(x, 0, w - 1);
        y = std::clamp(y, 0, h - 1);
        return rgb[(size_t(y) * w + x) * 3 + k];
    };
    for (int j = 0; j < out_h; ++j)
        for (int i = 0; i < out_w; ++i) {
            // The lat-long convention of EnvironmentLight::set_image (docs/scene-format.md).
            const double phi = 2 * kPiD * (0.5 - (i + 0.5) / out_w), theta = kPiD * (j + 0.5) / out_h;
            const double dx = std::sin(theta) * std::cos(phi), dy = std::sin(theta) * std::sin(phi), dz = std::cos(theta);
            const double m = std::sqrt(dx * dx + dy * dy + (dz + 1) * (dz + 1));
            const double su = m > 1e-12 ? dx / (2 * m) + 0.5 : 1.0, sv = m > 1e-12 ? dy / (2 * m) + 0.5 : 0.5;
            const double fx = su * w - 0.5, fy = sv * h - 0.5;
            const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
            const double tx = fx - x0, ty = fy - y0;
            for (int k = 0; k < 3; ++k)
                out[(size_t(j) * out_w + i) * 3 + k] = static_cast<float>(
                    (1 - ty) * ((1 - tx) * texel(x0, y0, k) + tx * texel(x0 + 1, y0, k)) +
                    ty * ((1 - tx) * texel(x0, y0 + 1, k) + tx * texel(x0 + 1, y0 + 1, k)));
        }
    return out;
}

// The "image" of an environment light as linear sRGB: an EXR's R, G, B channels, or an 8-bit
// PNG decoded from the sRGB curve (read as linear with "encoding": "linear", as Virtuelium reads
// its textures); a lat-long image, or with "mapping": "sphere_map" a mirror-ball one
// (docs/scene-format.md, "lights").
void load_environment_image(EnvironmentLight& env, const std::string& path, float scale, bool sphere_map,
                            bool linear_png) {
    check_regular_input(path, "environment image");
    ImageF im;
    std::vector<float> rgb;
    if (has_extension(path, {".exr"})) {
        std::vector<std::string> names;
        im = io::read_exr(path, &names);
        int ch[3] = {-1, -1, -1};
        for (size_t c = 0; c < names.size(); ++c)
            for (int k = 0; k < 3; ++k)
                if (names[c] == std::string(1, "RGB"[k])) ch[k] = static_cast<int>(c);
        if (names.size() == 1) ch[0] = ch[1] = ch[2] = 0;
        if (ch[0] < 0 || ch[1] < 0 || ch[2] < 0) input_error("{}: no R, G, B channels", path);
        rgb.resize(size_t(im.width) * im.height * 3);
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                for (int k = 0; k < 3; ++k) {
                    const float v = im.pixel(x, y)[ch[k]];
                    if (!std::isfinite(v) || v < 0) input_error("{}: pixel ({}, {}) is negative or not finite", path, x, y);
                    rgb[(size_t(y) * im.width + x) * 3 + k] = v;
                }
    } else if (has_extension(path, {".png"})) {
        im = io::read_png(path);
        if (im.channels < 3) input_error("{}: expected an RGB image", path);
        rgb.resize(size_t(im.width) * im.height * 3);
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                for (int k = 0; k < 3; ++k)
                    rgb[(size_t(y) * im.width + x) * 3 + k] =
                        linear_png ? im.pixel(x, y)[k] : static_cast<float>(color::srgb_decode(im.pixel(x, y)[k]));
    } else {
        input_error("{}: an environment image must be .exr (linear) or .png (sRGB)", path);
    }
    if (im.width < 1 || im.height < 1) input_error("{}: empty image", path);
    if (sphere_map) {
        const int h = std::max(im.height, 2);
        env.set_image(2 * h, h, sphere_map_to_latlong(rgb, im.width, im.height, 2 * h, h), scale);
        return;
    }
    env.set_image(im.width, im.height, rgb, scale);
}

class Loader {
public:
    Loader(const std::string& file, const std::string& base_dir, const MeshMap& mem, const LoadOptions& options)
        : m_file(file), m_base(base_dir), m_mem(mem), m_options(options) {}

    Scene load(const Json& json) {
        if (m_options.record) *m_options.record = LoadRecord{json, {}};
        JsonObject root(json, m_file, "");
        root.expect_keys({"vitrail", "camera", "render", "materials", "meshes", "lights", "sun", "sensors"});
        if (const Json* v = root.find("vitrail")) {
            if (!v->is_number_integer() || v->get<int>() != 1)
                root.fail("vitrail", "unsupported scene format version (this vitrail reads version 1)");
        }
        m_scene.source = m_file;
        read_camera(root.object("camera"));
        if (root.has("render")) read_render(root.object("render"));
        if (const Json* ms = root.find("materials")) read_materials_object(*ms, "/materials");
        const Json& meshes = root.required("meshes");
        if (!meshes.is_array() || meshes.empty()) root.fail("meshes", "expected a non-empty array of meshes");
        const Reload* reload = m_options.reload;
        if (reload && (!reload->record || !reload->attach_geometry))
            throw std::logic_error("scene loader: a reload needs a record and attach_geometry");
        if (reload && reload->record->mesh_files.size() != meshes.size())
            root.fail("meshes", fmt::format("{} entries, but the recorded load had {}; {}", meshes.size(),
                                            reload->record->mesh_files.size(), reload->stale_hint));
        for (size_t i = 0; i < meshes.size(); ++i)
            read_mesh(JsonObject(meshes[i], m_file, fmt::format("/meshes/{}", i)), i);
        if (reload) reload->attach_geometry(m_scene);
        if (const Json* lights = root.find("lights")) {
            if (!lights->is_array()) root.fail("lights", "expected an array");
            for (size_t i = 0; i < lights->size(); ++i)
                read_light(JsonObject((*lights)[i], m_file, fmt::format("/lights/{}", i)));
        }
        if (root.has("sun")) read_sun(root.object("sun"));
        if (const Json* sensors = root.find("sensors")) read_sensors(*sensors);
        root.finish();
        for (const auto& w : m_warnings) log::warning(w);
        if (!m_defaulted.empty()) {
            std::string names;
            for (const auto& n : m_defaulted) names += (names.empty() ? "" : ", ") + n;
            log::note(fmt::format("{}: default materials for mesh materials not in the scene: {}", m_file, names));
        }
        if (m_scene.suns.empty() && !m_scene.sun_input &&
            (!m_scene.environment.present || m_scene.environment.camera_only) &&
            m_scene.local_lights.empty() && !m_scene.settings.ambient_irradiance) {
            bool any_emitter = false;
            for (const auto& m : m_scene.materials)
                any_emitter |= m.emissive && m.visibility != geometry::Visibility::CameraOnly;
            if (!any_emitter) log::warning(fmt::format("{}: the scene has no light; the image will be black", m_file));
        }
        m_scene.finalize();
        return std::move(m_scene);
    }

private:
    void read_camera(JsonObject c) {
        Camera& cam = m_scene.camera;
        read_camera_kind(c, cam);
        cam.eye = c.vec3("eye");
        cam.look_at = c.vec3("look_at");
        cam.up = c.vec3("up", {0, 0, 1});
        if (cam.type == CameraType::Fisheye)
            cam.fov_deg = static_cast<float>(
                c.number_in("fov_deg", cam.fisheye_law == FisheyeLaw::Virtuelium ? 360.0 : 180.0, 1e-3, 360.0));
        else
            cam.fov_deg = static_cast<float>(c.number_in("fov_deg", 60.0, 1e-3, 179.0));
        cam.width = static_cast<int>(c.integer_in("width", 960, 1, 16384));
        cam.height = static_cast<int>(c.integer_in("height", 540, 1, 16384));
        if (const char* why = cam.prepare(); *why) c.fail("", why);
        c.finish();
    }

    // "type" (perspective, orthographic, fisheye, latlong), "view_height_m" (orthographic),
    // "pixel_sampling" (jitter, corner), "mirror": docs/scene-format.md, "camera".
    static void read_camera_kind(JsonObject& c, Camera& cam) {
        const std::string type = c.string("type", "perspective");
        if (!camera_type_from_string(type.c_str(), cam.type))
            c.fail("type", fmt::format("unknown camera type '{}' (perspective, orthographic, fisheye, latlong)", type));
        if (cam.type == CameraType::Orthographic)
            cam.view_height_m = static_cast<float>(c.number_in("view_height_m", 1.0, 1e-6, 1e7));
        const std::string ps = c.string("pixel_sampling", "jitter");
        if (ps == "corner")
            cam.pixel_sampling = PixelSampling::Corner;
        else if (ps != "jitter")
            c.fail("pixel_sampling", fmt::format("unknown pixel sampling '{}' (jitter, corner)", ps));
        cam.mirror = c.boolean("mirror", false);
        if (c.has("fisheye_law")) {
            if (cam.type != CameraType::Fisheye) c.fail("fisheye_law", "only a fisheye camera has a fisheye_law");
            const std::string law = c.string("fisheye_law");
            if (law == "virtuelium")
                cam.fisheye_law = FisheyeLaw::Virtuelium;
            else if (law != "equidistant")
                c.fail("fisheye_law", fmt::format("unknown fisheye law '{}' (equidistant, virtuelium)", law));
        }
    }

    void read_render(JsonObject r) {
        RenderSettings& s = m_scene.settings;
        s.spp = static_cast<int>(r.integer_in("spp", s.spp, 1, 1 << 20));
        const std::string integ = r.string("integrator", "path");
        if (!integrator_from_string(integ, s.integrator))
            r.fail("integrator", fmt::format("unknown integrator '{}' (direct, path, photon, sppm)", integ));
        s.max_depth = static_cast<int>(r.integer_in("max_depth", s.max_depth, 1, 1000));
        s.seed = static_cast<uint64_t>(r.integer_in("seed", 0, 0, INT64_MAX));
        if (r.has("exposure_ev")) s.exposure_ev = static_cast<float>(r.number_in("exposure_ev", 0.0, -50, 50));
        s.observer = static_cast<int>(r.integer_in("observer", 2, 2, 10));
        if (s.observer != 2 && s.observer != 10) r.fail("observer", "expected 2 (CIE 1931) or 10 (CIE 1964)");
        if (const Json* wr = r.find("wavelength_range_nm")) {
            if (!wr->is_array() || wr->size() != 2 || !(*wr)[0].is_number() || !(*wr)[1].is_number())
                r.fail("wavelength_range_nm", "expected [min_nm, max_nm]");
            s.wavelengths.min_nm = (*wr)[0].get<float>();
            s.wavelengths.max_nm = (*wr)[1].get<float>();
            if (!(s.wavelengths.min_nm >= 200 && s.wavelengths.max_nm <= 2500 &&
                  s.wavelengths.min_nm < s.wavelengths.max_nm))
                r.fail("wavelength_range_nm", "expected 200 <= min < max <= 2500 nm");
        }
        if (r.has("photon")) read_photon(r.object("photon"));
        if (r.has("ambient")) read_ambient(r);
        read_develop(r);
        r.finish();
    }

    // "render": {"tonemap", "colorspace", "adaptation", "white_balance"}: the image's
    // development, the values of the `vitrail render` options of those names, which override
    // them (docs/scene-format.md, "Render settings"; written by the Virtuelium importer from its
    // colour handler). A profile or illuminant file is relative to the scene's folder.
    void read_develop(JsonObject& r) {
        RenderSettings& s = m_scene.settings;
        auto lower = [](std::string v) {
            std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return std::tolower(c); });
            return v;
        };
        // A value that is not one of the option's names, and names a file beside the scene.
        auto file_or_name = [&](const std::string& v) {
            const std::string p = resolve_path(v, m_base);
            std::error_code ec;
            return std::filesystem::is_regular_file(p, ec) ? p : v;
        };
        auto check = [&](const char* key, auto&& parse) {
            try {
                parse();
            } catch (const InputError& e) {
                r.fail(key, e.what());
            }
        };
        if (r.has("tonemap")) {
            s.tonemap = r.string("tonemap");
            check("tonemap", [&] { color::parse_tonemap(s.tonemap); });
        }
        if (r.has("colorspace")) {
            const std::string v = r.string("colorspace");
            bool named = false;
            for (const auto& n : color::RgbColorSpace::names()) named |= lower(v) == n;
            s.colorspace = named ? v : file_or_name(v);
            check("colorspace", [&] { color::RgbColorSpace::by_name_or_profile(s.colorspace); });
        }
        if (r.has("adaptation")) {
            s.adaptation = r.string("adaptation");
            check("adaptation", [&] { color::parse_adaptation(s.adaptation); });
        }
        if (r.has("white_balance")) {
            const std::string v = r.string("white_balance");
            const std::string l = lower(v);
            s.white_balance = l == "auto" || l == "none" ? v : file_or_name(v);
            if (l != "auto") check("white_balance", [&] { color::white_balance_source(s.white_balance); });
        }
    }

    // "render": {"photon": {...}}: the photon-mapping settings (the `vitrail render` photon
    // options; written by the Virtuelium importer, docs/virtuelium.md).
    void read_photon(JsonObject p) {
        PhotonSettings& s = m_scene.settings.photon;
        s.photons = static_cast<uint64_t>(p.integer_in("photons", static_cast<int64_t>(s.photons), 1, 100000000000));
        s.gather_radius_m = static_cast<float>(p.number_in("gather_radius_m", s.gather_radius_m, 0, 1e6));
        s.caustic_radius_m = static_cast<float>(p.number_in("caustic_radius_m", s.caustic_radius_m, 0, 1e6));
        s.knn = static_cast<int>(p.integer_in("knn", s.knn, 0, 10000));
        s.final_gather_rays = static_cast<int>(p.integer_in("final_gather_rays", s.final_gather_rays, 0, 4096));
        p.finish();
    }

    // "render": {"ambient": {"irradiance": E}}: the direct integrator's non-physical ambient
    // term (docs/scene-format.md, "Ambient term"; written by the Virtuelium importer).
    void read_ambient(JsonObject& r) {
        if (m_scene.settings.integrator != IntegratorKind::Direct)
            r.fail("ambient", "the ambient term is a term of the direct integrator only (\"integrator\": \"direct\")");
        JsonObject a = r.object("ambient");
        if (!a.has("irradiance")) a.fail("", "missing required key 'irradiance'");
        m_scene.settings.ambient_irradiance = parse_spectrum(a, "irradiance", SpectrumUsage::Irradiance, m_base);
        a.finish();
    }

    // "sun": the sun of a date, hour and place, through a clear atmosphere (docs/sun.md).
    void read_sun(JsonObject o) {
        sun::SunInput in;
        const std::string cal = o.string("calendar", "auto");
        try {
            in.calendar = sun::parse_calendar(cal);
        } catch (const InputError& e) {
            o.fail("calendar", e.what());
        }
        const std::string time = o.string("time");
        try {
            in.time = sun::parse_iso8601(time, in.calendar);
        } catch (const InputError& e) {
            o.fail("time", e.what());
        }
        in.observer.latitude_deg = o.number_in("latitude", 0, -90, 90);
        in.observer.longitude_deg = o.number_in("longitude", 0, -180, 180);
        if (!o.has("latitude")) o.fail("", "missing required key 'latitude'");
        if (!o.has("longitude")) o.fail("", "missing required key 'longitude'");
        in.observer.altitude_m = o.number_in("altitude_m", 0, -500, 9000);
        in.observer.pressure_hPa =
            o.number_in("pressure_hPa", sun::standard_pressure_hPa(in.observer.altitude_m), 0, 1100);
        in.observer.temperature_C = o.number_in("temperature_C", 15, -90, 60);
        if (o.has("delta_t_s")) in.delta_t_s = o.number("delta_t_s");
        auto& a = in.atmosphere;
        a.ozone_atm_cm = o.number_in("ozone_atm_cm", a.ozone_atm_cm, 0, 1);
        a.water_cm = o.number_in("water_cm", a.water_cm, 0, 15);
        a.angstrom_alpha = o.number_in("alpha", a.angstrom_alpha, 0, 4);
        a.ground_albedo = o.number_in("ground_albedo", a.ground_albedo, 0, 1);
        a.aod500 = o.number_in("aod500", a.aod500, 0, 5);
        if (o.has("turbidity")) {
            // Angstrom's turbidity beta is the aerosol optical depth at 1 um: tau(500) = beta 2^alpha.
            if (o.has("aod500")) o.fail("turbidity", "give either turbidity (Angstrom beta) or aod500, not both");
            a.aod500 = o.number_in("turbidity", 0, 0, 2) * std::pow(2.0, a.angstrom_alpha);
        }
        if (const Json* sky = o.find("sky"); sky && !sky->is_boolean()) {
            in.sky = read_sky_kind(*sky, o);
        } else {
            m_scene.sun_sky = o.boolean("sky", true);
        }
        o.finish();
        in.grid = {300.0, 2500.0, 1.0};
        try {
            sun::validate(in.observer);
            sun::validate(a);
        } catch (const InputError& e) {
            o.fail("", e.what());
        }
        m_scene.sun_input = in;
    }

    // sun.sky: true/false (the clear sky or none), "clear" | "overcast" | "cie:N", or
    // {"type": one of those, "horizontal_illuminance_lux": E} (sun/sky.h, docs/light-analysis.md).
    sun::SkySpec read_sky_kind(const Json& sky, JsonObject& sun_entry) {
        if (sky.is_string()) return sun::parse_sky_kind(sky.get<std::string>(), sun_entry.where("sky"));
        if (!sky.is_object()) sun_entry.fail("sky", "expected true, false, a sky name or {\"type\", \"horizontal_illuminance_lux\"}");
        JsonObject k(sky, m_file, sun_entry.pointer() + "/sky");
        sun::SkySpec spec = sun::parse_sky_kind(k.string("type", "clear"), k.where("type"));
        if (k.has("horizontal_illuminance_lux"))
            spec.horizontal_illuminance_lux = k.number_in("horizontal_illuminance_lux", 0, 0, 1e6);
        k.finish();
        return spec;
    }

    // "sensors" (scene/sensors.h); grids need the meshes, absent from a reload (LoadOptions::reload).
    void read_sensors(const Json& list) {
        m_scene.sensors = parse_sensors(m_scene, list, m_file, "/sensors", /*expand_grids=*/m_options.reload == nullptr);
    }

    void read_light(JsonObject l) {
        const std::string type = l.string("type");
        if (type == "sun") {
            SunLight s;
            s.to_sun = l.vec3("direction");
            if (!(length(s.to_sun) > 0)) l.fail("direction", "must not be zero");
            s.irradiance = parse_spectrum(l, "irradiance", SpectrumUsage::Irradiance, m_base);
            s.half_angle_rad =
                degrees_to_radians(static_cast<float>(l.number_in("angular_diameter_deg", 0.53, 0, 20))) * 0.5f;
            m_scene.suns.push_back(s);
        } else if (type == "environment" && l.has("image")) {
            if (l.has("radiance")) l.fail("radiance", "give either 'radiance' or 'image'");
            const float scale = static_cast<float>(l.number_in("scale", 1.0, 0.0, 1e9));
            const std::string mapping = l.string("mapping", "latlong"), encoding = l.string("encoding", "srgb");
            if (mapping != "latlong" && mapping != "sphere_map")
                l.fail("mapping", fmt::format("unknown mapping '{}' (latlong, sphere_map)", mapping));
            if (encoding != "srgb" && encoding != "linear")
                l.fail("encoding", fmt::format("unknown encoding '{}' (srgb, linear; a PNG's)", encoding));
            load_environment_image(m_scene.environment, resolve_path(l.string("image"), m_base), scale,
                                   mapping == "sphere_map", encoding == "linear");
        } else if (type == "environment") {
            m_scene.environment.set_constant(parse_spectrum(l, "radiance", SpectrumUsage::Emission, m_base));
        } else if (type == "point" || type == "spot" || type == "lambertian_point") {
            read_point_light(l, type);
        } else if (type == "beam") {
            read_beam_light(l);
        } else {
            l.fail("type",
                   fmt::format("unknown light type '{}' (sun, environment, point, spot, lambertian_point, beam)", type));
        }
        if (type == "environment") {
            const std::string vis = l.string("visibility", "all");
            if (vis != "all" && vis != "camera_only")
                l.fail("visibility", fmt::format("'{}': an environment is all or camera_only", vis));
            m_scene.environment.camera_only = vis == "camera_only";
        }
        l.finish();
    }

    // "point", "spot" and "lambertian_point": docs/scene-format.md, "lights". "intensity"
    // (W sr^-1 nm^-1; a Lambertian point's along its normal) or "power" (W nm^-1 over the
    // directions it emits into: 4π, the spot's cone, or π for the cos θ lobe of a Lambertian
    // point, Virtuelium's Surface source).
    void read_point_light(JsonObject& l, const std::string& type) {
        PointLight pl;
        pl.position = l.vec3("position");
        pl.spot = type != "point";
        pl.lambertian = type == "lambertian_point";
        if (pl.spot) {
            const char* axis = pl.lambertian ? "normal" : "direction";
            pl.axis = l.vec3(axis);
            if (!(length(pl.axis) > 0)) l.fail(axis, "must not be zero");
            pl.axis = normalize(pl.axis);
        }
        if (pl.lambertian) {
            pl.cos_outer = 0.0f;  // the half-space of the normal; falloff() is cos θ there
            pl.cos_inner = 1.0f;
        } else if (pl.spot) {
            const double outer = l.number_in("cone_angle_deg", 30.0, 1e-3, 179.0);
            const double soft = l.number_in("falloff_deg", 0.0, 0.0, outer);
            pl.cos_outer = std::cos(degrees_to_radians(static_cast<float>(outer)));
            pl.cos_inner = std::cos(degrees_to_radians(static_cast<float>(outer - soft)));
            if (!(pl.cos_inner > pl.cos_outer)) pl.cos_inner = pl.cos_outer;  // a sharp edge
        }
        if (l.has("intensity") == l.has("power")) l.fail("", "give either 'intensity' or 'power'");
        if (l.has("intensity")) {
            pl.intensity = parse_spectrum(l, "intensity", SpectrumUsage::Emission, m_base);
        } else {
            pl.intensity = parse_spectrum(l, "power", SpectrumUsage::Emission, m_base);
            pl.intensity *= 1.0f / pl.power_per_intensity();
        }
        m_scene.local_lights.points.push_back(std::move(pl));
    }

    // "beam": a parallel beam through a rectangle (Virtuelium's Directionnal). "irradiance"
    // (W m^-2 nm^-1 normal to the beam) or "power" (W nm^-1 through the rectangle: E = P / |u x v|).
    void read_beam_light(JsonObject& l) {
        BeamLight b;
        b.corner = l.vec3("corner");
        b.u = l.vec3("u");
        b.v = l.vec3("v");
        b.direction = l.vec3("direction");
        if (const char* why = b.prepare(); *why) l.fail("", why);
        if (l.has("irradiance") == l.has("power")) l.fail("", "give either 'irradiance' or 'power'");
        if (l.has("irradiance"))
            b.irradiance = parse_spectrum(l, "irradiance", SpectrumUsage::Irradiance, m_base);
        else
        {
            b.irradiance = parse_spectrum(l, "power", SpectrumUsage::Irradiance, m_base);
            b.irradiance *= 1.0f / length(cross(b.u, b.v));
        }
        m_scene.local_lights.beams.push_back(std::move(b));
    }

public:
    void read_material_entry(JsonObject m, const std::string& name) {
        Material mat = parse_material(m, name, m_base);
        m_material_index[name] = static_cast<uint32_t>(m_scene.materials.size());
        m_scene.materials.push_back(std::move(mat));
    }

    void read_materials_object(const Json& ms, const std::string& pointer) {
        if (!ms.is_object()) input_error("{}: {}: expected an object of named materials", m_file, pointer);
        for (auto it = ms.begin(); it != ms.end(); ++it)
            read_material_entry(JsonObject(it.value(), m_file, pointer + "/" + it.key()), it.key());
    }

    uint32_t material_ref(const JsonObject& o, const std::string& key, const std::string& name) {
        auto it = m_material_index.find(name);
        if (it != m_material_index.end()) return it->second;
        std::vector<std::string> known;
        for (const auto& [k, v] : m_material_index) known.push_back(k);
        const std::string near = nearest_word(name, known);
        o.fail(key,
               fmt::format("unknown material '{}'{}", name, near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }

    void read_mesh(JsonObject o, size_t entry) {
        const std::string file = o.string("file");
        geometry::TriangleMesh mesh;
        // What the binding of materials below takes from the mesh file.
        MeshFileMaterials mf;
        if (m_options.reload) {
            mf = m_options.reload->record->mesh_files[entry];
            if (mf.used.size() != mf.names.size()) o.fail("file", "malformed material record of the mesh");
        } else {
            size_t degenerate = 0;
            if (auto it = m_mem.find(file); it != m_mem.end()) {
                mesh = it->second;
            } else {
                fs::path p(file);
                if (p.is_relative()) p = fs::path(m_base) / p;
                try {
                    check_regular_input(p.string(), "mesh file");  // a folder or a FIFO is refused unopened
                } catch (const InputError& e) {
                    o.fail("file", e.what());
                }
                io::ImportedModel model = io::import_model(p.string());
                mesh = std::move(model.mesh);
                mf.imported = std::move(model.materials);
                degenerate = model.degenerate_triangles;
            }
            if (degenerate) m_warnings.push_back(fmt::format("{}: {} degenerate triangles skipped", file, degenerate));
            m_scene.stats.degenerate_skipped += degenerate;
            mf.names = mesh.material_names;
            mf.used.assign(mf.names.size(), 0);
            for (uint32_t mi : mesh.material) mf.used.at(mi) = 1;
        }

        Affine xf;
        const std::string up = o.string("up", "z");
        if (up == "y")
            xf = y_up_to_z_up();
        else if (up != "z")
            o.fail("up", "expected \"z\" or \"y\"");
        if (o.has("transform")) {
            JsonObject t = o.object("transform");
            Affine local;
            if (const Json* s = t.find("scale")) {
                Vec3f sc;
                if (s->is_number())
                    sc = {s->get<float>(), s->get<float>(), s->get<float>()};
                else
                    sc = t.vec3("scale");
                if (!(sc.x != 0 && sc.y != 0 && sc.z != 0)) t.fail("scale", "must not be zero");
                for (int i = 0; i < 3; ++i) local.m[i][i] = sc[i];
            }
            const Vec3f r = t.vec3("rotate_deg", {0, 0, 0});
            local = local.then(rotation(0, r.x)).then(rotation(1, r.y)).then(rotation(2, r.z));
            const Vec3f tr = t.vec3("translate", {0, 0, 0});
            for (int i = 0; i < 3; ++i) local.m[i][3] += tr[i];
            t.finish();
            xf = xf.then(local);
        }

        // Material binding: "material" overrides all; "materials" maps mesh names to scene
        // names; else the mesh's own names; else a default derived from the file.
        std::vector<uint32_t> map(mf.names.size());
        const bool override_all = o.has("material");
        std::string override_name = override_all ? o.string("material") : "";
        std::map<std::string, std::string> renames;
        if (const Json* mm = o.find("materials")) {
            if (!mm->is_object()) o.fail("materials", "expected an object {\"mesh material\": \"scene material\"}");
            for (auto it = mm->begin(); it != mm->end(); ++it) {
                if (!it.value().is_string()) o.fail("materials", "values must be material names");
                if (std::find(mf.names.begin(), mf.names.end(), it.key()) == mf.names.end())
                    o.fail("materials", fmt::format("the mesh has no material named '{}'", it.key()));
                renames[it.key()] = it.value().get<std::string>();
            }
        }
        for (size_t i = 0; i < mf.names.size(); ++i) {
            const std::string& mn = mf.names[i];
            if (!mf.used[i]) continue;
            if (override_all) {
                map[i] = material_ref(o, "material", override_name);
            } else if (auto r = renames.find(mn); r != renames.end()) {
                map[i] = material_ref(o, "materials", r->second);
            } else if (auto it = m_material_index.find(mn); it != m_material_index.end()) {
                map[i] = it->second;
            } else {
                const io::ImportedMaterial* im = i < mf.imported.size() ? &mf.imported[i] : nullptr;
                const std::string name = mn;
                m_material_index[name] = static_cast<uint32_t>(m_scene.materials.size());
                m_scene.materials.push_back(default_material(im, name));
                m_defaulted.insert(name);
                map[i] = m_material_index[name];
            }
        }
        std::shared_ptr<const NormalMap> normal_map;
        if (o.has("normal_map")) normal_map = read_normal_map(o, xf);
        std::shared_ptr<const geometry::AlphaMask> alpha;
        if (o.has("alpha")) {
            if (mesh.uvs.size() != mesh.positions.size())
                o.fail("alpha", "an alpha cut-out needs the mesh's texture coordinates (uvs), and this mesh has none");
            for (size_t i = 0; i < map.size(); ++i) {
                if (!mf.used[i]) continue;
                const Material& mat = m_scene.materials[map[i]];
                if (mat.emissive || mat.passes_shadow_rays())
                    o.fail("alpha", fmt::format("material '{}' {}: alpha cut-outs on emitters and thin panes are not "
                                                "supported (lights and windows are sampled over whole triangles)",
                                                mat.name, mat.emissive ? "emits" : "is a pane"));
            }
            alpha = read_alpha(o);
        }
        o.finish();
        if (m_options.record) m_options.record->mesh_files.push_back(std::move(mf));
        if (m_options.reload) return;  // Reload::attach_geometry adds the meshes after the entries

        SceneMesh sm;
        sm.name = file;
        sm.positions.reserve(mesh.positions.size() * 3 + 1);
        for (const Vec3f& p : mesh.positions) {
            const Vec3f q = xf.point(p);
            if (!is_finite(q)) o.fail("file", "the mesh has non-finite vertex positions");
            sm.positions.insert(sm.positions.end(), {q.x, q.y, q.z});
        }
        sm.positions.push_back(0.0f);
        const bool flip = xf.det() < 0;
        sm.normals.reserve(mesh.normals.size());
        for (const Vec3f& n : mesh.normals) {
            Vec3f t = xf.normal(n);
            const float len = length(t);
            sm.normals.push_back(len > 0 ? t / len : Vec3f{0, 0, 0});
        }
        sm.uvs = std::move(mesh.uvs);
        sm.indices = std::move(mesh.indices);
        if (flip)
            for (size_t t = 0; t + 2 < sm.indices.size(); t += 3) std::swap(sm.indices[t + 1], sm.indices[t + 2]);
        sm.material.resize(mesh.material.size());
        for (size_t t = 0; t < mesh.material.size(); ++t) sm.material[t] = map.at(mesh.material[t]);
        if (sm.indices.empty()) o.fail("file", "the mesh is empty");
        sm.normal_map = std::move(normal_map);
        sm.alpha = std::move(alpha);
        m_scene.add_mesh(std::move(sm));
    }

    // A mesh's "alpha": {"file": "mask.png", "threshold": 0.5} (docs/scene-format.md, "Alpha
    // cut-outs"): the image's alpha channel, or its grey level (the mean of R, G, B) when it has
    // none, as 8-bit data (no sRGB decoding); the surface is present where the value >= threshold.
    std::shared_ptr<const geometry::AlphaMask> read_alpha(JsonObject& mesh) {
        JsonObject a = mesh.object("alpha");
        fs::path p(a.string("file"));
        if (p.is_relative()) p = fs::path(m_base) / p;
        const float threshold = static_cast<float>(a.number_in("threshold", 0.5, 0.0, 1.0));
        if (!(threshold > 0)) a.fail("threshold", "must be > 0 (0 keeps the whole surface: give no alpha)");
        auto mask = std::make_shared<geometry::AlphaMask>();
        try {
            check_regular_input(p.string(), "alpha mask");
            if (!has_extension(p.string(), {".png", ".jpg", ".jpeg"}))
                throw InputError(fmt::format("{}: an alpha mask must be a .png or .jpg image", p.string()));
            int w = 0, h = 0, n = 0;
            if (!stbi_info(p.string().c_str(), &w, &h, &n) || static_cast<int64_t>(w) * h > (int64_t{1} << 28))
                throw InputError(
                    fmt::format("{}: not a readable PNG or JPEG image of at most 2^28 texels", p.string()));
            unsigned char* px = stbi_load(p.string().c_str(), &w, &h, &n, 0);
            if (!px)
                throw InputError(
                    fmt::format("{}: not a readable PNG or JPEG image ({})", p.string(), stbi_failure_reason()));
            mask->width = w;
            mask->height = h;
            mask->present.resize(static_cast<size_t>(w) * h);
            for (size_t i = 0; i < mask->present.size(); ++i) {
                const unsigned char* c = px + i * static_cast<size_t>(n);
                const float value = (n == 2 || n == 4) ? c[n - 1] / 255.0f
                                    : n == 3           ? (c[0] + c[1] + c[2]) / (3.0f * 255.0f)
                                                       : c[0] / 255.0f;
                mask->present[i] = value >= threshold ? 1 : 0;
            }
            stbi_image_free(px);
        } catch (const InputError& e) {
            a.fail("file", e.what());
        }
        a.finish();
        return mask;
    }

    // A mesh's "normal_map": {"file": "n.png", "space": "tangent" | "object"} (docs/scene-format.md,
    // "Normal maps"); object-space normals follow the mesh's transform xf.
    std::shared_ptr<const NormalMap> read_normal_map(JsonObject& mesh, const Affine& xf) {
        JsonObject n = mesh.object("normal_map");
        fs::path p(n.string("file"));
        if (p.is_relative()) p = fs::path(m_base) / p;
        try {
            check_regular_input(p.string(), "normal map");
        } catch (const InputError& e) {
            n.fail("file", e.what());
        }
        const std::string space = n.string("space", "tangent");
        NormalMap::Space sp = NormalMap::Space::kTangent;
        if (space == "object")
            sp = NormalMap::Space::kObject;
        else if (space != "tangent")
            n.fail("space", fmt::format("unknown normal-map space '{}' (tangent, object)", space));
        float m[9];
        for (int c = 0; c < 3; ++c) {
            Vec3f e;
            e[c] = 1.0f;
            const Vec3f col = xf.normal(e);
            for (int r = 0; r < 3; ++r) m[3 * r + c] = col[r];
        }
        std::shared_ptr<const NormalMap> map;
        try {
            map = std::make_shared<const NormalMap>(NormalMap::load(p.string(), sp, m));
        } catch (const InputError& e) {
            n.fail("file", e.what());
        }
        n.finish();
        return map;
    }

    Scene& scene() { return m_scene; }

private:
    std::string m_file, m_base;
    const MeshMap& m_mem;
    const LoadOptions& m_options;
    Scene m_scene;
    std::map<std::string, uint32_t> m_material_index;
    std::set<std::string> m_defaulted;
    std::vector<std::string> m_warnings;  // printed once the scene has loaded (an error prints alone)
};

}  // namespace

Scene load_scene_json(const Json& json, const std::string& file_label, const std::string& base_dir,
                      const MeshMap& in_memory, const LoadOptions& options) {
    Loader loader(file_label, base_dir, in_memory, options);
    return loader.load(json);
}

Scene load_scene_file(const std::string& path, const LoadOptions& options) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) input_error("{}: scene file not found", path);
    const Json j = parse_json_file(path);
    const fs::path parent = fs::path(path).parent_path();
    return load_scene_json(j, path, parent.empty() ? std::string(".") : parent.string(), {}, options);
}

bool is_model_file(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const char* e : {".obj", ".ply", ".gltf", ".glb", ".fbx", ".dae", ".stl", ".3ds", ".off"})
        if (ext == e) return true;
    return false;
}

void frame_bounds(Camera& camera, const Bounds3f& b) {
    const Vec3f c = b.center();
    const float radius = std::max(0.5f * length(b.diagonal()), 1e-3f);
    // From the south-west, 25 degrees above the horizon.
    const float az = degrees_to_radians(225.0f), el = degrees_to_radians(25.0f);
    const Vec3f dir{std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
    const float half = degrees_to_radians(camera.fov_deg) * 0.5f;
    const float aspect = static_cast<float>(camera.width) / camera.height;
    const float half_min = aspect < 1 ? std::atan(std::tan(half) * aspect) : half;
    const float dist = radius / std::sin(half_min) * 1.05f;
    camera.eye = c + dir * dist;
    camera.look_at = c;
    camera.up = {0, 0, 1};
    camera.prepare();
}

Scene load_bare_model(const std::string& path, const BareModelOptions& options) {
    // A scene around the model: default materials from the file, an automatic camera and a sun.
    Json j;
    j["vitrail"] = 1;
    j["camera"] = {{"eye", {1, 1, 1}}, {"look_at", {0, 0, 0}}, {"up", {0, 0, 1}},
                   {"fov_deg", 45},    {"width", 960},         {"height", 640}};
    const std::string abs = fs::absolute(path).string();
    j["meshes"] = Json::array({{{"file", abs}, {"up", std::string(1, options.up_axis)}}});
    // A default sun and sky: a summer afternoon at Royaumont (any place and time can be given
    // with a scene file, or the time with --time).
    j["sun"] = {
        {"latitude", 49.1686}, {"longitude", 2.3487}, {"altitude_m", 40}, {"time", "2025-06-21T16:00:00+02:00"}};
    Scene s = load_scene_json(j, path, fs::path(abs).parent_path().string(), {}, options.load);
    frame_bounds(s.camera, s.bounds);  // a reload's attach_geometry may set the bounds
    s.source = path;
    return s;
}

Scene load_builtin_nave(int bays, const LoadOptions& options) {
    if (options.reload && options.reload->record) {
        if (!options.reload->record->description.is_object())
            input_error("built-in nave: no recorded description to load instead of generating the nave");
        Scene s = load_scene_json(options.reload->record->description, "built-in nave", ".", {}, options);
        s.source = "built-in nave";
        return s;
    }
    NaveParams params;
    params.bays = bays;
    GeneratedNave nave = generate_nave(params);
    const Json j = nave_scene_json(nave, params, "nave.obj");
    MeshMap mem;
    mem["nave.obj"] = std::move(nave.mesh);
    Scene s = load_scene_json(j, "built-in nave", ".", mem, options);
    s.source = "built-in nave";
    return s;
}

}  // namespace vitrail::scene
