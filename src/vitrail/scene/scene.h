#pragma once
// A loaded scene: camera, render settings, materials, meshes in the acceleration structure,
// lights. Built by scene_loader.h from scene JSON (docs/scene-format.md), a bare model, or the
// built-in nave; read-only while rendering (shared by all threads).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vitrail/geometry/accel.h"
#include "vitrail/geometry/mesh.h"
#include "vitrail/scene/camera.h"
#include "vitrail/scene/light.h"
#include "vitrail/scene/material.h"
#include "vitrail/scene/sensors.h"
#include "vitrail/spectral/sampled.h"
#include "vitrail/sun/sun.h"

namespace vitrail::scene {

enum class IntegratorKind { Direct, Path, Photon, Sppm };
const char* to_string(IntegratorKind k);
// "direct", "path", "photon", "sppm"; false for anything else.
bool integrator_from_string(const std::string& name, IntegratorKind& out);

// Photon mapping settings (render/photon/). 0 means "choose automatically".
struct PhotonSettings {
    uint64_t photons = 1000000;     // photons per pass (photon: the whole map)
    float gather_radius_m = 0.0f;   // initial/fixed gather radius; 0: from the scene size
    int knn = 0;                    // k nearest neighbours (0: fixed radius)
    int final_gather_rays = 16;     // photon: final-gathering rays per camera hit
    float caustic_radius_m = 0.0f;  // 0: same as gather radius
    float alpha = 2.0f / 3.0f;      // sppm radius reduction (Hachisuka & Jensen 2009)
    int passes = 0;                 // sppm stopping rules: passes, time, noise (any that is set)
    // Stopping rules of every integrator (direct, path and photon: camera rounds, adaptive
    // per tile with a noise target; docs/architecture.md "Noise and adaptive sampling").
    double time_limit_s = 0.0;
    double noise_target = 0.0;  // relative standard error of the mean image
    int write_every = 0;        // sppm: write an intermediate image every K passes
};

struct RenderSettings {
    int spp = 16;
    IntegratorKind integrator = IntegratorKind::Path;
    int max_depth = 8;  // path vertices after the camera
    uint64_t seed = 0;
    spectral::WavelengthRange wavelengths;  // 360-830 nm by default
    std::optional<float> exposure_ev;       // EV100 for PNG output; unset: auto exposure
    int observer = 2;                       // CIE 1931 2 degree (2) or CIE 1964 10 degree (10)
    // The image's development, as `vitrail render`'s --tonemap, --colorspace, --adaptation and
    // --white-balance (color/develop.h; each option overrides its key); "": not set, the
    // option's default. A file (an RGB profile, an illuminant CSV) is held as resolved.
    std::string tonemap, colorspace, adaptation, white_balance;
    int rr_start_depth = 3;                 // Russian roulette from this depth on
    PhotonSettings photon;
    // "render": {"ambient": {"irradiance": ...}} (direct only; docs/scene-format.md, "Ambient
    // term"): the non-physical ambient term, W m^-2 nm^-1. Unset: none.
    std::optional<spectral::DenseSpectrum> ambient_irradiance;
};

class NormalMap;  // scene/normal_map.h

// One mesh as stored for the renderer (shared with Embree).
struct SceneMesh {
    std::string name;
    std::vector<float> positions;  // 3 floats per vertex, plus padding for Embree
    std::vector<Vec3f> normals;    // per vertex or empty
    std::vector<Vec2f> uvs;        // per vertex or empty
    std::vector<uint32_t> indices;
    std::vector<uint32_t> material;  // per triangle, index into Scene::materials
    uint32_t prim_offset = 0;        // global primitive id of triangle 0
    std::shared_ptr<const NormalMap> normal_map;  // mesh key "normal_map"; null: none
    std::shared_ptr<const geometry::AlphaMask> alpha;  // mesh key "alpha" (a cut-out over uvs); null: none
    size_t vertex_count() const { return (positions.size() - 1) / 3; }
    size_t triangle_count() const { return indices.size() / 3; }
    Vec3f vertex(uint32_t i) const { return {positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]}; }
};

