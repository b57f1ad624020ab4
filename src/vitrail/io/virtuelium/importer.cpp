#include "vitrail/io/virtuelium/importer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "vitrail/color/adaptation.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/color/illuminants.h"
#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/math.h"
#include "vitrail/io/virtuelium/spectral_table.h"
#include "vitrail/io/virtuelium/xml.h"
#include "vitrail/optics/thin_film.h"

namespace vitrail::io::virtuelium {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using geometry::TriangleMesh;

constexpr double kPiD = 3.14159265358979323846;

// A Virtuelium <medium>: the optical constants of a bulk material, resampled onto the bands.
struct Medium {
    std::string name, file;
    int line = 0;
    bool builtin = false;  // the implicit `default` (n = 1)
    bool diffuse = false, transmits = false, indices = false, pigments = false;
    bool opaque = false, dispersion = false;
    std::vector<double> reflectance, n, k;  // k: the extinction coefficient (n kappa)
    std::vector<double> transmittance;      // diffuse tau, already divided by 1 - reflectance
    std::vector<double> km_k, km_s;         // Kubelka-Munk K and S (the pigment file's k and s)
    std::string indices_file;
};

// An emitter whose side is decided once the scene's extent is known.
struct PendingQuad {
    Vec3f o, u, v, normal;
    std::string material;
    std::string where;
};

std::string sanitize(const std::string& s) {
    std::string r;
    for (unsigned char c : s) r += std::isalnum(c) ? static_cast<char>(c) : '_';
    if (r.empty()) r = "unnamed";
    return r;
}

std::string fmt_num(double v) { return fmt::format("{:.9g}", v); }

// The sRGB (D65) XYZ -> linear RGB matrix (IEC 61966-2-1), as Virtuelium's profile files give it.
constexpr double kSrgbFromXyz[9] = {3.2404542, -1.5371385, -0.4985314, -0.9692660, 1.8760108,
                                    0.0415560, 0.0556434,  -0.2040259, 1.0572252};

Vec3f to_vec(double x, double y, double z) {
    return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}

// A double-precision vector for the few constructions that want it (infinite planes).
struct Vec3d {
    double x, y, z;
    Vec3d operator+(Vec3d o) const { return {x + o.x, y + o.y, z + o.z}; }
    Vec3d operator-(Vec3d o) const { return {x - o.x, y - o.y, z - o.z}; }
    Vec3d operator*(double s) const { return {x * s, y * s, z * s}; }
};
Vec3d to_d(Vec3f v) { return {v.x, v.y, v.z}; }
double dot(Vec3d a, Vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3d cross(Vec3d a, Vec3d b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(Vec3d a) { return std::sqrt(dot(a, a)); }

class Importer;
template <class H>
struct TypeEntry {
    const char* type;
    H handler;            // nullptr: a Virtuelium feature vitrail does not have yet
    const char* missing;  // what the "not supported yet" line calls it
};

class Importer {
public:
    Importer(const std::string& path, const ImportOptions& options) : m_path(path), m_options(options) {}

    ImportedScene run() {
        const std::string abs = fs::absolute(m_path).lexically_normal().string();
        m_scene_dir = fs::path(abs).parent_path();
        XmlElement root = read_xml_file(m_path);
        if (root.name != "scenery") fail(m_path, root, "a Virtuelium scene's root element is <scenery>");
        const std::string* version = root.find("version");
        if (!version || *version != "2")
            fail(m_path, root,
                 fmt::format("<scenery version=\"{}\">: only version 2 is read (as by Virtuelium)",
                             version ? *version : ""));
        const std::string* bands = root.find("spectrum");
        if (!bands || bands->empty()) fail(m_path, root, "<scenery> needs spectrum=\"<wavelength list file>\"");
        m_bands = read_band_list(resolve(*bands, m_path, root, "spectrum"));
        if (!(m_bands.front() >= 200 && m_bands.back() <= 2500))
            fail(m_path, root,
                 fmt::format("the band list spans {}-{} nm; vitrail renders 200-2500 nm", m_bands.front(),
                             m_bands.back()));
        if (root.has("bias")) number(m_path, root, "bias", 0.01);  // vitrail offsets its rays itself
        unread_note(m_path, root);

        // The last <renderer> wins; its scale applies to the whole scene.
        const XmlElement* renderer = nullptr;
        for (const auto& c : root.children)
            if (c.name == "renderer") renderer = &c;
        if (renderer) m_scale = number(m_path, *renderer, "scale", 1.0);
        if (!(m_scale > 0)) fail(m_path, *renderer, "scale must be > 0");

        m_media["default"] = default_medium();
        for (const auto& c : root.children) scenery_child(c);
        if (!renderer) {
            m_render = {{"integrator", "path"}};
            note(fmt::format("{}: no <renderer>: vitrail's path tracer is used", m_path));
        } else {
            renderer_element(*renderer);
        }
        if (!m_have_camera) input_error("{}: the scene has no <camera>", m_path);
        return finish_scene();
    }

private:
    struct NormalMapRef {
        std::string file;  // absolute
        bool global = true;
        int line = 0;
    };
    // An infinite Plane (docs/virtuelium.md, "Geometry"): u.u, v.v and u.v of its own u and v,
    // for Virtuelium's surface coordinate (OM.u/|u|^2, OM.v/|v|^2); a Textured tiling of its uvs.
    struct InfinitePlane {
        double uu, vv, uv;
        std::optional<Vec2f> tile;
    };
    // What the geometry of the surface being read brings besides its mesh.
    struct GeoState {
        std::optional<NormalMapRef> normal_map;
        bool sphere_uvs = false;  // a Sphere (its v is 1 - Virtuelium's)
        int backface_line = 0;    // a backface="true" geometry's line, 0 if none
        std::optional<InfinitePlane> infinite;
    };
    struct PendingMesh {
        TriangleMesh mesh;
        std::string material, name;
        std::optional<NormalMapRef> normal_map;
        std::optional<InfinitePlane> infinite;
    };
    struct NamedMaterial {
        std::string material;       // the vitrail material's name
        std::optional<Vec2f> tile;  // the Textured tiling it sets on its surface
        int line = 0;
    };

    // --- errors and attributes ------------------------------------------------------------
    [[noreturn]] void fail(const std::string& file, const XmlElement& e, const std::string& what) const {
        input_error("{}:{}: <{}>: {}", file, e.line, e.name, what);
    }
    [[noreturn]] void not_yet(const std::string& file, const XmlElement& e, const std::string& what) const {
        input_error("not supported yet: {} at {}:{}", what, file, e.line);
    }
    void note(const std::string& s) { m_out.notes.push_back(s); }
    // Attributes nobody read: Virtuelium ignores unknown attributes; say which were ignored.
    void unread_note(const std::string& file, const XmlElement& e) {
        const auto u = e.unread();
        if (u.empty()) return;
        std::string list;
        for (const auto& a : u) list += (list.empty() ? "" : ", ") + a;
        note(fmt::format("{}:{}: <{}>: ignored attributes (Virtuelium does not read them here either): {}", file,
                         e.line, e.name, list));
    }
    double number(const std::string& file, const XmlElement& e, const std::string& key, double fallback) {
        const std::string* s = e.find(key);
        if (!s) return fallback;
        return parse_number(*s, file, e, key);
    }
    Vec3f vec(const std::string& file, const XmlElement& e, const std::string& prefix, Vec3f fallback,
              const char* sx = "x", const char* sy = "y", const char* sz = "z") {
        return to_vec(number(file, e, prefix + sx, fallback.x), number(file, e, prefix + sy, fallback.y),
                      number(file, e, prefix + sz, fallback.z));
    }
    // Virtuelium's booleans: true, TRUE, True or 1; any other non-empty value is false.
    bool boolean(const XmlElement& e, const std::string& key, bool fallback) {
        const std::string* s = e.find(key);
        if (!s || s->empty()) return fallback;
        return *s == "true" || *s == "TRUE" || *s == "True" || *s == "1";
    }
    std::string text(const XmlElement& e, const std::string& key) {
        const std::string* s = e.find(key);
        return s ? *s : std::string();
    }

    // Paths as Virtuelium resolves them: relative to the working directory; then (vitrail)
    // the given roots, the scene file's folder and its parents. `\` is a separator too.
    std::string resolve(std::string p, const std::string& file, const XmlElement& e, const std::string& key) {
        std::replace(p.begin(), p.end(), '\\', '/');
        if (p.empty()) fail(file, e, fmt::format("attribute '{}' names no file", key));
        std::error_code ec;
        const fs::path rel(p);
        std::vector<fs::path> tried;
        if (rel.is_absolute()) {
            tried.push_back(rel);
        } else {
            tried.push_back(fs::current_path(ec) / rel);
            for (const auto& r : m_options.roots) tried.push_back(fs::path(r) / rel);
            for (fs::path d = m_scene_dir; !d.empty(); d = d.parent_path()) {
                tried.push_back(d / rel);
                if (d == d.parent_path()) break;
            }
        }
        for (const auto& t : tried)
            if (fs::is_regular_file(t, ec)) return t.lexically_normal().string();
        fail(file, e,
             fmt::format("{}=\"{}\": file not found (tried the working directory, the scene's folder and "
                         "its parents)",
                         key, p));
    }

    template <class H>
    const TypeEntry<H>& lookup(const std::vector<TypeEntry<H>>& table, const std::string& file, const XmlElement& e,
                               const std::string& kind) {
        const std::string type = text(e, "type");
        for (const auto& t : table)
            if (type == t.type) {
                if (!t.handler) not_yet(file, e, fmt::format("<{} type=\"{}\"> ({})", e.name, type, t.missing));
                return t;
            }
        std::string known;
        for (const auto& t : table) known += (known.empty() ? "" : ", ") + std::string(t.type);
        fail(file, e, fmt::format("unknown {} type '{}' (Virtuelium knows {})", kind, type, known));
    }

    // --- scenery ----------------------------------------------------------------------------
    void scenery_child(const XmlElement& c) {
        using H = void (Importer::*)(const XmlElement&);
        static const std::vector<std::pair<const char*, H>> table = {
            {"camera", &Importer::camera_element},   {"renderer", nullptr},
            {"medium", &Importer::medium_element},   {"surface", &Importer::surface_element},
            {"source", &Importer::source_element},   {"texture", &Importer::texture_element},
            {"include", &Importer::include_element},
        };
        for (const auto& [name, h] : table)
            if (c.name == name) {
                if (h) (this->*h)(c);
                return;
            }
        fail(m_path, c, "not an element of <scenery> (camera, renderer, medium, texture, source, surface, include)");
    }

    // <texture name file>: an image a `Textured` material names (its file resolved now, read by
    // the scene loader).
    void texture_element(const XmlElement& e) {
        if (!e.children.empty()) fail(m_path, e.children[0], "a <texture> has no children");
        const std::string name = text(e, "name");
        if (name.empty()) fail(m_path, e, "a <texture> needs name=\"..\"");
        if (!e.has("file")) fail(m_path, e, "a <texture> needs file=\"<image>\"");
        m_textures[name] = fs::absolute(resolve(text(e, "file"), m_path, e, "file")).lexically_normal().string();
        unread_note(m_path, e);
    }
    void include_element(const XmlElement& e) {
        not_yet(m_path, e, fmt::format("<include format=\"{}\"> (Phanie lighting files)", text(e, "format")));
    }

    // --- renderer ---------------------------------------------------------------------------
    void renderer_element(const XmlElement& e) {
        const std::string type = text(e, "type");
        number(m_path, e, "scale", 1.0);
        const int max_depth = static_cast<int>(number(m_path, e, "maxdepth", 10));
        if (max_depth < 1 || max_depth > 1000) fail(m_path, e, "maxdepth must be in [1, 1000]");
        for (const auto& c : e.children) {
            if (c.name != "environment") fail(m_path, c, "not an element of <renderer> (environment)");
            environment_element(c);
        }
        // Virtuelium never samples its environment as a light: rays that escape see it
        // (PhotonMappingRenderer/SimpleRenderer CastRay), so it lights a diffuse surface only
        // through final-gathering rays. Without them (SimpleRenderer, or nbsamples <= 0) it is a
        // backdrop the camera sees directly and through mirrors: vitrail's camera_only
        // environment (docs/scene-format.md, "visibility").
        const bool gathers = type == "PhotonMapping" && number(m_path, e, "nbsamples", 0) > 0;
        if (m_environment && !gathers) (*m_environment)["visibility"] = "camera_only";
        m_render = Json::object();
        m_render["max_depth"] = max_depth;
        m_render["spp"] = 1;  // Virtuelium traces one primary ray per pixel
        if (type == "PhotonMapping") {
            const double global = number(m_path, e, "nbglobalphotons", 1000);
            const double caustic = number(m_path, e, "nbcausticphotons", 0);
            const double radius = number(m_path, e, "globalphotonradius", 1.0);
            const double cradius = number(m_path, e, "causticphotonradius", 1.0);
            const double k = number(m_path, e, "nbglobalsamples", 30);
            number(m_path, e, "nbcausticsamples", 0);
            const double gather = number(m_path, e, "nbsamples", 0);
            number(m_path, e, "estimationdistance", 0.2);
            if (!(global >= 1 && global <= 1e10)) fail(m_path, e, "nbglobalphotons must be in [1, 1e10]");
            if (!(caustic >= 0)) fail(m_path, e, "nbcausticphotons must be >= 0");
            if (!(radius > 0) || !(cradius > 0)) fail(m_path, e, "photon radii must be > 0");
            if (!(k >= 1 && k <= 10000)) fail(m_path, e, "nbglobalsamples must be in [1, 10000]");
            if (gather > 4096) fail(m_path, e, "nbsamples must be at most 4096");
            m_render["integrator"] = "photon";
            m_render["photon"] = {{"photons", static_cast<int64_t>(global)},
                                  {"knn", static_cast<int>(k)},
                                  {"gather_radius_m", radius * m_scale},
                                  {"caustic_radius_m", cradius * m_scale},
                                  {"final_gather_rays", gather > 0 ? static_cast<int>(gather) : 0}};
            note(
                fmt::format("{}:{}: <renderer type=\"PhotonMapping\">: vitrail's photon map holds the global and "
                            "caustic photons together ({} caustic photons not emitted separately); "
                            "estimationdistance and nbcausticsamples have no equivalent",
                            m_path, e.line, static_cast<int64_t>(caustic)));
        } else if (type == "SimpleRenderer") {
            m_render["integrator"] = "direct";
            if (e.has("ambientpower")) ambient_term(e);
        } else if (type == "Test") {
            not_yet(m_path, e, "<renderer type=\"Test\"> (Virtuelium's debugging renderer)");
        } else {
            fail(m_path, e, fmt::format("unknown renderer type '{}' (PhotonMapping, SimpleRenderer, Test)", type));
        }
        unread_note(m_path, e);
    }

    // <environment> (format notes §2): `Spectral`, a uniform sky of radiance envpower x S(lambda_i)
    // (S the illuminant file at the bands, not normalised, as the ambient term's); `Spherical`, a
    // mirror-ball sphere map of a declared <texture> (read as linear, as Virtuelium reads its
    // textures) times envpower: vitrail's environment light with "mapping": "sphere_map"
    // (docs/scene-format.md, "Lights"). The texture may be declared after the renderer: the
    // light is made at the end. The factor: SphericalEnvironment/SpectralEnvironment
    // AddContribution, radiance envpower x S_i (V2EnvironmentParser: envpower 0.01 by default).
    void environment_element(const XmlElement& c) {
        if (m_environment) fail(m_path, c, "a second <environment> (Virtuelium takes one)");
        const std::string type = text(c, "type");
        const double p = number(m_path, c, "envpower", 0.01);
        if (!(p >= 0) || !std::isfinite(p)) fail(m_path, c, "envpower must be >= 0");
        if (type == "Spectral") {
            if (!c.has("spectrum")) fail(m_path, c, "a Spectral environment needs spectrum=\"<illuminant file>\"");
            m_environment = Json{{"type", "environment"},
                                 {"radiance", write_csv("environment_radiance", {"value"}, {scaled_illuminant(c, "spectrum", p)})}};
        } else if (type == "Spherical") {
            if (!c.has("name")) fail(m_path, c, "a Spherical environment needs name=\"<texture>\"");
            m_environment = Json{{"type", "environment"}, {"mapping", "sphere_map"}, {"encoding", "linear"},
                                 {"scale", p}, {"image", text(c, "name")}};
            m_environment_element = c;
        } else {
            fail(m_path, c, fmt::format("type=\"{}\": expected Spherical or Spectral", type));
        }
        unread_note(m_path, c);
    }

    // SimpleRenderer's ambient term: at every diffuse hit Virtuelium adds a_i rho_i / pi, with
    // a_i = ambientpower S(lambda_i), S the illuminant file resampled onto the bands and not
    // normalised (unlike a source's spectrum). That is vitrail's "ambient" irradiance E = a
    // (docs/virtuelium.md, "Renderers"; docs/scene-format.md, "Ambient term").
    void ambient_term(const XmlElement& e) {
        const double a = number(m_path, e, "ambientpower", 0.01);
        if (!(a >= 0) || !std::isfinite(a)) fail(m_path, e, "ambientpower must be >= 0");
        if (!e.has("ambientillum")) fail(m_path, e, "ambientpower needs ambientillum=\"<illuminant file>\"");
        const std::vector<double> v = scaled_illuminant(e, "ambientillum", a);
        if (a > 0) m_render["ambient"] = {{"irradiance", write_csv("ambient_irradiance", {"value"}, {v})}};
    }

    // The illuminant file named by attribute `attr`, resampled onto the bands, times `power`
    // (not normalised; negative values refused).
    std::vector<double> scaled_illuminant(const XmlElement& e, const char* attr, double power) {
        const std::string f = resolve(text(e, attr), m_path, e, attr);
        std::vector<double> v = resampled_field(read_spectral_table(f), "value", m_bands, true);
        for (double& x : v) {
            if (!(x >= 0)) fail(m_path, e, fmt::format("{}: negative spectral power", f));
            x *= power;
        }
        return v;
    }

    // --- camera -----------------------------------------------------------------------------
    void camera_element(const XmlElement& e) {
        if (m_have_camera) {
            note(fmt::format("{}:{}: a second <camera>: Virtuelium renders only the first", m_path, e.line));
            return;
        }
        m_have_camera = true;
        const double w = number(m_path, e, "resx", 100), h = number(m_path, e, "resy", 100);
        if (!(w >= 1 && w <= 16384 && h >= 1 && h <= 16384)) fail(m_path, e, "resx and resy must be in [1, 16384]");
        text(e, "name");
        if (e.has("filename"))
            note(fmt::format("{}:{}: <camera filename=\"{}\">: vitrail writes the image given with -o", m_path, e.line,
                             text(e, "filename")));
        const XmlElement *geo = nullptr, *ch = nullptr;
        for (const auto& c : e.children) {
            if (c.name == "geometry" && !geo)
                geo = &c;
            else if (c.name == "colorhandler" && !ch)
                ch = &c;
            else
                fail(m_path, c, "a <camera> has exactly two children, <geometry> and <colorhandler>");
        }
        if (!geo || !ch) fail(m_path, e, "a <camera> needs a <geometry> and a <colorhandler>");
        m_camera = {{"width", static_cast<int>(w)}, {"height", static_cast<int>(h)}};
        using H = void (Importer::*)(const XmlElement&);
        static const std::vector<TypeEntry<H>> cameras = {
            {"Perspective", &Importer::perspective, ""},
            {"Orthoscopic", &Importer::orthoscopic, ""},
            {"FishEye", &Importer::fisheye, ""},
            {"Polar", &Importer::polar, ""},
        };
        (this->*lookup(cameras, m_path, *geo, "camera").handler)(*geo);
        if (m_options.pixel_corner) m_camera["pixel_sampling"] = "corner";
        colour_handler(*ch);
        unread_note(m_path, e);
    }

    void colour_handler(const XmlElement& c) {
        using H = void (Importer::*)(const XmlElement&);
        static const std::vector<TypeEntry<H>> handlers = {
            {"CIE", &Importer::cie_handler, ""},
            {"Spectrum", &Importer::spectrum_handler, ""},
            {"RGB", nullptr, "the old RGB colour handler"},
            {"SimpleRGB", nullptr, "the SimpleRGB colour handler"},
            {"Polarisation", nullptr, "polarisation carried along rays"},
            {"LinearPolarizer", nullptr, "polarisation carried along rays"},
            {"Spectrophotometer", &Importer::spectrophotometer_handler, ""},
        };
        (this->*lookup(handlers, m_path, c, "colour handler").handler)(c);
    }

    // origin, lookat and up of a Perspective or Orthoscopic camera, in metres (docs/virtuelium.md,
    // "Units and the mapping rules").
    void camera_frame(const XmlElement& g) {
        const Vec3f o = vec(m_path, g, "origin", {0, 0, 0}), at = vec(m_path, g, "lookat", {1, 0, 0}),
                    up = vec(m_path, g, "up", {0, 0, 1});
        if (!(length(at - o) > 0)) fail(m_path, g, "origin and lookat are the same point");
        if (!(length(cross(normalize(at - o), up)) > 1e-6f)) fail(m_path, g, "up is parallel to the view direction");
        const float s = static_cast<float>(m_scale);
        m_camera["eye"] = {o.x * s, o.y * s, o.z * s};
        m_eye = o;
        m_camera["look_at"] = {at.x * s, at.y * s, at.z * s};
        m_camera["up"] = {up.x, up.y, up.z};
    }

    void perspective(const XmlElement& g) {
        const double fov = number(m_path, g, "fov", 45);
        if (!(fov > 0 && fov < 179)) fail(m_path, g, "fov must be in (0, 179) degrees");
        camera_frame(g);
        m_camera["fov_deg"] = fov;  // both vertical full angles
        unread_note(m_path, g);
    }

    // Orthoscopic: `height` (scene units) is the window's height; its width follows the aspect.
    void orthoscopic(const XmlElement& g) {
        const double h = number(m_path, g, "height", 0);
        if (!(h > 0)) fail(m_path, g, "height (the viewing window's, in scene units) must be > 0");
        camera_frame(g);
        m_camera["type"] = "orthographic";
        m_camera["view_height_m"] = h * m_scale;
        unread_note(m_path, g);
    }

    // FishEye and Polar take only an origin: Virtuelium looks along +x with z up.
    void fixed_frame_camera(const XmlElement& g, const char* type) {
        const Vec3f o = vec(m_path, g, "origin", {0, 0, 0});
        const float s = static_cast<float>(m_scale);
        m_camera["type"] = type;
        m_camera["eye"] = {o.x * s, o.y * s, o.z * s};
        m_eye = o;
        m_camera["look_at"] = {(o.x + 1) * s, o.y * s, o.z * s};
        m_camera["up"] = {0.0f, 0.0f, 1.0f};
        unread_note(m_path, g);
    }
    // FishEye (FishEyeCameraShape::getRay): pixel offset (x, y) from the centre, d = 2 |(x, y)| /
    // max(W, H), no ray beyond d = 1; direction normalize(cos(pi d), sin(pi d) x / max(W, H),
    // -sin(pi d) y / max(W, H)): +y to the right (vitrail's `mirror`), 180 degrees at the rim and
    // 90 at d = 1/2, not equidistant in between: vitrail's fisheye with that law
    // (scene/camera.h FisheyeLaw::Virtuelium).
    void fisheye(const XmlElement& g) {
        fixed_frame_camera(g, "fisheye");
        m_camera["fisheye_law"] = "virtuelium";
        m_camera["mirror"] = true;
    }
    // Polar (PolarCameraShape::getRay): column i, row j -> phi = 2 pi (i/W - 1/2), theta = pi j/H,
    // direction (cos phi sin theta, sin phi sin theta, cos theta): vitrail's latlong looking along
    // +x with z up, mirrored (its longitude grows toward -y, Virtuelium's toward +y).
    void polar(const XmlElement& g) {
        fixed_frame_camera(g, "latlong");
        m_camera["mirror"] = true;
    }

    void cie_handler(const XmlElement& c) {
        const std::string obs = text(c, "refObserver");
        if (obs == "CIE_1931")
            m_observer = 2;
        else if (obs == "CIE_1964")
            m_observer = 10;
        else
            fail(m_path, c, fmt::format("refObserver=\"{}\": expected CIE_1931 or CIE_1964", obs));
        if (!c.has("rgbProfile")) fail(m_path, c, "a CIE colour handler needs rgbProfile=\"<matrix file>\"");
        const std::string profile = resolve(text(c, "rgbProfile"), m_path, c, "rgbProfile");
        // sRGB is vitrail's default output; any other matrix is the scene's "colorspace" (the
        // file: a linear space with that matrix and its white, color/colorspace.h).
        const bool srgb = is_srgb_profile(profile, c);
        // The white adapted from: explicit XYZ (illumX/Y/Z, white_balance "X,Y,Z"), else an
        // illuminant file's white (illum), else a named illuminant (refIllum), else D65.
        std::string from = "D65";
        auto xyz_text = [](const color::Vec3d& v) {
            return fmt::format("{},{},{}", fmt_num(v[0]), fmt_num(v[1]), fmt_num(v[2]));
        };
        if (c.has("illumX") || c.has("illumY") || c.has("illumZ")) {
            from = xyz_text(white_triple(c, "illumX", "illumY", "illumZ"));
        } else if (c.has("illum")) {
            from = xyz_text(file_white(c, "illum"));
        } else if (c.has("refIllum")) {
            from = text(c, "refIllum");
            named_white(c, from);  // a name vitrail does not know: refused here, at the line
        }
        // The white adapted to (refIllumOut, illumOut, illumOutX/Y/Z): Virtuelium's own notes
        // require it to be the profile's white, which is the white vitrail adapts to; another one
        // is refused.
        const bool out = c.has("refIllumOut") || c.has("illumOut") || c.has("illumOutX") || c.has("illumOutY") ||
                         c.has("illumOutZ");
        if (out) {
            const color::Vec3d dst = c.has("illumOutX") || c.has("illumOutY") || c.has("illumOutZ")
                                         ? white_triple(c, "illumOutX", "illumOutY", "illumOutZ")
                                     : c.has("illumOut") ? file_white(c, "illumOut")
                                                         : named_white(c, text(c, "refIllumOut"));
            const color::RgbColorSpace& space =
                srgb ? color::RgbColorSpace::srgb() : color::RgbColorSpace::from_profile(profile);
            const color::Chromaticity d = color::xyz_to_xy(dst), w = color::xyz_to_xy(space.white_xyz());
            if (!(std::fabs(d.x - w.x) <= kSameWhiteXy && std::fabs(d.y - w.y) <= kSameWhiteXy))
                not_yet(m_path, c,
                        fmt::format("a destination white (x, y) = ({:.4f}, {:.4f}) other than the profile's white "
                                    "({:.4f}, {:.4f}): Virtuelium's notes require them equal, and vitrail adapts "
                                    "to the profile's white",
                                    d.x, d.y, w.x, w.y));
        }
        std::string method = c.has("method") ? text(c, "method") : "CIECAT02";
        static const std::vector<std::pair<std::string, std::string>> methods = {
            {"Bradford", "bradford"}, {"VonKries", "vonkries"}, {"CIECAT02", "cat02"}, {"Scale", "xyz-scaling"}};
        std::string vmethod;
        bool known = false;
        for (const auto& [v, o] : methods)
            if (method == v) known = true, vmethod = o;
        if (!known)
            fail(m_path, c, fmt::format("method=\"{}\": expected Scale, Bradford, VonKries or CIECAT02", method));
        // The scene's development keys (docs/scene-format.md, "Render settings"): Virtuelium
        // writes linear values, no tone curve; it adapts only to a given destination.
        m_develop = {{"tonemap", "none"}};
        if (!srgb) m_develop["colorspace"] = fs::absolute(profile).lexically_normal().string();
        if (!out) {
            m_develop["white_balance"] = "none";
        } else {
            m_develop["white_balance"] = from;
            m_develop["adaptation"] = vmethod;
        }
        unread_note(m_path, c);
    }

    // The handler's observer: Virtuelium's whites are for it (format notes §3.2), and so are
    // vitrail's named whites (the film's observer, color/adaptation.h).
    spectral::Observer::Kind observer_kind() const {
        return m_observer == 10 ? spectral::Observer::Kind::Cie1964_10deg : spectral::Observer::Kind::Cie1931_2deg;
    }

    // The white (Y = 1) of an illuminant file (root <illuminant>, field `value`, format notes
    // §8.5): its XYZ for the handler's observer over the file's own entries, linear between them.
    color::Vec3d file_white(const XmlElement& c, const char* attr) {
        const std::string f = resolve(text(c, attr), m_path, c, attr);
        const SpectralTable t = read_spectral_table(f);
        const std::vector<double> v = table_field(t, "value", true);
        std::vector<float> wl(t.wavelengths.begin(), t.wavelengths.end()), val(v.size());
        for (size_t i = 0; i < v.size(); ++i) {
            if (!(v[i] >= 0)) fail(m_path, c, fmt::format("{}: negative spectral power", f));
            val[i] = static_cast<float>(v[i]);
        }
        if (wl.size() < 2) fail(m_path, c, fmt::format("{}: an illuminant needs two entries or more", f));
        const color::Vec3d xyz =
            color::white_xyz(spectral::PiecewiseLinearSpectrum(wl, val), spectral::Observer::get(observer_kind()));
        if (!(xyz[1] > 0) || !std::isfinite(xyz[0]) || !std::isfinite(xyz[2]))
            fail(m_path, c, fmt::format("{}: no visible power, so no white", f));
        return xyz;
    }

    // Two whites are the same to Virtuelium's adaptation when their chromaticities agree to this
    // (D65 tabulated for the 1964 observer lies 0.0011, 0.0020 from the 1931 D65 of sRGB).
    static constexpr double kSameWhiteXy = 3e-3;

    // A white given as three attributes (all three, finite, Y > 0).
    color::Vec3d white_triple(const XmlElement& c, const char* x, const char* y, const char* z) {
        for (const char* a : {x, y, z})
            if (!c.has(a)) fail(m_path, c, fmt::format("{}, {} and {} go together: {} is missing", x, y, z, a));
        const color::Vec3d v{number(m_path, c, x, 0), number(m_path, c, y, 0), number(m_path, c, z, 0)};
        if (!(v[1] > 0) || v[0] < 0 || v[2] < 0) fail(m_path, c, fmt::format("{}: a white needs Y > 0 and X, Z >= 0", y));
        return v;
    }
    // The XYZ of a named illuminant (color/illuminants.h), its error at the element's line.
    color::Vec3d named_white(const XmlElement& c, const std::string& name) {
        try {
            if (const auto w = color::white_balance_source(name, nullptr, observer_kind())) return *w;
        } catch (const InputError& e) {
            not_yet(m_path, c, e.what());
        }
        not_yet(m_path, c, fmt::format("illuminant '{}'", name));
    }

    // Spectrum: every band a channel of a .mhdri image (docs/virtuelium.md, "Colour handlers").
    // vitrail's spectral outputs hold the film's bins: N bins over [first - d/2, last + d/2] put
    // their centres on N evenly spaced bands (each channel the mean over its band's interval,
    // where Virtuelium's is the value at the band).
    void spectrum_handler(const XmlElement& c) {
        auto& ro = m_out.render_options;
        ro = {"-o", fs::path(m_path).stem().string() + ".mhdri", "--bins", std::to_string(m_bands.size())};
        band_range_option(c, ".mhdri channels");
        unread_note(m_path, c);
    }

    // `--wavelengths` putting the centres of the film's bins (as many as the bands) on evenly
    // spaced bands, appended to the render options; otherwise a note that `what` are bins over
    // the band list's range.
    void band_range_option(const XmlElement& c, const char* what) {
        const size_t n = m_bands.size();
        bool even = n >= 2;
        const double d = even ? (m_bands.back() - m_bands.front()) / static_cast<double>(n - 1) : 0;
        for (size_t i = 1; even && i < n; ++i) even = std::fabs(m_bands[i] - m_bands[i - 1] - d) <= 1e-6 * d;
        auto& ro = m_out.render_options;
        if (std::find(ro.begin(), ro.end(), "--wavelengths") != ro.end()) return;
        if (even && m_bands.front() - d / 2 >= 200 && m_bands.back() + d / 2 <= 2500)
            ro.insert(ro.end(), {"--wavelengths", fmt_num(m_bands.front() - d / 2) + "," + fmt_num(m_bands.back() + d / 2)});
        else
            note(fmt::format("{}:{}: <colorhandler type=\"{}\">: the bands are not evenly spaced: the {} are {} "
                             "bins over the band list's range, not at the bands",
                             m_path, c.line, text(c, "type"), what, n));
    }

    // Spectrophotometer (Spectrophotometer.cpp): the image is its nested handler's; it writes
    // `resultfile`, the spectral radiance at each band averaged over every pixel that has a
    // camera ray, divided once more by `samples` (default 1). vitrail's spectrophotometer over
    // the whole frame (`--spectrophotometer 0:0:W:H`, docs/scene-format.md "Outputs") averages
    // the same pixels, in bins centred on evenly spaced bands; its CSV holds the mean itself.
    void spectrophotometer_handler(const XmlElement& c) {
        const std::string result = text(c, "resultfile");
        if (result.empty()) fail(m_path, c, "a Spectrophotometer needs resultfile=\"<output file>\"");
        const double samples = number(m_path, c, "samples", 1);
        if (!(samples >= 1 && samples == std::floor(samples))) fail(m_path, c, "samples must be an integer >= 1");
        if (c.children.size() != 1 || c.children[0].name != "colorhandler")
            fail(m_path, c,
                 "a Spectrophotometer needs one nested <colorhandler> for its image (Virtuelium crashes without one)");
        if (text(c.children[0], "type") == "Spectrophotometer")
            fail(m_path, c.children[0], "a Spectrophotometer inside a Spectrophotometer: one spectrum per render");
        colour_handler(c.children[0]);
        fs::path csv(result);
        if (csv.extension() != ".csv") {
            csv.replace_extension(".csv");
            note(fmt::format("{}:{}: <colorhandler type=\"Spectrophotometer\">: vitrail writes its spectrum as CSV "
                             "(wavelength, bin bounds, W m^-2 sr^-1 nm^-1) to {}, not Virtuelium's text file {}",
                             m_path, c.line, csv.string(), result));
        }
        if (samples != 1)
            note(fmt::format("{}:{}: <colorhandler type=\"Spectrophotometer\" samples=\"{}\">: Virtuelium divides "
                             "the mean radiance by samples once more; vitrail's CSV holds the mean",
                             m_path, c.line, fmt_num(samples)));
        auto& ro = m_out.render_options;
        const bool spectral_image = std::find(ro.begin(), ro.end(), "--bins") != ro.end();
        ro.insert(ro.end(), {"--spectrophotometer",
                             fmt::format("0:0:{}:{}", m_camera["width"].get<int>(), m_camera["height"].get<int>()),
                             "--spectro-out", csv.string()});
        if (!spectral_image) ro.insert(ro.end(), {"--spectro-bins", std::to_string(m_bands.size())});
        band_range_option(c, "spectrophotometer's values");
        unread_note(m_path, c);
    }

    // Whether the profile file (color/colorspace.h from_profile: its errors, here at the
    // element's line) is sRGB's matrix, to 2e-3.
    bool is_srgb_profile(const std::string& file, const XmlElement& c) {
        const color::Mat3d* m = nullptr;
        try {
            m = &color::RgbColorSpace::from_profile(file).xyz_to_rgb();
        } catch (const InputError& e) {
            fail(m_path, c, e.what());
        }
        for (int i = 0; i < 9; ++i)
            if (std::abs((*m)[i / 3][i % 3] - kSrgbFromXyz[i]) > 2e-3) return false;
        return true;
    }

    // --- media ------------------------------------------------------------------------------
    Medium default_medium() {
        Medium d;
        d.name = "default";
        d.builtin = true;
        d.indices = true;
        d.n.assign(m_bands.size(), 1.0);
        d.k.assign(m_bands.size(), 0.0);
        return d;
    }

    void medium_element(const XmlElement& e) {
        Medium m;
        m.name = text(e, "name");
        m.file = m_path;
        m.line = e.line;
        if (!e.children.empty()) fail(m_path, e.children[0], "a <medium> has no children");
        if (e.has("spectrum")) {
            const std::string f = resolve(text(e, "spectrum"), m_path, e, "spectrum");
            m.reflectance = resampled_field(read_spectral_table(f), "value", m_bands, true);
            for (size_t i = 0; i < m_bands.size(); ++i)
                if (!(m.reflectance[i] >= 0 && m.reflectance[i] <= 1))
                    fail(m_path, e,
                         fmt::format("{}: reflectance {} at {} nm is outside [0, 1]", f, m.reflectance[i], m_bands[i]));
            m.diffuse = m.opaque = true;
        }
        if (e.has("transmittance")) {
            // Lambertian transmission (Virtuelium's LambertianBRDF T): the table divided by
            // 1 - reflectance where the medium also reflects, as Virtuelium's parser does; the
            // medium is then not opaque (unless opaque="1" says so).
            const std::string f = resolve(text(e, "transmittance"), m_path, e, "transmittance");
            m.transmittance = resampled_field(read_spectral_table(f), "value", m_bands, true);
            m.reflectance.resize(m_bands.size(), 0.0);
            for (size_t i = 0; i < m_bands.size(); ++i) {
                double& t = m.transmittance[i];
                const double r = m.reflectance[i];
                if (!(t >= 0 && t <= 1))
                    fail(m_path, e, fmt::format("{}: transmittance {} at {} nm is outside [0, 1]", f, t, m_bands[i]));
                if (r > 0 && t > 0) t /= 1 - r;
                if (!(r + t <= 1 + 1e-9))
                    fail(m_path, e,
                         fmt::format("reflectance {:.4g} + transmittance {:.4g} at {} nm exceeds 1 (Virtuelium divides "
                                     "a medium's transmittance by 1 - its reflectance: {})",
                                     r, t, m_bands[i], f));
            }
            m.transmits = true;
            m.opaque = false;
        }
        if (e.has("pigments")) {
            // A pigment file's `k` is Kubelka-Munk's K, not an extinction coefficient
            // (docs/virtuelium.md, "Units and the mapping rules").
            const std::string f = resolve(text(e, "pigments"), m_path, e, "pigments");
            const SpectralTable t = read_spectral_table(f);
            m.km_k = resampled_field(t, "k", m_bands, true);
            m.km_s = resampled_field(t, "s", m_bands, true);
            for (size_t i = 0; i < m_bands.size(); ++i)
                if (!(m.km_k[i] >= 0 && m.km_s[i] >= 0))
                    fail(m_path, e, fmt::format("{}: negative K or S at {} nm", f, m_bands[i]));
            m.pigments = true;
        }
        if (e.has("indices")) {
            m.indices_file = resolve(text(e, "indices"), m_path, e, "indices");
            read_indices(m, e);
            m.indices = true;
        }
        // Virtuelium: opaque="1" makes any medium opaque; opaque="0" changes nothing.
        if (e.has("opaque")) m.opaque = boolean(e, "opaque", false) || m.opaque;
        m.dispersion = boolean(e, "dispersion", false);
        // vitrail's photons disperse as its camera paths do: one n per band when either disperses
        // (a photondispersion-only prism's rainbow is in the photons; docs/virtuelium.md).
        if (boolean(e, "photondispersion", false) && !m.dispersion) {
            m.dispersion = true;
            note(
                fmt::format("{}:{}: <medium name=\"{}\" photondispersion=\"1\">: vitrail disperses the camera "
                            "paths too (Virtuelium's eye rays use the band of largest n)",
                            m_path, e.line, m.name));
        }
        if (!m.diffuse && !m.transmits && !m.pigments && !m.indices)
            fail(m_path, e, "a <medium> needs spectrum, transmittance, indices or pigments");
        unread_note(m_path, e);
        m_media[m.name] = std::move(m);
    }

    // n and kappa (or k) from an index file: k = n kappa where kappa is given and not 0, else
    // the file's k (docs/virtuelium.md, "Units and the mapping rules").
    void read_indices(Medium& m, const XmlElement& e) {
        const SpectralTable t = read_spectral_table(m.indices_file);
        m.n = resampled_field(t, "n", m_bands, true);
        const std::vector<double> kappa = resampled_field(t, "kappa", m_bands, false);
        const std::vector<double> k = resampled_field(t, "k", m_bands, false);
        m.k.resize(m_bands.size());
        for (size_t i = 0; i < m_bands.size(); ++i) {
            if (!(m.n[i] > 0))
                fail(m_path, e, fmt::format("{}: n = {} at {} nm must be > 0", m.indices_file, m.n[i], m_bands[i]));
            m.k[i] = kappa[i] != 0 ? m.n[i] * kappa[i] : k[i];
            if (!(m.k[i] >= 0))
                fail(m_path, e, fmt::format("{}: negative absorption at {} nm", m.indices_file, m_bands[i]));
        }
    }

    const Medium& medium_ref(const XmlElement& e, const std::string& key) {
        const std::string name = text(e, key);
        auto it = m_media.find(name);
        if (it == m_media.end()) fail(m_path, e, fmt::format("medium '{}' is not declared (before this line)", name));
        return it->second;
    }

    // --- surfaces ---------------------------------------------------------------------------
    void surface_element(const XmlElement& e) {
        const std::string name = text(e, "name");
        if (e.children.empty() || e.children[0].name != "geometry")
            fail(m_path, e, "a <surface>'s first child is its <geometry>");
        m_geo = {};
        m_uv_tile.reset();
        TriangleMesh mesh = geometry_element(e.children[0]);
        const GeoState geo = std::move(m_geo);
        m_geo = {};
        const bool sphere_uvs = geo.sphere_uvs;
        const std::optional<NormalMapRef>& normal_map = geo.normal_map;
        std::string pattern;
        std::vector<const XmlElement*> rest;
        for (size_t i = 1; i < e.children.size(); ++i) {
            const auto& c = e.children[i];
            if (c.name != "medium" && c.name != "material")
                fail(m_path, c, "after <geometry>, a <surface> holds <medium> and <material> elements");
            pattern += pattern.empty() ? c.name : "," + c.name;
            rest.push_back(&c);
        }
        const Medium* outside = &m_media.at("default");
        const Medium* inside = outside;
        const XmlElement* material = nullptr;
        auto med = [&](const XmlElement* x) {
            const Medium* m = &medium_ref(*x, "name");
            unread_note(m_path, *x);
            return m;
        };
        if (pattern == "medium") {
            inside = med(rest[0]);
        } else if (pattern == "material") {
            material = rest[0];
        } else if (pattern == "medium,medium") {
            outside = med(rest[0]);
            inside = med(rest[1]);
        } else if (pattern == "material,medium") {
            material = rest[0];
            inside = med(rest[1]);
        } else if (pattern == "medium,material") {
            outside = med(rest[0]);
            material = rest[1];
        } else if (pattern == "medium,material,medium") {
            outside = med(rest[0]);
            material = rest[1];
            inside = med(rest[2]);
        } else {
            fail(m_path, e,
                 fmt::format("children <geometry>{}: expected medium, material, medium+medium, material+medium, "
                             "medium+material or medium+material+medium after the geometry",
                             pattern.empty() ? "" : ", " + pattern));
        }
        const std::string mat = material_for(*outside, *inside, material, e);
        // backface="true" (Sphere, Triangle, OBJ): Virtuelium turns the shading normal toward the
        // ray, so both faces are the outer interface. vitrail's reflecting materials are the same
        // on both faces already; a transmitting one would refract as if entering from either side.
        if (geo.backface_line > 0) {
            if (transmits(m_materials.at(mat)))
                not_yet(m_path, e,
                        fmt::format("backface=\"true\" (line {}) on a surface of the transmitting material '{}' "
                                    "(Virtuelium then enters it from both sides)",
                                    geo.backface_line, m_materials.at(mat).value("type", "")));
            if (normal_map)
                not_yet(m_path, e,
                        fmt::format("backface=\"true\" (line {}) under a NormalMap (line {})", geo.backface_line,
                                    normal_map->line));
        }
        std::optional<InfinitePlane> infinite = geo.infinite;
        if (m_uv_tile && infinite) {
            if (normal_map)
                not_yet(m_path, e, "a Textured material's tiling on a surface with a NormalMap (both read the uvs)");
            infinite->tile = *m_uv_tile;  // applied to the plane's uvs once it is extended
        } else if (m_uv_tile) {
            tile_uvs(mesh, *m_uv_tile, sphere_uvs, normal_map.has_value(), e);
        }
        unread_note(m_path, e);
        if (mesh.indices.empty()) {
            note(fmt::format("{}:{}: <surface name=\"{}\"> has no geometry", m_path, e.line, name));
            return;
        }
        add_mesh(std::move(mesh), mat, name);
        m_meshes.back().normal_map = normal_map;
        m_meshes.back().infinite = infinite;
    }

    // A material that transmits (a dielectric, a diffusing sheet, a stack over glass).
    static bool transmits(const Json& m) {
        const std::string type = m.value("type", "");
        return type == "dielectric" || type == "diffuse_transmission" || type == "thin_glass" ||
               (type == "layered" && m["base"]["type"] == "dielectric");
    }

    // A Textured material's tiling on the surface's uvs: u' = tile_u u, v' = 1 - tile_v v_V, with
    // v_V Virtuelium's surface coordinate (1 - v on the importer's spheres, v elsewhere), so that
    // vitrail's texel row (1 - v') H, wrapped, is Virtuelium's wrap(tile_v v_V) H, in repeat and
    // mirror modes alike.
    void tile_uvs(TriangleMesh& mesh, Vec2f tile, bool sphere, bool normal_map, const XmlElement& at) {
        const bool identity = tile.x == 1 && tile.y == 1 && sphere;
        if (identity) return;
        if (normal_map)
            not_yet(m_path, at, "a Textured material's tiling on a surface with a NormalMap (both read the uvs)");
        if (mesh.uvs.size() != mesh.positions.size())
            fail(m_path, at, "a Textured material needs a geometry with texture coordinates");
        for (Vec2f& uv : mesh.uvs) {
            const float v_v = sphere ? 1.0f - uv.y : uv.y;
            uv = {tile.x * uv.x, 1.0f - tile.y * v_v};
        }
    }

    // The vitrail material of the interface (outside, [material], inside); table-driven by the
    // material type.
    std::string material_for(const Medium& out, const Medium& in, const XmlElement* material, const XmlElement& at) {
        using H = std::string (Importer::*)(const Medium&, const Medium&, const XmlElement*, const XmlElement&);
        static const std::vector<TypeEntry<H>> materials = {
            {"Layered", &Importer::layered, ""},
            {"MetalB", &Importer::metal_beckmann, ""},
            {"MetalW", &Importer::metal_ward, ""},
            {"Alloy", &Importer::alloy, ""},
            {"Blended", &Importer::blended, ""},
            {"Mapped", &Importer::mapped, ""},
            {"Concentration", nullptr, "concentration maps"},
            {"Textured", &Importer::textured, ""},
            {"Depolarized", nullptr, "depolarised materials (polarisation)"},
        };
        if (!material) return layered(out, in, nullptr, at);
        // Virtuelium keeps a material with a `name` in a library: a later <material> of that name
        // is an instance of it, whatever its type, attributes, children and the media around it
        // (V2MaterialParser::create). The vitrail material is the same entry; a Textured tiling
        // the original set applies to the instance's surface too.
        const std::string name = text(*material, "name");
        if (!name.empty()) {
            if (auto it = m_named_materials.find(name); it != m_named_materials.end()) {
                note(fmt::format("{}:{}: <material name=\"{}\">: an instance of the material of that name (line {})",
                                 m_path, material->line, name, it->second.line));
                if (!material->children.empty())
                    note(fmt::format("{}:{}: <material name=\"{}\">: its children are ignored (an instance), as "
                                     "by Virtuelium",
                                     m_path, material->line, name));
                if (it->second.tile) set_uv_tile(*it->second.tile, *material);
                unread_note(m_path, *material);
                return it->second.material;
            }
            if (!material->has("type"))
                fail(m_path, *material,
                     fmt::format("material '{}' has no type and no material of that name comes before it", name));
        }
        const std::optional<Vec2f> outer_tile = m_uv_tile;
        m_uv_tile.reset();
        const std::string made = (this->*lookup(materials, m_path, *material, "material").handler)(out, in, material, at);
        const std::optional<Vec2f> tile = m_uv_tile;
        m_uv_tile = outer_tile;
        if (tile) set_uv_tile(*tile, *material);
        if (!name.empty()) m_named_materials[name] = {made, tile, material->line};
        return made;
    }

    // The one tiling of a surface's uvs (two different ones cannot be given to one mesh).
    void set_uv_tile(Vec2f tile, const XmlElement& at) {
        if (m_uv_tile && (m_uv_tile->x != tile.x || m_uv_tile->y != tile.y))
            not_yet(m_path, at, "two Textured materials of different tiling on one surface");
        m_uv_tile = tile;
    }

    // The outside medium's real index (a transparent, non-absorbing medium), per band.
    std::vector<double> outside_index(const Medium& out, const XmlElement& at) {
        if (!out.indices || out.opaque || out.diffuse || out.pigments || out.transmits)
            not_yet(m_path, at, fmt::format("a surface whose outside medium '{}' is not a clear dielectric", out.name));
        for (double k : out.k)
            if (k != 0) not_yet(m_path, at, fmt::format("an absorbing outside medium '{}'", out.name));
        return out.n;
    }

    struct StackLayer {
        const Medium* medium;
        double thickness_m;  // metres, no `scale` (docs/virtuelium.md, "Units and the mapping rules")
        const XmlElement* at;
    };

    std::string layered(const Medium& out, const Medium& in, const XmlElement* m, const XmlElement& at) {
        double roughness = 0;
        std::vector<StackLayer> layers;
        if (m) {
            roughness = number(m_path, *m, "roughness", 0.0);
            if (m->has("name")) text(*m, "name");
            for (const auto& c : m->children) {
                if (c.name != "layer") fail(m_path, c, "not an element of <material type=\"Layered\"> (layer)");
                if (!c.has("medium")) fail(m_path, c, "a <layer> needs medium=\"<name>\"");
                const Medium& lm = medium_ref(c, "medium");
                const double t = number(m_path, c, "thickness", 0);
                if (!(t > 0 && t <= 1)) fail(m_path, c, "thickness (metres) must be in (0, 1]");
                unread_note(m_path, c);
                layers.push_back({&lm, t, &c});
            }
            unread_note(m_path, *m);
        }
        if (!(roughness >= 0)) fail(m_path, m ? *m : at, "roughness must be >= 0");
        const XmlElement& where = m ? *m : at;
        // An opaque layer (a `spectrum` medium, or opaque="1": a metal) hides what lies below it:
        // the stack ends there, and that layer's medium is the surface's inside (Kubelka-Munk
        // layers keep their own model: their thickness is what they are about).
        for (size_t i = 0; i < layers.size(); ++i) {
            const Medium& lm = *layers[i].medium;
            if (!lm.opaque || lm.pigments) continue;
            if (i + 1 < layers.size() || !in.builtin)
                note(fmt::format("{}:{}: the opaque <layer> '{}' hides what lies below it (the stack ends there)",
                                 m_path, layers[i].at->line, lm.name));
            layers.resize(i);
            return layered_over(out, lm, layers, roughness, where, at);
        }
        return layered_over(out, in, layers, roughness, where, at);
    }

    // A Layered material over the inside medium `in` (the layers above it, outside first).
    std::string layered_over(const Medium& out, const Medium& in, const std::vector<StackLayer>& layers,
                             double roughness, const XmlElement& where, const XmlElement& at) {
        if (!layers.empty()) return layer_stack(out, in, layers, roughness, where, at);
        const std::vector<double> n_out = outside_index(out, at);
        if (in.pigments) {
            // Virtuelium's diffuse stack (LayeredSystemComputer computeDiffuseReflectance): a
            // Kubelka-Munk medium of thickness 0 over nothing reflects R = 0 and transmits T = 1
            // (its T is never updated), and an opaque one has its transmission cleared: a sheet
            // that passes all light diffusely, or black.
            note(fmt::format("{}:{}: the Kubelka-Munk medium '{}' as a surface's inside, without a thickness: as "
                             "Virtuelium renders it, {} (give it a <layer medium thickness> for paint)",
                             m_path, at.line, in.name,
                             in.opaque ? "black (reflects nothing)" : "a sheet transmitting all light diffusely"));
            if (in.opaque) return add_material(in.name + "_no_thickness", {{"type", "diffuse"}, {"reflectance", 0}});
            return add_material(in.name + "_no_thickness",
                                {{"type", "diffuse_transmission"}, {"reflectance", 0}, {"transmittance", 1}});
        }
        if (in.transmits) {
            note(
                fmt::format("{}:{}: the diffusely transmitting medium '{}' as a surface's inside: vitrail's sheet "
                            "reflects and transmits alike from both faces (Virtuelium's inner face transmits all "
                            "and reflects nothing)",
                            m_path, at.line, in.name));
            return diffuse_sheet(in, roughness, where);
        }
        if (in.diffuse && in.indices) return varnished(out, in.name, in.reflectance, in, roughness, where, at);
        if (in.diffuse) {
            Json j;
            const std::string csv = write_csv(in.name + "_reflectance", {"value"}, {in.reflectance});
            if (roughness > 1e-4) {
                const double sigma_deg = roughness * 180.0 / kPiD;  // Oren-Nayar sigma, radians -> degrees
                if (sigma_deg > 90) fail(m_path, where, "an Oren-Nayar roughness above pi/2 radians");
                j = {{"type", "rough_diffuse"}, {"reflectance", csv}, {"sigma_deg", sigma_deg}};
            } else {
                j = {{"type", "diffuse"}, {"reflectance", csv}};
            }
            return add_material(in.name + (roughness > 1e-4 ? "_rough" : ""), j);
        }
        if (in.builtin && out.builtin) fail(m_path, at, "both sides are the default medium: the surface is invisible");
        if (!in.indices) fail(m_path, at, "the inside medium has no optical constants");
        if (in.opaque) return conductor(out, in, n_out, roughness, where);
        // A dielectric interface: the relative index (n + ik) / n_out.
        std::vector<double> n(m_bands.size()), k(m_bands.size());
        size_t strongest = 0;
        for (size_t i = 0; i < m_bands.size(); ++i)
            if (std::abs(in.n[i]) > std::abs(in.n[strongest])) strongest = i;
        for (size_t i = 0; i < m_bands.size(); ++i) {
            // Without `dispersion`, Virtuelium refracts with the band of largest |n|.
            n[i] = (in.dispersion ? in.n[i] : in.n[strongest]) / n_out[i];
            k[i] = in.k[i] / n_out[i];
        }
        const double r = beckmann_to_vitrail(roughness, where);
        const std::string csv = write_csv(in.name + "_nk" + (in.dispersion ? "" : "_nodispersion"), {"n", "k"}, {n, k});
        Json j = {{"type", "dielectric"}, {"material", csv}};
        if (r > 0) j["roughness"] = r;
        return add_material(in.name + "_over_" + out.name + (r > 0 ? fmt::format("_r{:.4g}", r) : ""), j);
    }

    // A Lambertian medium that transmits (`transmittance`): `diffuse_transmission` of its
    // reflectance and transmittance (docs/virtuelium.md, "Units and the mapping rules"). Opaque
    // (opaque="1"), Virtuelium clears T: a `diffuse` reflector. Rough (Oren-Nayar), Virtuelium's
    // RoughLambertianBRDF keeps R only: `rough_diffuse`, noted.
    std::string diffuse_sheet(const Medium& m, double roughness, const XmlElement& where) {
        if (m.indices || m.pigments)
            not_yet(m_path, where,
                    fmt::format("a diffusely transmitting medium ('{}') with indices or pigments", m.name));
        const std::string r_csv = write_csv(m.name + "_reflectance", {"value"}, {m.reflectance});
        if (roughness > 1e-4) {
            const double sigma_deg = roughness * 180.0 / kPiD;
            if (sigma_deg > 90) fail(m_path, where, "an Oren-Nayar roughness above pi/2 radians");
            note(
                fmt::format("{}:{}: a rough diffusely transmitting medium '{}': Oren-Nayar reflection only, as "
                            "Virtuelium renders it (its rough model has no transmission)",
                            m_path, where.line, m.name));
            return add_material(m.name + "_rough",
                                {{"type", "rough_diffuse"}, {"reflectance", r_csv}, {"sigma_deg", sigma_deg}});
        }
        if (m.opaque) return add_material(m.name, {{"type", "diffuse"}, {"reflectance", r_csv}});
        const Json j = {{"type", "diffuse_transmission"},
                        {"reflectance", r_csv},
                        {"transmittance", write_csv(m.name + "_transmittance", {"value"}, {m.transmittance})}};
        return add_material(m.name + "_sheet", j);
    }

    static double mean(const std::vector<double>& v) {
        double s = 0;
        for (double x : v) s += x;
        return s / static_cast<double>(v.size());
    }

    // A Fresnel coat over a Lambertian body (Virtuelium's varnished diffuse: a medium with both
    // `spectrum` and `indices`, or one Fresnel <layer> over a diffuse medium) as
    // `varnished_diffuse`: reflectance = the body's spectrum, ior = the coat's n relative to the
    // outside (its mean over the bands: vitrail's coat has one index), roughness = sqrt(m) for
    // the Beckmann slope m (docs/virtuelium.md, "Units and the mapping rules").
    std::string varnished(const Medium& out, const std::string& body_name, const std::vector<double>& body,
                          const Medium& coat, double roughness, const XmlElement& where, const XmlElement& at) {
        const std::vector<double> n_out = outside_index(out, at);
        std::vector<double> rel(m_bands.size());
        bool absorbing = false;
        for (size_t i = 0; i < m_bands.size(); ++i) {
            rel[i] = coat.n[i] / n_out[i];
            absorbing |= coat.k[i] != 0;
        }
        const double ior = mean(rel);
        if (!(ior > 1 && ior <= 3))
            not_yet(m_path, at,
                    fmt::format("a varnish of relative index {:.4g} (vitrail's varnished_diffuse takes (1, 3])", ior));
        if (absorbing ||
            std::abs(*std::max_element(rel.begin(), rel.end()) - *std::min_element(rel.begin(), rel.end())) > 1e-6)
            note(
                fmt::format("{}:{}: varnished diffuse '{}': a clear coat of one index, n = {:.4g} (the mean over the "
                            "bands; the coat's absorption and dispersion are not reproduced)",
                            m_path, where.line, coat.name, ior));
        const double r = beckmann_to_vitrail(roughness, where);
        const std::string csv = write_csv(body_name + "_reflectance", {"value"}, {body});
        Json j = {{"type", "varnished_diffuse"}, {"reflectance", csv}, {"ior", ior}};
        if (r > 0) j["roughness"] = r;
        return add_material(body_name + "_varnished_" + coat.name + (r > 0 ? fmt::format("_r{:.4g}", r) : ""), j);
    }

    static bool fresnel_medium(const Medium& m) { return m.indices && !m.diffuse && !m.pigments && !m.transmits; }

    // A `Layered` material with <layer> children, outside first (docs/virtuelium.md, "Units and the mapping rules"):
    // Kubelka-Munk layers -> `pigment_layer`; Fresnel layers over a Fresnel medium -> `layered`; one Fresnel layer over
    // a diffuse medium -> `varnished_diffuse`.
    std::string layer_stack(const Medium& out, const Medium& in, const std::vector<StackLayer>& layers,
                            double roughness, const XmlElement& where, const XmlElement& at) {
        bool all_pigments = true, all_fresnel = true;
        for (const auto& l : layers) {
            all_pigments &= l.medium->pigments && !l.medium->indices && !l.medium->diffuse;
            all_fresnel &= fresnel_medium(*l.medium);
        }
        const std::vector<double> n_out = outside_index(out, at);
        if (all_pigments) return pigment_stack(in, layers, roughness, where, at);
        // One diffusely transmitting layer between default media (a diffusing sheet, both faces
        // alike: Virtuelium's stack gives R = rho, T = tau from either side).
        if (layers.size() == 1 && layers[0].medium->transmits && !layers[0].medium->indices &&
            !layers[0].medium->pigments) {
            if (!in.builtin || !out.builtin)
                not_yet(m_path, where,
                        fmt::format("a diffusely transmitting <layer> ('{}') with other media than `default` on its "
                                    "sides",
                                    layers[0].medium->name));
            return diffuse_sheet(*layers[0].medium, roughness, where);
        }
        if (in.transmits)
            not_yet(m_path, where, fmt::format("a <layer> stack over the diffusely transmitting medium '{}'", in.name));
        if (!all_fresnel) not_yet(m_path, where, "a <layer> stack mixing Kubelka-Munk, diffuse and Fresnel media");
        if (in.diffuse && !in.indices && !in.pigments) {
            if (layers.size() != 1) not_yet(m_path, where, "several Fresnel <layer>s over a diffuse medium");
            note(
                fmt::format("{}:{}: a Fresnel <layer> over the diffuse medium '{}': varnished_diffuse (the layer's "
                            "thickness does not enter a clear coat)",
                            m_path, layers[0].at->line, in.name));
            return varnished(out, in.name, in.reflectance, *layers[0].medium, roughness, where, at);
        }
        if (!fresnel_medium(in)) not_yet(m_path, where, fmt::format("a <layer> stack over the medium '{}'", in.name));
        if (layers.size() > static_cast<size_t>(optics::kMaxFilmLayers))
            not_yet(m_path, where,
                    fmt::format("more than {0} <layer>s (vitrail's stacks hold {0})", optics::kMaxFilmLayers));
        // Virtuelium solves the whole stack coherently when any layer is thinner than 4 lambda_max
        // (lambda_max in nm read as metres' 1e-9: about 3 um); vitrail decides per layer, so every
        // layer gets that one decision.
        bool coherent = false;
        for (const auto& l : layers) coherent |= l.thickness_m < 4 * m_bands.back() * 1e-9;
        Json stack = Json::array();
        for (const auto& l : layers)
            stack.push_back(
                {{"material", write_csv(l.medium->name + "_nk_absolute", {"n", "k"}, {l.medium->n, l.medium->k})},
                 {"thickness_m", l.thickness_m},
                 {"coherent", coherent}});
        const bool opaque = in.opaque;
        Json j = {{"type", "layered"},
                  {"layers", stack},
                  {"base",
                   {{"type", opaque ? "conductor" : "dielectric"},
                    {"material", write_csv(in.name + "_nk_absolute", {"n", "k"}, {in.n, in.k})}}}};
        const double no = mean(n_out);
        if (!(no >= 1)) not_yet(m_path, at, fmt::format("an outside index below 1 ({:.4g}) over a <layer> stack", no));
        if (std::abs(no - 1) > 1e-12) j["outside_ior"] = no;
        const double r = beckmann_to_vitrail(roughness, where);
        if (r > 0 && opaque) {
            j["roughness"] = r;
        } else if (r > 0) {
            note(fmt::format("{}:{}: a rough <layer> stack over the transparent medium '{}' is smooth in vitrail",
                             m_path, where.line, in.name));
        }
        return add_material(fmt::format("stack_{}_over_{}", layers.size(), in.name), j);
    }

    // Kubelka-Munk <layer>s: K and S unchanged (per metre with the thickness in metres), outside
    // first; the inside medium's `spectrum` is the substrate, an inside pigment medium an opaque
    // last layer (R_inf). Virtuelium has no Saunderson correction, so none is given.
    std::string pigment_stack(const Medium& in, const std::vector<StackLayer>& layers, double roughness,
                              const XmlElement& where, const XmlElement& at) {
        Json stack = Json::array();
        auto km = [&](const Medium& m) {
            return Json{{"K", write_csv(m.name + "_K", {"value"}, {m.km_k})},
                        {"S", write_csv(m.name + "_S", {"value"}, {m.km_s})}};
        };
        for (const auto& l : layers) {
            Json e = km(*l.medium);
            e["thickness_m"] = l.thickness_m;
            stack.push_back(e);
        }
        Json j = {{"type", "pigment_layer"}, {"layers", Json()}};
        if (in.transmits)  // Virtuelium's stack would pass the substrate's T through the paint unchanged
            not_yet(m_path, at,
                    fmt::format("Kubelka-Munk layers over the diffusely transmitting medium '{}'", in.name));
        if (in.pigments && !in.diffuse && !in.indices) {
            stack.push_back(km(in));
        } else if (in.diffuse && !in.indices) {
            j["substrate"] = write_csv(in.name + "_reflectance", {"value"}, {in.reflectance});
        } else if (!in.builtin) {
            not_yet(m_path, at, fmt::format("Kubelka-Munk layers over the medium '{}'", in.name));
        }
        j["layers"] = stack;
        if (roughness > 1e-4)
            note(fmt::format("{}:{}: Kubelka-Munk layers are Lambertian in vitrail: roughness {} not applied", m_path,
                             where.line, roughness));
        return add_material(fmt::format("pigments_{}_over_{}", layers.size(), in.name), j);
    }

    // The metal child of MetalB / MetalW: <metal name="<medium>"/>.
    const Medium& metal_child(const XmlElement& m, const char* type) {
        if (m.children.size() != 1)
            fail(m_path, m, fmt::format("a {} material has one child naming its metal medium", type));
        const Medium& metal = medium_ref(m.children[0], "name");
        unread_note(m_path, m.children[0]);
        if (!metal.indices) fail(m_path, m.children[0], fmt::format("medium '{}' has no indices", metal.name));
        return metal;
    }

    // A metal's n + ik relative to the outside medium, as a CSV.
    std::string relative_nk_csv(const Medium& metal, const std::vector<double>& n_out) {
        std::vector<double> n(m_bands.size()), k(m_bands.size());
        for (size_t i = 0; i < m_bands.size(); ++i) {
            n[i] = metal.n[i] / n_out[i];
            k[i] = metal.k[i] / n_out[i];
        }
        return write_csv(metal.name + "_nk", {"n", "k"}, {n, k});
    }

    // MetalW: anisotropic Ward (Ward 1992 eq. 5a) with `tangent` = alpha_x and `bitangent` =
    // alpha_y -> `anisotropic_conductor` with ward_alpha_x/y the same numbers (docs/virtuelium.md,
    // "Units and the mapping rules").
    std::string metal_ward(const Medium& out, const Medium&, const XmlElement* m, const XmlElement& at) {
        const double ax = number(m_path, *m, "tangent", 0.0), ay = number(m_path, *m, "bitangent", 0.0);
        if (!(ax >= 0 && ax <= 1 && ay >= 0 && ay <= 1))
            fail(m_path, *m, "tangent and bitangent (Ward's slopes) must be in [0, 1]");
        if (m->has("name")) text(*m, "name");
        const Medium& metal = metal_child(*m, "MetalW");
        unread_note(m_path, *m);
        if (ax != ay)
            note(fmt::format("{}:{}: MetalW: vitrail's x axis is its shading frame's, not Virtuelium's tangent", m_path,
                             m->line));
        const Json j = {{"type", "anisotropic_conductor"},
                        {"material", relative_nk_csv(metal, outside_index(out, at))},
                        {"ward_alpha_x", ax},
                        {"ward_alpha_y", ay}};
        return add_material(fmt::format("{}_ward_{:.4g}_{:.4g}", metal.name, ax, ay), j);
    }

    // Alloy: two <metal name coef>, coef summing to 1, permittivities mixed linearly ->
    // `alloy` (mixing linear, fraction = coef) with roughness sqrt(m). Both metals' n + ik are
    // divided by the outside index: that scales both permittivities by 1/n_out^2, so it commutes
    // with the linear mix.
    std::string alloy(const Medium& out, const Medium&, const XmlElement* m, const XmlElement& at) {
        const double roughness = number(m_path, *m, "roughness", 0.0);
        if (m->has("name")) text(*m, "name");
        if (m->children.size() != 2) fail(m_path, *m, "an Alloy has two <metal name=\"..\" coef=\"..\"/> children");
        const std::vector<double> n_out = outside_index(out, at);
        Json metals = Json::array();
        double sum = 0;
        std::string name = "alloy";
        for (const auto& c : m->children) {
            if (c.name != "metal") fail(m_path, c, "not an element of <material type=\"Alloy\"> (metal)");
            const Medium& metal = medium_ref(c, "name");
            const double coef = number(m_path, c, "coef", -1);
            if (!(coef >= 0 && coef <= 1)) fail(m_path, c, "coef must be in [0, 1]");
            if (!metal.indices) fail(m_path, c, fmt::format("medium '{}' has no indices", metal.name));
            unread_note(m_path, c);
            sum += coef;
            metals.push_back({{"material", relative_nk_csv(metal, n_out)}, {"fraction", coef}});
            name += fmt::format("_{}{:.4g}", metal.name, coef);
        }
        if (std::abs(sum - 1) > 1e-6) fail(m_path, *m, fmt::format("the two coef sum to {:.6g}, not 1", sum));
        unread_note(m_path, *m);
        Json j = {{"type", "alloy"}, {"metals", metals}, {"mixing", "linear"}};
        const double r = beckmann_to_vitrail(roughness, *m);
        if (r > 0) j["roughness"] = r;
        return add_material(name + (r > 0 ? fmt::format("_r{:.4g}", r) : ""), j);
    }

    // The JSON entry of a child of Blended or Mapped: a reflecting material (vitrail's blend).
    Json blend_part(const Medium& out, const Medium& in, const XmlElement& c, const XmlElement& at) {
        Json child = m_materials.at(material_for(out, in, &c, at));
        if (transmits(child))
            not_yet(m_path, c, "a blend of a transmitting material (vitrail's blend reflects only)");
        return child;
    }

    // Blended: child materials of `factor` f_1 .. f_n -> nested `blend`s, the k-th child over the
    // blend of the previous ones with weight f_k / (f_1 + .. + f_k); factors summing to less than
    // 1 blend the rest with black (docs/virtuelium.md, "Units and the mapping rules").
    std::string blended(const Medium& out, const Medium& in, const XmlElement* m, const XmlElement& at) {
        if (m->has("name")) text(*m, "name");
        if (m->children.empty()) fail(m_path, *m, "a Blended material needs child <material factor=..> elements");
        Json acc;
        double total = 0;
        for (const auto& c : m->children) {
            if (c.name != "material") fail(m_path, c, "not an element of <material type=\"Blended\"> (material)");
            const double f = number(m_path, c, "factor", -1);
            if (!(f >= 0 && f <= 1)) fail(m_path, c, "factor must be in [0, 1]");
            const Json child = blend_part(out, in, c, at);
            if (f == 0) continue;
            acc = total == 0 ? child : Json{{"type", "blend"}, {"a", acc}, {"b", child}, {"weight", f / (total + f)}};
            total += f;
        }
        if (total > 1 + 1e-6) fail(m_path, *m, fmt::format("the factors sum to {:.6g} (more than 1)", total));
        if (!(total > 0)) fail(m_path, *m, "the factors sum to 0");
        if (total < 1 - 1e-9)
            acc = {{"type", "blend"}, {"a", {{"type", "diffuse"}, {"reflectance", 0}}}, {"b", acc}, {"weight", total}};
        unread_note(m_path, *m);
        return add_material(fmt::format("blended_{}", m->line), acc);
    }

    // Mapped (MappedBRDF): child materials c_1 .. c_n, each with a `map` image of its weight
    // per texel: f = sum_k f_k(u, v) f_r,k, f_k the map's red channel at the nearest texel
    // ((int)(u W), edge-clamped; the 8-bit value / 255, linear), not normalised, for any number
    // of children -> vitrail's `mix` of the children, each weighted by its map read so
    // (docs/virtuelium.md, "Materials").
    std::string mapped(const Medium& out, const Medium& in, const XmlElement* m, const XmlElement& at) {
        if (m->has("name")) text(*m, "name");
        if (m->children.size() < 2) fail(m_path, *m, "a Mapped material needs two or more child materials");
        if (m->children.size() > 16) not_yet(m_path, *m, "a Mapped material of more than 16 children");
        Json components = Json::array();
        for (const auto& c : m->children) {
            if (c.name != "material") fail(m_path, c, "not an element of <material type=\"Mapped\"> (material)");
            if (!c.has("map")) fail(m_path, c, "a child of a Mapped material needs map=\"<image>\"");
            const std::string map = fs::absolute(resolve(text(c, "map"), m_path, c, "map")).string();
            components.push_back(
                {{"material", blend_part(out, in, c, at)},
                 {"weight", {{"texture", map}, {"channel", "r"}, {"filter", "nearest"}, {"wrap", "clamp"}}}});
        }
        unread_note(m_path, *m);
        return add_material(fmt::format("mapped_{}", m->line), {{"type", "mix"}, {"components", components}});
    }

    // Textured (Virtuelium's TextureBRDF): `texture` (a declared <texture>) times `amount` as a
    // Lambertian reflectance, the image's 8-bit values read as linear RGB (as Virtuelium reads
    // them; upsampled by vitrail's Jakob-Hanika fit where Virtuelium blends seven reference
    // spectra: noted), tiled by tileU / tileV with modeU / modeV (repeat, mirror; else off: clamp)
    // -> the surface mesh's uvs scaled (u' = tileU u, v' = 1 - tileV v_V, v_V Virtuelium's surface
    // coordinate) and the texture's wrap. alpha="off": the texture alone (over a diffuse child,
    // whose directions Virtuelium samples); alpha="on": blend of the child (weight 1 - a) and the
    // texture (a), a = the texture's red channel (Virtuelium reads channel 0 as the alpha value).
    std::string textured(const Medium& out, const Medium& in, const XmlElement* m, const XmlElement& at) {
        if (m->has("name")) text(*m, "name");
        const std::string tex_name = text(*m, "texture");
        const auto t = m_textures.find(tex_name);
        if (t == m_textures.end())
            fail(m_path, *m, fmt::format("texture '{}' is not declared (before this line)", tex_name));
        const double amount = number(m_path, *m, "amount", 1.0);
        if (!(amount >= 0 && amount <= 1)) fail(m_path, *m, "amount must be in [0, 1]");
        const double tile_u = number(m_path, *m, "tileU", 1.0), tile_v = number(m_path, *m, "tileV", 1.0);
        if (!(tile_u > 0 && tile_v > 0 && tile_u <= 1e4 && tile_v <= 1e4))
            fail(m_path, *m, "tileU and tileV must be in (0, 10000]");
        auto mode = [&](const char* key) {
            const std::string v = text(*m, key);
            return v == "repeat" || v == "mirror" ? v : std::string("off");
        };
        const std::string mode_u = mode("modeU"), mode_v = mode("modeV");
        const bool alpha = text(*m, "alpha") == "on";
        if (m->children.size() > 1) fail(m_path, *m, "a Textured material has at most one child <material>");
        if (m->children.size() == 1 && m->children[0].name != "material")
            fail(m_path, m->children[0], "not an element of <material type=\"Textured\"> (material)");
        const Json child = m->children.empty() ? m_materials.at(layered(out, in, nullptr, at))
                                               : m_materials.at(material_for(out, in, &m->children[0], at));
        unread_note(m_path, *m);
        set_uv_tile({static_cast<float>(tile_u), static_cast<float>(tile_v)}, *m);
        // Virtuelium wraps u and v each by its own mode (TextureBRDF); off leaves u' = tileU u as it
        // is, and beyond 1 its image look-up clamps to the edge texel (Image::getPixel): vitrail's clamp.
        auto wrap_of = [](const std::string& mode) { return mode == "off" ? std::string("clamp") : mode; };
        const Json wrap = mode_u == mode_v ? Json(wrap_of(mode_u)) : Json::array({wrap_of(mode_u), wrap_of(mode_v)});
        const Json texture = {
            {"type", "diffuse"},
            {"reflectance", {{"texture", t->second}, {"encoding", "linear"}, {"scale", amount}, {"wrap", wrap}}}};
        note(
            fmt::format("{}:{}: Textured: the texture's linear RGB upsampled by vitrail's fit (Jakob & Hanika 2019; "
                        "Virtuelium blends seven reference spectra)",
                        m_path, m->line));
        const std::string child_type = child.value("type", "");
        const bool diffuse_child =
            child_type == "diffuse" || child_type == "rough_diffuse" || child_type == "pigment_layer";
        // TextureBRDF is flagged diffuse-only, so a Textured surface never traces its child's
        // specular lobe; with alpha off the child is ignored but for the final-gathering rays it
        // makes (TextureBRDF getRandomDiffuseRay): a purely specular child makes none.
        if (!alpha) {
            if (!diffuse_child)
                note(fmt::format("{}:{}: Textured alpha=\"off\" over a '{}': the texture alone, as Virtuelium "
                                 "shades it; under PhotonMapping Virtuelium's gathering rays come from the child, so "
                                 "a specular child leaves the texture without indirect light there",
                                 m_path, m->line, child_type));
            return add_material(fmt::format("textured_{}", m->line), texture);
        }
        if (transmits(child))
            not_yet(m_path, *m, "a Textured alpha blend over a transmitting material (vitrail's blend reflects only)");
        if (!diffuse_child)
            note(
                fmt::format("{}:{}: Textured alpha=\"on\" over a '{}': Virtuelium blends only the child's diffuse "
                            "part (its Textured is diffuse-only and never traces the child's specular lobe); "
                            "vitrail's blend keeps the child whole",
                            m_path, m->line, child_type));
        const Json weight = {{"texture", t->second}, {"channel", "r"}, {"wrap", wrap}};
        return add_material(fmt::format("textured_{}", m->line),
                            {{"type", "blend"}, {"a", child}, {"b", texture}, {"weight", weight}});
    }

    // Beckmann RMS slope m -> vitrail's roughness (GGX alpha = roughness^2, alpha taken as m).
    double beckmann_to_vitrail(double m, const XmlElement& e) {
        if (!(m >= 0 && m <= 1)) fail(m_path, e, fmt::format("roughness {} (a Beckmann slope) must be in [0, 1]", m));
        return std::sqrt(m);
    }

    std::string conductor(const Medium& out, const Medium& in, const std::vector<double>& n_out, double roughness,
                          const XmlElement& where) {
        const double r = beckmann_to_vitrail(roughness, where);
        Json j = {{"type", "conductor"}, {"material", relative_nk_csv(in, n_out)}};
        if (r > 0) j["roughness"] = r;
        return add_material(in.name + "_metal_over_" + out.name + (r > 0 ? fmt::format("_r{:.4g}", r) : ""), j);
    }

    std::string metal_beckmann(const Medium& out, const Medium&, const XmlElement* m, const XmlElement& at) {
        const double roughness = number(m_path, *m, "roughness", 0.0);
        if (m->has("name")) text(*m, "name");
        const Medium& metal = metal_child(*m, "MetalB");
        unread_note(m_path, *m);
        return conductor(out, metal, outside_index(out, at), roughness, *m);
    }

    std::string add_material(const std::string& base, const Json& j) {
        for (auto it = m_materials.begin(); it != m_materials.end(); ++it)
            if (it.value() == j) return it.key();
        std::string name = sanitize(base);
        for (int i = 2; m_materials.contains(name); ++i) name = sanitize(base) + fmt::format("_{}", i);
        m_materials[name] = j;
        return name;
    }

    // A CSV of the columns at the bands; returns its file name (relative to the scene JSON).
    std::string write_csv(const std::string& base, const std::vector<std::string>& cols,
                          const std::vector<std::vector<double>>& values) {
        std::string t = "wavelength_nm";
        for (const auto& c : cols) {
            t += ',';
            t += c;
        }
        t += "\n";
        for (size_t i = 0; i < m_bands.size(); ++i) {
            t += fmt_num(m_bands[i]);
            for (const auto& v : values) {
                t += ',';
                t += fmt_num(v[i]);
            }
            t += "\n";
        }
        for (const auto& f : m_out.files)
            if (f.text == t) return f.name;
        std::string name = "spectra/" + sanitize(base) + ".csv";
        for (int i = 2;; ++i) {
            bool taken = false;
            for (const auto& f : m_out.files) taken |= f.name == name;
            if (!taken) break;
            name = "spectra/" + sanitize(base) + fmt::format("_{}", i) + ".csv";
        }
        m_out.files.push_back({name, t});
        return name;
    }

    // --- geometry (in scene units; scaled to metres when the scene is written) ---------------
    TriangleMesh geometry_element(const XmlElement& g) {
        // A name already in the library makes an instance of it (whatever the other attributes).
        const std::string name = text(g, "name");
        if (!name.empty()) {
            if (auto it = m_library.find(name); it != m_library.end()) {
                note(fmt::format("{}:{}: <geometry name=\"{}\">: an instance of the geometry of that name", m_path,
                                 g.line, name));
                merge_geo(it->second.second, g);
                return it->second.first;
            }
        }
        using H = TriangleMesh (Importer::*)(const XmlElement&);
        static const std::vector<TypeEntry<H>> types = {
            {"Sphere", &Importer::sphere, ""},
            {"Plane", &Importer::plane, ""},
            {"Triangle", &Importer::triangle, ""},
            {"OBJ", &Importer::obj, ""},
            {"Null", &Importer::null_geometry, ""},
            {"Translate", &Importer::transformed, ""},
            {"Rotate", &Importer::transformed, ""},
            {"Scale", &Importer::transformed, ""},
            {"Mesh3", &Importer::mesh3, ""},
            {"NormalMap", &Importer::normal_map, ""},
        };
        TriangleMesh mesh = (this->*lookup(types, m_path, g, "geometry").handler)(g);
        unread_note(m_path, g);
        if (!name.empty()) m_library[name] = {mesh, m_geo};
        return mesh;
    }

    void no_children(const XmlElement& g) {
        if (!g.children.empty())
            fail(m_path, g.children[0], fmt::format("a <geometry type=\"{}\"> has no children", text(g, "type")));
    }
    // backface="true": Virtuelium's Sphere, Triangle and OBJ turn their shading normal toward the
    // ray (both faces are the outer interface; checked against the material in surface_element).
    void backface(const XmlElement& g) {
        if (boolean(g, "backface", false) && m_geo.backface_line == 0) m_geo.backface_line = g.line;
    }
    // An instance brings the state of the geometry it copies.
    void merge_geo(const GeoState& from, const XmlElement& g) {
        if (from.normal_map && m_geo.normal_map) not_yet(m_path, g, "a NormalMap inside a NormalMap");
        if (from.normal_map) m_geo.normal_map = from.normal_map;
        m_geo.sphere_uvs |= from.sphere_uvs;
        if (m_geo.backface_line == 0) m_geo.backface_line = from.backface_line;
        if (from.infinite) m_geo.infinite = from.infinite;
    }

    TriangleMesh null_geometry(const XmlElement& g) {
        no_children(g);
        return {};
    }

    TriangleMesh sphere(const XmlElement& g) {
        no_children(g);
        backface(g);
        const double r = number(m_path, g, "radius", 0);
        if (!(r > 0)) fail(m_path, g, "radius must be > 0");
        m_geo.sphere_uvs = true;  // v = 1 - Virtuelium's acos(z / r) / pi (tile_uvs)
        return sphere_mesh(vec(m_path, g, "center", {0, 0, 0}), static_cast<float>(r));
    }

    // A UV sphere: 64 segments, 32 rings, exact normals.
    static TriangleMesh sphere_mesh(Vec3f c, float r) {
        TriangleMesh m;
        const int seg = 64, rings = 32;
        for (int i = 0; i <= rings; ++i) {
            const double th = kPiD * i / rings;
            for (int j = 0; j <= seg; ++j) {
                const double ph = 2 * kPiD * j / seg;
                const Vec3f d = to_vec(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
                m.positions.push_back(c + d * r);
                m.normals.push_back(d);
                m.uvs.push_back({static_cast<float>(j) / seg, 1.0f - static_cast<float>(i) / rings});
            }
        }
        auto id = [&](int i, int j) { return static_cast<uint32_t>(i * (seg + 1) + j); };
        for (int i = 0; i < rings; ++i)
            for (int j = 0; j < seg; ++j) {
                if (i > 0) m.indices.insert(m.indices.end(), {id(i, j), id(i + 1, j), id(i, j + 1)});
                if (i < rings - 1) m.indices.insert(m.indices.end(), {id(i, j + 1), id(i + 1, j), id(i + 1, j + 1)});
            }
        return m;
    }

    static TriangleMesh quad(Vec3f o, Vec3f u, Vec3f v, Vec3f n) {
        TriangleMesh m;
        m.positions = {o, o + u, o + u + v, o + v};
        const Vec3f nn = normalize(n);
        m.normals = {nn, nn, nn, nn};
        m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        m.indices = {0, 1, 2, 0, 2, 3};
        return m;
    }

    // A Plane: finite, the parallelogram o + [0, 1] u + [0, 1] v; infinite (the default), that
    // parallelogram as a placeholder, extended in finish_scene once the scene's extent is known
    // (extend_infinite_plane). Virtuelium's Plane ignores `backface` (its getLocalBasis sets the
    // normal after the flip), so does vitrail.
    TriangleMesh plane(const XmlElement& g) {
        no_children(g);
        if (boolean(g, "backface", false))
            note(fmt::format("{}:{}: <geometry type=\"Plane\" backface=\"true\">: no effect on a Plane, as in "
                             "Virtuelium",
                             m_path, g.line));
        const Vec3f o = vec(m_path, g, "origin", {0, 0, 0}), n = vec(m_path, g, "normal", {0, 0, 0}),
                    u = vec(m_path, g, "u", {0, 0, 0}), v = vec(m_path, g, "v", {0, 0, 0});
        if (!(length(cross(u, v)) > 0)) fail(m_path, g, "u and v span no area");
        if (!(length(n) > 0)) fail(m_path, g, "the normal is zero");
        if (!boolean(g, "finite", false)) {
            m_geo.infinite = InfinitePlane{static_cast<double>(dot(u, u)), static_cast<double>(dot(v, v)),
                                           static_cast<double>(dot(u, v)), std::nullopt};
        }
        return quad(o, u, v, n);
    }

    TriangleMesh triangle(const XmlElement& g) {
        no_children(g);
        backface(g);
        TriangleMesh m;
        for (int i = 1; i <= 3; ++i) {
            const std::string s = std::to_string(i);
            m.positions.push_back(vec(m_path, g, "vertex" + s, {0, 0, 0}));
            const Vec3f n = vec(m_path, g, "normal" + s, {0, 0, 0});
            if (!(length(n) > 0)) fail(m_path, g, fmt::format("normal{} is zero (Virtuelium needs vertex normals)", s));
            m.normals.push_back(normalize(n));
            m.uvs.push_back({static_cast<float>(number(m_path, g, "texture" + s + "u", 0)),
                             static_cast<float>(number(m_path, g, "texture" + s + "v", 0))});
        }
        m.indices = {0, 1, 2};
        return m;
    }

    TriangleMesh obj(const XmlElement& g) {
        no_children(g);
        backface(g);
        return read_obj(resolve(text(g, "file"), m_path, g, "file"));
    }

    TriangleMesh mesh3(const XmlElement& g) {
        no_children(g);
        backface(g);
        return read_mesh3(resolve(text(g, "file"), m_path, g, "file"));
    }

    // Virtuelium's Mesh3 text format (MeshParser::loadMesh3), numbers separated by white space:
    // nbVertex nbFace nbBox; the overall box (6 numbers, unused); nbVertex vertices x y z nx ny nz;
    // then nbBox boxes: a face count, the box (6 numbers, unused) and that many faces i j k (0-based
    // vertex indices) with a face normal (3 numbers, unused). No texture coordinates (uv 0, as in
    // Virtuelium). The box face counts must sum to nbFace (Virtuelium would read past its array).
    TriangleMesh read_mesh3(const std::string& path) {
        const std::string text = read_text_input(path, "Mesh3 file");
        size_t pos = 0;
        int line = 1;
        auto skip = [&] {  // to the next token, counting lines
            while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos])))
                line += text[pos++] == '\n';
        };
        auto next = [&](const char* what) {
            skip();
            if (pos == text.size()) input_error("{}:{}: the file ends before {}", path, line, what);
            const size_t start = pos;
            while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
            const std::string tok = text.substr(start, pos - start);
            char* end = nullptr;
            const double x = std::strtod(tok.c_str(), &end);
            if (*end != '\0' || !std::isfinite(x))
                input_error("{}:{}: '{}' is not a finite number ({})", path, line, tok, what);
            return x;
        };
        auto count = [&](const char* what, double hi) {
            const double x = next(what);
            if (!(x >= 0 && x <= hi && x == std::floor(x)))
                input_error("{}:{}: {} must be a whole number in [0, {:g}], not {:g}", path, line, what, hi, x);
            return static_cast<size_t>(x);
        };
        constexpr double kMax = 1e8;
        const size_t nv = count("the vertex count", kMax), nf = count("the face count", kMax),
                     nb = count("the box count", kMax);
        for (int i = 0; i < 6; ++i) next("the overall box");
        std::vector<Vec3f> v(nv), vn(nv);
        for (size_t i = 0; i < nv; ++i) {
            double c[6];
            for (double& x : c) x = next("a vertex (x y z nx ny nz)");
            v[i] = to_vec(c[0], c[1], c[2]);
            vn[i] = to_vec(c[3], c[4], c[5]);
            if (!(length(vn[i]) > 0)) input_error("{}:{}: vertex {} has a zero normal", path, line, i);
            vn[i] = normalize(vn[i]);
        }
        TriangleMesh m;
        size_t faces = 0;
        for (size_t b = 0; b < nb; ++b) {
            const size_t k = count("a box's face count", kMax);
            for (int i = 0; i < 6; ++i) next("a box");
            for (size_t f = 0; f < k; ++f, ++faces) {
                skip();
                if (faces == nf) input_error("{}:{}: more faces in the boxes than the {} of the header", path, line, nf);
                for (int c = 0; c < 3; ++c) {
                    const size_t i = count("a vertex index", kMax);
                    if (i >= nv) input_error("{}:{}: vertex index {} out of range (0..{})", path, line, i, nv - 1);
                    m.positions.push_back(v[i]);
                    m.normals.push_back(vn[i]);
                    m.uvs.push_back({0, 0});
                    m.indices.push_back(static_cast<uint32_t>(m.indices.size()));
                }
                for (int c = 0; c < 3; ++c) next("a face normal");
            }
        }
        if (faces != nf) input_error("{}:{}: the boxes hold {} faces, the header says {}", path, line, faces, nf);
        if (m.indices.empty()) input_error("{}: no faces", path);
        return m;
    }

