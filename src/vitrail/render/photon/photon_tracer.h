#pragma once
// Photon emission and tracing (Jensen 2001, "Realistic Image Synthesis Using Photon Mapping",
// ch. 5): photons leave every light of the scene, bounce with the scene's materials
// (Material::sample, Russian roulette) and are stored at non-specular hits as Photon records.
//
// Emission, per source (photon counts are fixed shares of N proportional to each source's
// power, as Virtuelium does; docs/photon-mapping.md):
//  - a sun (directional, E(λ) W m^-2 nm^-1): aimed at the window openings, i.e. at the
//    triangles whose material lets shadow rays through (thin glass): a triangle T is chosen by
//    its projected area A_T |n_T·ω_sun|, a uniform point on it, a direction in the sun's disk;
//    the photon starts far outside along that line and counts only if T is the first surface it
//    meets (so a line crossing several panes is counted once). Its power is
//    E |n_T·ω| W / |n_T·ω_sun| / n_group with W = Σ_T A_T |n_T·ω_sun|. Without glass: a disk
//    perpendicular to the sun covering the scene's bounding sphere, power E πR² (ω·ω_sun)/n.
//  - area lights: a triangle by power, a uniform point, a cosine direction; power L π A / pick / n.
//  - the environment (radiance L(ω), constant or a sky): through the panes with cosine
//    directions on either side, power 2π A_glass L(ω) / n; without glass, a disk across the
//    bounding sphere with uniform directions, 4π πR² L(ω) / n.
//  - a point light (I(λ) W sr^-1 nm^-1): uniform directions over the sphere, power 4π I / n;
//    a spot: uniform directions in its cone Ω = 2π(1 - cos θ_o), power Ω I falloff(ω) / n.
//  - a parallel beam (E(λ) W m^-2 nm^-1): a uniform point on its rectangle, along the beam,
//    power E A_⊥ / n with A_⊥ the rectangle's cross-section normal to the beam.
// The photon counts n are per wavelength group (photon_map.h): a camera sample looks at one
// group, and so normalises by the photons emitted in that group (docs/photon-mapping.md,
// "Spectral photons and wavelength groups").
//
// Randomness: photon i of pass p draws from KeyedRng stream (seed ^ salt(p), i): the photons of
// a pass are the same whatever the thread count or the split of indices among workers.
#include <cstdint>
#include <span>
#include <vector>

#include "vitrail/geometry/ray.h"
#include "vitrail/render/path_state.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render::photon {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

// Hero-wavelength sample of a wavelength group in pass `pass`: (g + ξ_pass) / (4 G) + q / 4,
// so that the 4 rotated wavelengths of the G groups are 4G evenly spaced, jittered
// wavelengths, and the hero's quarter q = (g + pass / 4) mod 4 rotates (the hero alone
// follows a dispersive refraction).
float group_lambda_u(uint64_t seed, uint32_t pass, int group);

// EmittedPhoton::required_prim of a photon from the bounding disk of a scene with panes: its
// first hit must not be a pane (those lines belong to the pane-aimed photons).
inline constexpr uint32_t kNotThroughGlass = 0xfffffffeu;
// The photon share of those outside lines, relative to the pane-aimed share of the same light.
inline constexpr double kOutsideShare = 0.5;

struct EmittedPhoton {
    bool valid = false;
    geometry::Ray ray;
    SampledSpectrum power{0.0f};
    SampledWavelengths wavelengths;
    uint32_t required_prim = geometry::kInvalidId;  // the first hit must be this primitive (or kNotThroughGlass)
    uint32_t source_prim = geometry::kInvalidId;    // the emitting triangle (self-hit guard)
    int group = 0;
};

// Total area of the scene's non-specular triangles, m^2: where photons are stored (the
// automatic gather radius; render::Backend::non_specular_area_m2).
double non_specular_area_m2(const scene::Scene& scene);

class PhotonEmitter {
public:
    // traced_prims[g]: the global id the traced geometry reports for primitive g of `scene`
    // (empty: g itself; render::Backend::traced_prims), the id a photon aimed at a pane requires
    // of its first hit and the one an emitter's photon never hits again.
    // outside_lines: in a scene with panes, also emit the lines whose first surface is not a
    // pane (kNotThroughGlass). Final gathering turns them off: their direct photons on the
    // outside of a thin wall would be read by an estimate just inside it.
    explicit PhotonEmitter(const scene::Scene& scene, std::span<const uint32_t> traced_prims = {},
                           bool outside_lines = true);

    // First photon index of each source (and the total at the end) for `total` photons.
    std::vector<uint64_t> shares(uint64_t total) const;
    // Photon `index` of pass `pass`; begin = shares(total).
    EmittedPhoton emit(uint32_t pass, uint64_t index, const std::vector<uint64_t>& begin) const;
    EmittedPhoton emit(uint32_t pass, uint64_t index, uint64_t total) const { return emit(pass, index, shares(total)); }