struct SurfacePoint {
    Vec3f p;
    Vec3f ng;  // unit geometric normal (counter-clockwise winding)
    Vec3f ns;  // unit shading normal, on the same side as ng
    Vec2f uv;
    uint32_t material = 0;
    uint32_t global_prim = 0;
    float area = 0;  // of the triangle (light-sampling pdfs)
};

// The surface at barycentrics (u, v) of the triangle (i0, i1, i2) of a vertex array: the one
// computation every holder of geometry uses (the whole scene, or a copy of some of its
// triangles held elsewhere), so that each reproduces the whole scene's shading bit for bit.
// normals and uvs may be null.
// material and global_prim are left for the caller.
SurfacePoint interpolate_surface(const float* positions, const Vec3f* normals, const Vec2f* uvs, uint32_t i0,
                                 uint32_t i1, uint32_t i2, float u, float v);

struct SceneStats {
    size_t triangles = 0;
    size_t vertices = 0;
    size_t degenerate_skipped = 0;
    size_t emissive_triangles = 0;
    int64_t mesh_bytes = 0;  // vertex, index and material arrays
};

class Scene {
public:
    Scene();
    ~Scene();
    Scene(Scene&&) noexcept;
    Scene& operator=(Scene&&) noexcept;

    std::string source;  // file it came from ("built-in nave", a path)
    Camera camera;
    RenderSettings settings;
    std::vector<Material> materials;
    std::vector<SceneMesh> meshes;
    std::vector<SunLight> suns;
    AreaLights area_lights;
    EnvironmentLight environment;
    LocalLights local_lights;  // point lights, spots, parallel beams (light.h)
    Portals portals;  // pass-through (glass) triangles: sky next-event estimation goes through them
    // A "sun" entry (date, hour, place): suns[0] and the sky follow it (set_sun_time()).
    std::optional<sun::SunInput> sun_input;
    bool sun_sky = true;      // the sun entry also lights the sky
    sun::SunState sun_state;  // of the last set_sun_time()
    std::vector<Sensor> sensors;  // scene key "sensors" (scene/sensors.h, analysis/)
    Bounds3f bounds;
    SceneStats stats;
    // The materials' visibility, by index (finalize(); the acceleration structures read it).
    std::vector<geometry::Visibility> material_visibility;

    // Adds a mesh (materials already resolved to indices into `materials`).
    void add_mesh(SceneMesh mesh);
    // Builds the acceleration structure and the light tables; call once after adding meshes.
    void finalize();
    // Recomputes the sun entry's position, spectrum and sky for a time (one frame of a
    // sequence: geometry and acceleration structure are kept).
    void set_sun_time(const sun::CivilTime& time);

    const geometry::Accel& accel() const { return *m_accel; }
    SurfacePoint surface(const geometry::Ray& ray, const geometry::Hit& hit) const;
    // Area and an area-uniform point of a triangle (for light sampling).
    float triangle_area(uint32_t mesh, uint32_t prim) const;
    Vec3f sample_triangle(uint32_t mesh, uint32_t prim, float u1, float u2, Vec3f* normal) const;
    // A reference luminance (cd/m^2) for the film's fixed-point scale: the brightest of a white
    // Lambertian surface under the sun, the emitters and the environment.
    double reference_luminance() const;
    // The light an observer in the scene adapts to (--white-balance auto, color/develop.h): the
    // sun's beam at that hour, else the brightest emitter, else the environment (a sky: its
    // diffuse spectrum), tabulated 360-830 nm; nullopt when the scene has no light.
    std::optional<spectral::PiecewiseLinearSpectrum> dominant_illuminant() const;
    int64_t memory_bytes() const;

private:
    std::unique_ptr<geometry::Accel> m_accel;
};

}  // namespace vitrail::scene