    // Virtuelium's OBJ subset: v, vn, vt; triangles v/vt/vn or v//vn (normals mandatory,
    // 1-based positive indices); o, g, s, usemtl and mtllib ignored.
    TriangleMesh read_obj(const std::string& path) {
        std::istringstream in(read_text_input(path, "OBJ file"));
        std::vector<Vec3f> v, vn;
        std::vector<Vec2f> vt;
        TriangleMesh m;
        std::string line;
        int ln = 0;
        auto bad = [&](const std::string& what) { input_error("{}:{}: {}", path, ln, what); };
        auto nums = [&](std::istringstream& ls, int count) {
            std::vector<float> r;
            std::string tok;
            while (ls >> tok) {
                char* end = nullptr;
                const double x = std::strtod(tok.c_str(), &end);
                if (*end != '\0' || !std::isfinite(x)) bad(fmt::format("'{}' is not a finite number", tok));
                r.push_back(static_cast<float>(x));
            }
            if (static_cast<int>(r.size()) < count) bad(fmt::format("expected {} numbers", count));
            return r;
        };
        while (std::getline(in, line)) {
            ++ln;
            if (!line.empty() && line.back() == '\r') line.pop_back();
            std::istringstream ls(line);
            std::string key;
            if (!(ls >> key) || key[0] == '#') continue;
            if (key == "v") {
                auto r = nums(ls, 3);
                v.push_back({r[0], r[1], r[2]});
            } else if (key == "vn") {
                auto r = nums(ls, 3);
                vn.push_back({r[0], r[1], r[2]});
            } else if (key == "vt") {
                auto r = nums(ls, 2);
                vt.push_back({r[0], r[1]});
            } else if (key == "f") {
                std::vector<std::string> corners;
                std::string tok;
                while (ls >> tok) corners.push_back(tok);
                if (corners.size() != 3)
                    bad(fmt::format("a face with {} corners: Virtuelium reads triangles only", corners.size()));
                for (const auto& c : corners) {
                    const size_t s1 = c.find('/'), s2 = s1 == std::string::npos ? s1 : c.find('/', s1 + 1);
                    if (s2 == std::string::npos)
                        bad(fmt::format("face corner '{}' has no normal (v/vt/vn or v//vn)", c));
                    auto index = [&](const std::string& t, size_t n, const char* what) -> size_t {
                        char* end = nullptr;
                        const long x = std::strtol(t.c_str(), &end, 10);
                        if (t.empty() || *end != '\0' || x < 1 || static_cast<size_t>(x) > n)
                            bad(fmt::format("{} index '{}' out of range (1..{})", what, t, n));
                        return static_cast<size_t>(x - 1);
                    };
                    const size_t pi = index(c.substr(0, s1), v.size(), "vertex");
                    const std::string ts = c.substr(s1 + 1, s2 - s1 - 1);
                    const size_t ni = index(c.substr(s2 + 1), vn.size(), "normal");
                    m.positions.push_back(v[pi]);
                    m.normals.push_back(vn[ni]);
                    m.uvs.push_back(ts.empty() ? Vec2f{0, 0} : vt[index(ts, vt.size(), "texture")]);
                    m.indices.push_back(static_cast<uint32_t>(m.indices.size()));
                }
            } else if (key != "o" && key != "g" && key != "s" && key != "usemtl" && key != "mtllib") {
                bad(fmt::format("'{}' lines are not part of Virtuelium's OBJ subset", key));
            }
        }
        if (m.indices.empty()) input_error("{}: no faces", path);
        for (auto& n : m.normals) {
            if (!(length(n) > 0)) input_error("{}: a zero normal", path);
            n = normalize(n);
        }
        return m;
    }