    size_t source_count() const { return m_sources.size(); }
    bool aims_at_glass() const { return !m_glass.empty(); }
    // Total area of the pass-through triangles the sun and sky photons aim at, m^2.
    double glass_area_m2() const { return m_glass_area; }

private:
    enum class Kind { Sun, Area, Environment, Point, Beam };
    struct Source {
        Kind kind = Kind::Sun;
        int index = 0;           // sun, point light or beam index
        double power = 0;        // W (integrated over the wavelength range): for the photon shares
        double weight_sum = 0;   // sun: W = Σ A_T |n_T·ω_sun|
        std::vector<float> cdf;  // sun: over m_glass by projected area
        bool outside = false;    // the lines whose first surface is not a pane (kNotThroughGlass)
    };
    struct GlassTriangle {
        uint32_t mesh, prim, global_prim;
        float area;
        Vec3f normal;
    };
    static uint64_t group_count(uint64_t begin, uint64_t end, int group);
    uint32_t traced_prim(uint32_t g) const { return m_traced_prim.empty() ? g : m_traced_prim[g]; }

    const scene::Scene& m_scene;
    std::span<const uint32_t> m_traced_prim;
    std::vector<Source> m_sources;
    std::vector<GlassTriangle> m_glass;
    std::vector<float> m_glass_area_cdf;
    double m_glass_area = 0;
    Vec3f m_center;
    float m_radius = 1, m_far = 1;
};

struct PhotonTraceOptions {
    uint32_t pass = 0;
    uint64_t photons = 0;
    int max_depth = 8;                                        // scattering vertices per photon path
    uint8_t global_flags = kPhotonCaustic | kPhotonIndirect;  // which photons go to `global`
    bool caustic_map = false;                                 // also store caustic photons in `caustic`
    // `global` keeps only photons at scattering vertices <= this (0: max_depth); final
    // gathering reads them one vertex after the camera's, so it asks for max_depth - 1.
    int global_max_depth = 0;
};

// The photons a pass stores, by map.
struct PhotonStore {
    std::vector<Photon> global, caustic;
};

struct PhotonCounters {
    uint64_t rays = 0;      // segments traced (one per closest-hit answer, whoever answered it)
    uint64_t rejected = 0;  // aimed at a pane but met another surface first
    uint64_t escaped = 0;   // left the scene without a hit
    PhotonCounters& operator+=(const PhotonCounters& o) {
        rays += o.rays;
        rejected += o.rejected;
        escaped += o.escaped;
        return *this;
    }
};

// The photon pass's kernels over PathState records of kind Photon, so that every driver (the
// whole scene in trace_photons, or the domain decomposition's sub-domain queues) traces the
// same photons bit for bit. A photon record carries: power in beta; photon_index() (in the
// pixel and sample fields); required_first_prim() (in branch: the pane it was aimed at;
// kNotThroughGlass: anything but a pane; kInvalidId: any); prev_prim = the surface it left (never hit again by that segment);
// medium = the absorbing dielectric it travels in; depth = scattering vertices so far; flags
// kFlagSpecular / kFlagDiffuse = a specular / non-specular scattering happened,
// kFlagSecondaryDropped; pass; lambda_u = its wavelength group's hero sample.
class PhotonKernels {
public:
    PhotonKernels(const scene::Scene& scene, const PhotonEmitter& emitter, const PhotonTraceOptions& options);

    const PhotonTraceOptions& options() const { return m_opt; }
    const PhotonEmitter& emitter() const { return m_emitter; }
    // Photon `index` of the pass as a record (false: the emitter emits nothing for it).
    bool photon_path(uint64_t index, PathState& out) const;
    // sp: the surface at the closest hit of ps.ray() at distance t_hit (nullptr: none). Stores
    // the photon in `store` and appends the next segment to `next` (or the same segment with
    // t_lo moved past the surface it left, when that surface was hit again).
    void step(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, std::vector<PathState>& next,
              PhotonStore& store, PhotonCounters& c) const;

private:
    const scene::Scene& m_scene;
    const PhotonEmitter& m_emitter;
    PhotonTraceOptions m_opt;
    std::vector<uint64_t> m_begin;
};

struct PhotonTraceResult {
    std::vector<Photon> global, caustic;
    uint64_t shot = 0;      // photons emitted (the normalisation)
    uint64_t rejected = 0;  // aimed at a pane but met another surface first
    uint64_t escaped = 0;   // left the scene without a hit
    uint64_t rays = 0;
    double trace_s = 0;
};

// Traces photons [0, options.photons) of one pass through the whole scene with PhotonKernels
// (oneTBB; the result does not depend on the thread count: the maps sort what is stored).
PhotonTraceResult trace_photons(const scene::Scene& scene, const PhotonKernels& kernels);
PhotonTraceResult trace_photons(const scene::Scene& scene, const PhotonEmitter& emitter,
                                const PhotonTraceOptions& options);

}  // namespace vitrail::render::photon
