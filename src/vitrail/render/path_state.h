#pragma once
// The state of one path segment: a plain, trivially copyable record that the integrators queue,
// and that the domain decomposition hands, byte for byte, to the owner of the next sub-domain
// (docs/ddm.md). Nothing in it points anywhere: a record resumes on any thread, process or rank.
// Some fields are named for camera paths but mean something else in other kinds of record; the
// accessors below say what (photon index, required first primitive, the two light pdfs).
#include <cstdint>
#include <type_traits>

#include "vitrail/core/math.h"
#include "vitrail/core/rng.h"
#include "vitrail/geometry/ray.h"
#include "vitrail/spectral/sampled.h"

namespace vitrail::render {

enum class RayKind : uint8_t {
    Camera = 0,  // a camera path's next segment (throughput in beta)
    Shadow = 1,  // next-event estimation: beta is the unoccluded, un-MIS-weighted contribution
    Photon = 2,  // a photon path's next segment (photon mapping: power in beta; see photon_tracer.h)
    Gather = 3,  // a final-gathering ray of the photon integrator (weight in beta)
};

enum PathFlags : uint8_t {
    kFlagSpecular = 1,          // the last scattering was specular (or the ray leaves the camera)
    kFlagSecondaryDropped = 2,  // dispersion: only the hero wavelength is carried
    kFlagCaustic = 4,           // reserved: light path specular so far
    kFlagNoMis = 8,             // direct integrator: emitters found by this ray count fully
    kFlagSkyShadow = 16,        // Shadow toward the sky: beta is f*Le*cos, divided at arrival by light_pdf,
                                // the one-sample MIS pdf of dome and portal sampling (grows past each pane)
    kFlagDiffuse = 32,          // Photon: a non-specular scattering happened (later photons are indirect)
    kFlagPhotonEntry = 64,      // Photon: it entered through the pane it was aimed at, a sheet passed, not a
                                // scattering vertex (not counted toward max_depth; docs/photon-mapping.md)
    kFlagCameraChain = 128,     // Camera: no non-specular vertex yet (the ray sees what the camera
                                // sees: geometry::Visibility, Ray::from_camera)
};

struct PathState {
    Vec3f org;   // never moved while the segment is traced (docs/ddm.md)
    Vec3f dir;   // unit
    float t_lo;  // current search interval [t_lo, t_hi)
    float t_hi;
    float beta[4];       // throughput (Camera) or contribution (Shadow) at the 4 wavelengths
    uint32_t pixel;      // y * width + x (Photon: low half of photon_index())
    uint32_t sample;     // sample index within the pixel (Photon: high half of photon_index())
    uint32_t branch;     // path-branch id (0 for the camera path; Photon: required_first_prim())
    uint32_t prev_prim;  // global id of the primitive the segment left (kInvalidId: camera)
    float lambda_u;      // hero-wavelength sample in [0,1)
    float bsdf_pdf;      // solid-angle pdf with which BSDF sampling makes this direction (MIS)
    float light_pdf;     // Shadow: light_sample_pdf(); Camera: portal_pdf()
    uint16_t medium;     // material id of the dielectric the ray travels inside (kNoMedium: none)
    uint16_t sd;         // destination sub-domain
    uint8_t depth;       // scattering vertices so far
    uint8_t kind;        // RayKind
    uint8_t flags;       // PathFlags
    uint8_t hops;        // interface crossings in this segment
    uint32_t pass;       // rendering pass (progressive methods)
    float t_route;       // domain decomposition: the exact t at which the segment entered its sub-domain
    float seg_dist;      // distance from the last scattering vertex, through pass-through sheets

    // A camera record still on the camera's chain (kFlagCameraChain): it sees what the camera sees.
    bool from_camera() const {
        return kind == static_cast<uint8_t>(RayKind::Camera) && (flags & kFlagCameraChain) != 0;
    }
    geometry::Ray ray() const { return {org, dir, t_lo, t_hi, from_camera()}; }

    // Shadow: the solid-angle pdf of the light sample (0: a delta light, no MIS); toward the sky
    // (kFlagSkyShadow) the one-sample MIS pdf of dome and portal sampling, grown past each pane.
    float light_sample_pdf() const { return light_pdf; }
    void set_light_sample_pdf(float pdf) { light_pdf = pdf; }
    // Shadow: panes at t below it have been crossed (Kernels::cross_panes); starts at t_lo
    // (kept in seg_dist, which a shadow record does not use otherwise).
    float pane_cursor() const { return seg_dist; }
    void set_pane_cursor(float t) { seg_dist = t; }
    // Camera: the pdf with which portal sampling of the sky makes this direction, summed over
    // the sheets passed straight through since the last scattering vertex.
    float portal_pdf() const { return light_pdf; }
    void set_portal_pdf(float pdf) { light_pdf = pdf; }
    // Photon: its index in the pass (the random stream and the photon's key).
    uint64_t photon_index() const { return uint64_t(pixel) | (uint64_t(sample) << 32); }
    void set_photon_index(uint64_t index) {
        pixel = static_cast<uint32_t>(index);
        sample = static_cast<uint32_t>(index >> 32);
    }
    // Photon: the primitive its first segment must hit (the pane it was aimed at; kInvalidId: any).
    uint32_t required_first_prim() const { return branch; }
    void set_required_first_prim(uint32_t prim) { branch = prim; }
    spectral::SampledSpectrum throughput() const {
        spectral::SampledSpectrum s;
        for (int i = 0; i < 4; ++i) s[i] = beta[i];
        return s;
    }
    void set_throughput(const spectral::SampledSpectrum& s) {
        for (int i = 0; i < 4; ++i) beta[i] = s[i];
    }
    spectral::SampledWavelengths wavelengths(const spectral::WavelengthRange& range) const {
        auto w = spectral::SampledWavelengths::sample(lambda_u, range);
        if (flags & kFlagSecondaryDropped) w.terminate_secondary();
        return w;
    }
};

inline constexpr uint16_t kNoMedium = 0xffffu;

static_assert(std::is_trivially_copyable_v<PathState>);
static_assert(sizeof(PathState) == 96, "the hand-over record is 96 bytes");
static_assert(spectral::kSpectrumSamples == 4);

// The random stream of a camera sample: pixel and sample index, folded with the seed.
inline uint64_t sample_stream(uint64_t seed, uint32_t pixel, uint32_t sample, uint32_t branch) {
    return KeyedRng::make_stream(seed, (static_cast<uint64_t>(pixel) << 32) | sample, branch);
}
// u in [0,1) for (stream, dimension): the only source of randomness of the integrators.
inline float sample_1d(uint64_t stream, uint32_t dim) { return to_unit_float(hash_combine(stream, dim)); }

}  // namespace vitrail::render