    TriangleMesh transformed(const XmlElement& g) {
        const std::string type = text(g, "type");
        if (g.children.size() != 1 || g.children[0].name != "geometry")
            fail(m_path, g, fmt::format("a <geometry type=\"{}\"> wraps exactly one <geometry>", type));
        // Row-major 3x3 linear part and a translation.
        double a[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0};
        if (type == "Translate") {
            const Vec3f d = vec(m_path, g, "", {0, 0, 0});
            t[0] = d.x, t[1] = d.y, t[2] = d.z;
        } else if (type == "Scale") {
            const Vec3f s = vec(m_path, g, "", {1, 1, 1});
            if (!(s.x != 0 && s.y != 0 && s.z != 0)) fail(m_path, g, "a scale factor is zero");
            a[0] = s.x, a[4] = s.y, a[8] = s.z;
        } else {
            const std::string axis = text(g, "axis");
            const int ax = axis == "x" ? 0 : axis == "y" ? 1 : 2;  // Virtuelium: anything else is z
            const double r = number(m_path, g, "angle", 0) * kPiD / 180, c = std::cos(r), s = std::sin(r);
            const int i = (ax + 1) % 3, j = (ax + 2) % 3;
            a[i * 3 + i] = c, a[i * 3 + j] = -s, a[j * 3 + i] = s, a[j * 3 + j] = c;
        }
        TriangleMesh m = geometry_element(g.children[0]);
        if (m_geo.normal_map && m_geo.normal_map->global && type != "Translate")
            not_yet(m_path, g,
                    fmt::format("a global NormalMap (line {}) inside a <geometry type=\"{}\">", m_geo.normal_map->line,
                                type));
        for (auto& p : m.positions)
            p = to_vec(a[0] * p.x + a[1] * p.y + a[2] * p.z + t[0], a[3] * p.x + a[4] * p.y + a[5] * p.z + t[1],
                       a[6] * p.x + a[7] * p.y + a[8] * p.z + t[2]);
        // Normals by the cofactor matrix (the inverse transpose up to the determinant's factor).
        const double cof[9] = {a[4] * a[8] - a[5] * a[7], a[5] * a[6] - a[3] * a[8], a[3] * a[7] - a[4] * a[6],
                               a[2] * a[7] - a[1] * a[8], a[0] * a[8] - a[2] * a[6], a[1] * a[6] - a[0] * a[7],
                               a[1] * a[5] - a[2] * a[4], a[2] * a[3] - a[0] * a[5], a[0] * a[4] - a[1] * a[3]};
        for (auto& n : m.normals)
            n = normalize(to_vec(cof[0] * n.x + cof[1] * n.y + cof[2] * n.z, cof[3] * n.x + cof[4] * n.y + cof[5] * n.z,
                                 cof[6] * n.x + cof[7] * n.y + cof[8] * n.z));
        return m;
    }

    // <geometry type="NormalMap" map="image" global="true|false">: the wrapped geometry, its
    // shading normals from the image (2c - 1 per channel): global, the normal itself in the
    // geometry's coordinates; else in its tangent frame (docs/virtuelium.md, "Geometry").
    TriangleMesh normal_map(const XmlElement& g) {
        if (g.children.size() != 1 || g.children[0].name != "geometry")
            fail(m_path, g, "a <geometry type=\"NormalMap\"> wraps exactly one <geometry>");
        if (!g.has("map")) fail(m_path, g, "a NormalMap needs map=\"<image of normals>\"");
        NormalMapRef ref{fs::absolute(resolve(text(g, "map"), m_path, g, "map")).lexically_normal().string(),
                         boolean(g, "global", true), g.line};
        TriangleMesh m = geometry_element(g.children[0]);
        if (m_geo.normal_map) not_yet(m_path, g, "a NormalMap inside a NormalMap");
        if (m.uvs.empty() && !ref.global) fail(m_path, g, "a NormalMap with global=\"false\" needs a geometry with uvs");
        m_geo.normal_map = std::move(ref);
        return m;
    }

    // --- sources ----------------------------------------------------------------------------
    void source_element(const XmlElement& e) {
        text(e, "name");
        const XmlElement *geo = nullptr, *emitter = nullptr;
        for (const auto& c : e.children) {
            if (c.name == "geometry" && !geo)
                geo = &c;
            else if (c.name == "source" && !emitter)
                emitter = &c;
            else
                fail(m_path, c, "a <source> has exactly two children, <geometry> and <source type=...>");
        }
        if (!geo || !emitter) fail(m_path, e, "a <source> needs a <geometry> and an inner <source type=...>");
        m_geo = {};
        TriangleMesh shape = geometry_element(*geo);
        m_geo = {};
        using H = void (Importer::*)(const XmlElement&);
        static const std::vector<TypeEntry<H>> types = {
            {"Plane", &Importer::plane_source, ""},
            {"Point", &Importer::point_source, ""},
            {"Directionnal", &Importer::directional_source, ""},
            {"Surface", &Importer::surface_source, ""},
        };
        m_shape_radiance.clear();
        (this->*lookup(types, m_path, *emitter, "source").handler)(*emitter);
        // The source's <geometry> is what the camera sees of it (PhotonMappingRenderer::CastRay,
        // SimpleRenderer::CastRay): rays from the camera and their specular chains only; it lights
        // nothing and photons pass it. It shows m_shape_radiance from either side (Plane: P s_i / A,
        // Point: P s_i / (8 pi^2 r^2)), black for Surface and Directionnal sources. vitrail: a
        // camera_only material (docs/scene-format.md, "visibility"); it casts no shadow, where
        // Virtuelium's blocks the other sources' shadow rays (noted).
        if (!shape.indices.empty()) {
            Json mat = {{"type", "diffuse"}, {"reflectance", 0}, {"visibility", "camera_only"}};
            if (!m_shape_radiance.empty()) {
                mat["emission"] = write_csv(fmt::format("source_shape_{}_radiance", e.line), {"value"}, {m_shape_radiance});
                mat["two_sided"] = true;
            }
            add_mesh(std::move(shape), add_material(fmt::format("source_shape_{}", e.line), mat), "source_shape");
            ++m_source_shapes;
            if (m_source_shapes == 2)
                note(fmt::format("{}:{}: a second source with a visible <geometry>: in Virtuelium each source's "
                                 "geometry also blocks the other sources' shadow rays; in vitrail it casts no shadow",
                                 m_path, geo->line));
        }
        unread_note(m_path, *emitter);
        unread_note(m_path, e);
    }

    // S at the bands, normalised to sum 1 over the band list (Virtuelium's normalizePower).
    std::vector<double> normalised_spectrum(const XmlElement& s) {
        if (!s.has("spectrum")) fail(m_path, s, "a source needs spectrum=\"<illuminant file>\"");
        const std::string f = resolve(text(s, "spectrum"), m_path, s, "spectrum");
        std::vector<double> v = resampled_field(read_spectral_table(f), "value", m_bands, true);
        double sum = 0;
        for (double x : v) {
            if (!(x >= 0)) fail(m_path, s, fmt::format("{}: negative spectral power", f));
            sum += x;
        }
        if (!(sum > 0)) fail(m_path, s, fmt::format("{}: no power at the scene's bands", f));
        for (double& x : v) x /= sum;
        return v;
    }

    double power(const XmlElement& s) {
        const double p = number(m_path, s, "power", 0);
        if (!(p >= 0)) fail(m_path, s, "power must be >= 0");
        return p;
    }

    // The emitting rectangle of a plane source: the camera does not see it (it sees the source's
    // <geometry>, source_element), every other ray does.
    std::string emitter_material(const std::string& base, const std::vector<double>& radiance) {
        const std::string csv = write_csv(base + "_radiance", {"value"}, {radiance});
        return add_material(base, {{"type", "diffuse"},
                                   {"reflectance", 0},
                                   {"emission", csv},
                                   {"visibility", "hidden_from_camera"}});
    }

    void plane_source(const XmlElement& s) {
        no_children(s);
        const double p = power(s);
        const Vec3f o = vec(m_path, s, "o", {0, 0, 0}), u = vec(m_path, s, "u", {0, 0, 0}),
                    v = vec(m_path, s, "v", {0, 0, 0}), n = vec(m_path, s, "normal", {0, 0, 0});
        const double samples = number(m_path, s, "samples", 10);
        if (!(samples >= 1)) fail(m_path, s, "samples must be >= 1");
        auto norm = [&](const char* c) {  // in double precision, as Virtuelium computes |u| |v|
            const double x = number(m_path, s, std::string(c) + "x", 0), y = number(m_path, s, std::string(c) + "y", 0),
                         z = number(m_path, s, std::string(c) + "z", 0);
            return std::sqrt(x * x + y * y + z * z);
        };
        const double area = norm("u") * norm("v");
        if (!(area > 0) || !(length(cross(u, v)) > 0)) fail(m_path, s, "u and v span no area");
        if (!(length(n) > 0)) fail(m_path, s, "the normal is zero");
        const std::vector<double> radiance = plane_source_radiance(p, area, normalised_spectrum(s));
        const std::string mat = emitter_material(fmt::format("plane_source_{}", s.line), radiance);
        m_shape_radiance = radiance;  // seen on its geometry: P s_i / A, pi times what it lights with
        for (double& x : m_shape_radiance) x *= kPiD;
        m_pending.push_back({o, u, v, n, mat, fmt::format("{}:{}", m_path, s.line)});
    }

    // Point: Virtuelium lights with the intensity P s_i / (4 pi) from the origin, falling off as
    // 1/d^2 in scene units (PointLightSource::getIncidentLight; `radius` only sizes what a camera
    // would see of it) -> vitrail's `point` light of intensity P s_i / (4 pi) scale^2 at the origin
    // (x scale): its irradiance I / (d scale)^2 is Virtuelium's whatever `scale`, as for a plane
    // source (docs/virtuelium.md, "Units and the mapping rules").
    void point_source(const XmlElement& s) {
        no_children(s);
        const double p = power(s);
        const Vec3f o = vec(m_path, s, "origin", {0, 0, 0});
        const double r = number(m_path, s, "radius", 0.1);
        if (!(r > 0)) fail(m_path, s, "radius must be > 0");
        // Seen on its geometry: P s_i / (2 pi A_s), A_s = 4 pi r^2 (scene units, PointLightSource).
        m_shape_radiance = normalised_spectrum(s);
        for (double& x : m_shape_radiance) x *= p / (8 * kPiD * kPiD * r * r);
        const float sc = static_cast<float>(m_scale);
        m_lights.push_back({{"type", "point"},
                            {"position", {o.x * sc, o.y * sc, o.z * sc}},
                            {"intensity", point_intensity(s, p / (4 * kPiD), "point")}});
    }

    // The intensity file of a point-like source: its spectrum normalised over the bands
    // (normalised_spectrum) times `per_band` (P over the solid-angle factor) times scale², so that
    // I / (d scale)^2 is Virtuelium's irradiance at d scene units.
    std::string point_intensity(const XmlElement& s, double per_band, const char* tag) {
        std::vector<double> intensity = normalised_spectrum(s);
        for (double& x : intensity) x *= per_band * m_scale * m_scale;
        return write_csv(fmt::format("{}_{}_intensity", tag, s.line), {"value"}, {intensity});
    }

    // Surface: a one-sided Lambertian point at o facing `normal` -> vitrail's lambertian_point of
    // intensity P s_i / π along the normal (times scale², as a Point's): the Plane rule, radiance
    // P s_i / (π A), as the area A vanishes, so that it emits P into its half-space (the format
    // notes give no rule of their own; docs/virtuelium.md).
    void surface_source(const XmlElement& s) {
        no_children(s);
        const double p = power(s);
        const Vec3f o = vec(m_path, s, "o", {0, 0, 0}), n = vec(m_path, s, "normal", {0, 0, 0});
        if (!(length(n) > 0)) fail(m_path, s, "the normal is zero");
        const float sc = static_cast<float>(m_scale);
        const Vec3f u = normalize(n);
        m_lights.push_back({{"type", "lambertian_point"},
                            {"position", {o.x * sc, o.y * sc, o.z * sc}},
                            {"normal", {u.x, u.y, u.z}},
                            {"intensity", point_intensity(s, p / kPiD, "surface")}});
    }

    // Directionnal: a parallel beam along `direction` through the rectangle o + a u + b v whose
    // irradiance is P / (|u| |v|) (the format notes' rule, |u| and |v| in the scene's own units as
    // for a plane source) -> vitrail's `beam` of irradiance P s_i / (|u| |v|) at band i
    // (docs/virtuelium.md, "Units and the mapping rules").
    void directional_source(const XmlElement& s) {
        no_children(s);
        const double p = power(s);
        const Vec3f d = vec(m_path, s, "direction", {0, 0, 0}), o = vec(m_path, s, "o", {0, 0, 0}),
                    u = vec(m_path, s, "u", {0, 0, 0}), v = vec(m_path, s, "v", {0, 0, 0});
        if (!(length(d) > 0)) fail(m_path, s, "the direction is zero");
        auto norm = [&](const char* c) {
            const double x = number(m_path, s, std::string(c) + "x", 0), y = number(m_path, s, std::string(c) + "y", 0),
                         z = number(m_path, s, std::string(c) + "z", 0);
            return std::sqrt(x * x + y * y + z * z);
        };
        const double area = norm("u") * norm("v");
        if (!(area > 0) || !(length(cross(u, v)) > 0)) fail(m_path, s, "u and v span no area");
        if (std::abs(dot(normalize(d), normalize(cross(u, v)))) < 1e-6f)
            fail(m_path, s, "the direction lies in the rectangle's plane: the beam carries no light");
        std::vector<double> e = normalised_spectrum(s);
        for (double& x : e) x *= p / area;
        const float sc = static_cast<float>(m_scale);
        const Vec3f dn = normalize(d);
        m_lights.push_back({{"type", "beam"},
                            {"corner", {o.x * sc, o.y * sc, o.z * sc}},
                            {"u", {u.x * sc, u.y * sc, u.z * sc}},
                            {"v", {v.x * sc, v.y * sc, v.z * sc}},
                            {"direction", {dn.x, dn.y, dn.z}},
                            {"irradiance", write_csv(fmt::format("beam_{}_irradiance", s.line), {"value"}, {e})}});
    }

    // An infinite Plane, placeholder quad p0, p0 + U, p0 + U + V, p0 + V (U, V its u and v after
    // the transforms), becomes the parallelogram of the same plane that contains every point of it
    // within H = 1000 R of c', c' the point of the plane nearest the centre of the scene's other
    // bounds (finite surfaces, plane sources, camera) and R the larger of their half-diagonal, |U| and |V|
    // (scene units). Virtuelium's plane is unbounded for every ray that crosses its octree's box;
    // vitrail's misses what lies beyond 1000 R, at most R/(1000 R) = 1e-3 rad below the horizon
    // seen from inside the scene (docs/virtuelium.md, "Geometry"). Its uvs are Virtuelium's
    // surface coordinate (OM.u/|u|^2, OM.v/|v|^2) of its own u and v, linear in the position.
    static void extend_infinite_plane(TriangleMesh& m, const InfinitePlane& ip, const Bounds3f& scene) {
        const Vec3d p0 = to_d(m.positions[0]), U = to_d(m.positions[1]) - p0, V = to_d(m.positions[3]) - p0;
        const double lu = length(U), lv = length(V), area = length(cross(U, V));
        double r = std::max(lu, lv);
        Vec3d c = p0;
        if (!scene.empty()) {
            c = to_d(scene.center());
            r = std::max(r, 0.5 * static_cast<double>(length(scene.diagonal())));
        }
        // c - p0 = a U + b V + (normal part): the Gram system of U, V.
        const Vec3d d = c - p0;
        const double uu = dot(U, U), vv = dot(V, V), uv = dot(U, V), det = uu * vv - uv * uv;
        const double ac = (dot(d, U) * vv - dot(d, V) * uv) / det, bc = (dot(d, V) * uu - dot(d, U) * uv) / det;
        // The edges along V lie |a - ac| |U| sin(theta) = |a - ac| area / |V| from c'.
        const double h = 1000 * r, da = h * lv / area, db = h * lu / area;
        const Vec3f n = m.normals[0];
        m.positions.clear();
        m.uvs.clear();
        m.normals.assign(4, n);
        for (const auto& [a, b] : {std::pair{ac - da, bc - db}, {ac + da, bc - db}, {ac + da, bc + db}, {ac - da, bc + db}}) {
            const Vec3d p = p0 + U * a + V * b;
            m.positions.push_back(to_vec(p.x, p.y, p.z));
            // OM = a u + b v in the plane's own frame: (a + b u.v/u.u, a u.v/v.v + b).
            const double s = a + b * ip.uv / ip.uu, t = a * ip.uv / ip.vv + b;
            m.uvs.push_back(ip.tile ? Vec2f{static_cast<float>(ip.tile->x * s), static_cast<float>(1 - ip.tile->y * t)}
                                    : Vec2f{static_cast<float>(s), static_cast<float>(t)});
        }
        m.indices = {0, 1, 2, 0, 2, 3};
    }

    // --- output -----------------------------------------------------------------------------
    void add_mesh(TriangleMesh m, const std::string& material, const std::string& name) {
        m_meshes.push_back({std::move(m), material, name, std::nullopt, std::nullopt});
    }

    ImportedScene finish_scene() {
        // Plane sources: the emitting side is the side of u x v the given normal leans to.
        Bounds3f b;
        for (const auto& s : m_meshes)
            if (!s.infinite) b.extend(s.mesh.bounds());
        for (const auto& q : m_pending) {
            const Vec3f w = normalize(cross(q.u, q.v));
            const float c = dot(normalize(q.normal), w);
            Vec3f side = c >= 0 ? w : -w;
            if (std::abs(c) < 1e-3f) {
                const Vec3f centre = q.o + (q.u + q.v) * 0.5f;
                side = b.empty() || dot(b.center() - centre, w) >= 0 ? w : -w;
                note(
                    fmt::format("{}: plane source: the normal lies in the rectangle's plane; vitrail emits about the "
                                "rectangle's normal ({:.3g}, {:.3g}, {:.3g}), toward the scene",
                                q.where, side.x + 0.0f, side.y + 0.0f, side.z + 0.0f));
            } else if (std::abs(c) < 0.9998f) {
                note(
                    fmt::format("{}: plane source: vitrail emits about the rectangle's normal, {:.1f} degrees from "
                                "the given one",
                                q.where, std::acos(std::abs(c)) * 180 / kPiD));
            }
            add_mesh(quad(q.o, q.u, q.v, side), q.material, "plane_source");
        }
        // Infinite planes reach 1000 times the extent of the rest: surfaces, plane sources, camera.
        Bounds3f extent;
        for (const auto& s : m_meshes)
            if (!s.infinite) extent.extend(s.mesh.bounds());
        if (m_eye) extent.extend(*m_eye);
        for (auto& pm : m_meshes)
            if (pm.infinite) extend_infinite_plane(pm.mesh, *pm.infinite, extent);
        Json meshes = Json::array();
        const float s = static_cast<float>(m_scale);
        for (size_t i = 0; i < m_meshes.size(); ++i) {
            auto& [mesh, material, name, nmap, infinite] = m_meshes[i];
            for (auto& p : mesh.positions) p = p * s;
            // Virtuelium's outside is the side the vertex normals point to; vitrail's the side of
            // the winding: turn each triangle to agree with its normals.
            for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
                uint32_t* f = &mesh.indices[t];
                const Vec3f ng =
                    cross(mesh.positions[f[1]] - mesh.positions[f[0]], mesh.positions[f[2]] - mesh.positions[f[0]]);
                if (dot(ng, mesh.normals[f[0]] + mesh.normals[f[1]] + mesh.normals[f[2]]) < 0) std::swap(f[1], f[2]);
            }
            mesh.material.assign(mesh.indices.size() / 3, 0);
            mesh.material_names = {"surface"};
            mesh.name = name;
            const std::string file = fmt::format("meshes/{:03}_{}.obj", i, sanitize(name));
            meshes.push_back({{"file", file}, {"material", material}, {"up", "z"}});
            if (nmap)
                meshes.back()["normal_map"] = {{"file", nmap->file}, {"space", nmap->global ? "object" : "tangent"}};
            m_out.meshes[file] = std::move(mesh);
        }
        if (meshes.empty()) input_error("{}: the scene has no surfaces or sources vitrail can import", m_path);
        m_render["wavelength_range_nm"] = {m_bands.front(), m_bands.back()};
        m_render["observer"] = m_observer;
        for (const auto& [k, v] : m_develop.items()) m_render[k] = v;
        Json& j = m_out.scene;
        j["vitrail"] = 1;
        j["camera"] = m_camera;
        j["render"] = m_render;
        j["materials"] = m_materials;
        j["meshes"] = meshes;
        if (m_environment) {
            Json env = *m_environment;
            if (env.contains("image")) {
                const auto t = m_textures.find(env["image"].get<std::string>());
                if (t == m_textures.end())
                    fail(m_path, *m_environment_element,
                         fmt::format("name=\"{}\": no <texture> of that name", env["image"].get<std::string>()));
                env["image"] = t->second;
            }
            m_lights.push_back(env);
        }
        if (!m_lights.empty()) j["lights"] = m_lights;
        return std::move(m_out);
    }

    GeoState m_geo;  // of the surface geometry being read
    std::map<std::string, std::string> m_textures;  // <texture> name -> absolute image path
    std::map<std::string, NamedMaterial> m_named_materials;
    std::optional<Vec2f> m_uv_tile;  // a Textured material's tiling of that surface's uvs

    std::string m_path;
    const ImportOptions& m_options;
    fs::path m_scene_dir;
    std::vector<double> m_bands;
    double m_scale = 1.0;
    bool m_have_camera = false;
    std::optional<Vec3f> m_eye;  // the camera's origin, scene units
    int m_observer = 2;
    std::optional<Json> m_environment;                  // the <environment>'s light (environment_element)
    std::optional<XmlElement> m_environment_element;   // a Spherical one's element, for its texture's error
    Json m_camera, m_render, m_develop = Json::object(), m_materials = Json::object(), m_lights = Json::array();
    std::map<std::string, Medium> m_media;
    std::map<std::string, std::pair<TriangleMesh, GeoState>> m_library;
    std::vector<PendingQuad> m_pending;
    std::vector<double> m_shape_radiance;  // what the camera sees on the current source's geometry (none: black)
    int m_source_shapes = 0;
    std::vector<PendingMesh> m_meshes;
    ImportedScene m_out;
};

}  // namespace

std::vector<double> plane_source_radiance(double power, double area, const std::vector<double>& s) {
    std::vector<double> r(s.size());
    for (size_t i = 0; i < s.size(); ++i) r[i] = power * s[i] / (kPiD * area);
    return r;
}

bool is_virtuelium_scene(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".xml";
}

ImportedScene import_scene(const std::string& path, const ImportOptions& options) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) input_error("{}: scene file not found", path);
    return Importer(path, options).run();
}

}  // namespace vitrail::io::virtuelium
