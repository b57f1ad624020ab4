#pragma once
// Where the geometry is, as the one render driver (render/renderer.h `render`) sees it. The
// driver owns the film, the statistics, the integrator, progress and the stopping rules; a
// backend only runs passes of records over its geometry. Exactly two implement it:
//  - render::SceneBackend (render/scene_backend.h): the whole scene, oneTBB over image tiles;
//  - ddm::DomainBackend (ddm/domain_backend.h): the sub-domains of the domain decomposition
//    (threads, out of core, MPI ranks).
// render/ never includes ddm/. Every figure the driver reads from a backend is exact (counts,
// integer film sums), so both give the same image bit for bit (docs/architecture.md).
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "vitrail/core/error.h"
#include "vitrail/render/film.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/noise.h"
#include "vitrail/render/path_state.h"
#include "vitrail/render/photon/map_kernels.h"
#include "vitrail/render/photon/photon_tracer.h"
#include "vitrail/render/stats.h"

namespace vitrail::render {

// The samples of an adaptive camera pass (render/noise.h): pass sample s of a pixel of tile t
// (tiles of kNoiseTile pixels, tiles_x a row) is the pixel's sample first[t] + s, taken when
// s < count[t].
struct TileSamples {
    int tiles_x = 0;
    std::vector<uint32_t> first, count;
};

// The kernels a pass runs; the record's kind picks among them (step_record, the one place
// where that is decided).
struct RecordKernels {
    const Kernels* camera = nullptr;                 // camera paths, continuations, shadow rays
    const photon::MapKernels* maps = nullptr;        // photon mapping: map reads and gathering
    const photon::PhotonKernels* photons = nullptr;  // a photon pass
    const TileSamples* tiles = nullptr;              // an adaptive pass (nullptr: every pixel alike)

    // Camera sample `sample` of pixel (x, y) (under photon mapping with the pass's wavelengths).
    PathState camera_path(uint32_t x, uint32_t y, uint32_t sample) const {
        return maps ? maps->camera_path(x, y, sample) : camera->camera_path(x, y, sample);
    }
    // The pixel's sample index of the pass's sample s (camera_pass: sample_begin + i), or false
    // when an adaptive pass does not take it.
    bool sample_index(uint32_t x, uint32_t y, uint32_t s, uint32_t& index) const {
        if (!tiles) {
            index = s;
            return true;
        }
        const size_t t = size_t(y / kNoiseTile) * size_t(tiles->tiles_x) + x / kNoiseTile;
        index = tiles->first[t] + s;
        return s < tiles->count[t];
    }
    // Pass sample s of pixel (x, y) (sample_index, then camera_path) into ps, or false when it
    // is not traced: an adaptive pass does not take it, or the camera has no ray there (outside a
    // fisheye's circle, scene::Camera::ray). Such a path starts black (Kernels::camera_path: beta
    // 0, every other camera path starts at 1) and could only deposit black, which the film never
    // receives (Kernels::deposit): skipping it leaves the image bit for bit as it was.
    bool camera_sample(uint32_t x, uint32_t y, uint32_t s, PathState& ps) const {
        uint32_t index = 0;
        if (!sample_index(x, y, s, index)) return false;
        ps = camera_path(x, y, index);
        return ps.beta[0] != 0.0f;
    }
};

// Where a step's output goes.
struct StepOutput {
    std::vector<PathState>& shadows;
    std::vector<PathState>& next;
    KernelCounters& kernel_counters;
    photon::MapCounters& map_counters;
    photon::PhotonCounters& photon_counters;
    photon::PhotonStore* photon_store = nullptr;  // photon passes: where the photons land
};

// The closest hit of a camera, gathering or photon segment (sp = nullptr: none): the kernels of
// its kind. `maps`: the photon maps of where the hit is (unused for a miss). A switch, not an
// indirect call, on the hot path.
inline void step_record(const RecordKernels& k, const PathState& ps, const scene::SurfacePoint* sp, float t_hit,
                        const photon::MapSet& maps, StepOutput& out) {
    if (ps.kind == static_cast<uint8_t>(RayKind::Photon))
        k.photons->step(ps, sp, t_hit, out.next, *out.photon_store, out.photon_counters);
    else if (k.maps)
        k.maps->step(ps, sp, t_hit, maps, out.shadows, out.next, out.kernel_counters, out.map_counters);
    else
        k.camera->shade(ps, sp, t_hit, out.shadows, out.next, out.kernel_counters);
}

// What a photon pass left behind (summed over whoever traced it).
struct PassPhotons {
    uint64_t stored_global = 0, stored_caustic = 0, rejected = 0, rays = 0;
    double trace_s = 0;
};

// Fraction of a pass done, and the rays traced in it so far.
using PassProgress = std::function<void(double fraction, uint64_t rays)>;

// At most this many samples in all in a render's first camera round (render::round_samples):
// interruption and checkpoints happen between rounds.
inline constexpr int64_t kRoundSampleBudget = int64_t(1) << 20;

class Backend {
public:
    virtual ~Backend() = default;

    // Camera samples [sample_begin, sample_begin + samples) of every pixel through `kernels`
    // (camera, and maps under photon mapping) into their film (an adaptive pass, kernels.tiles:
    // those RecordKernels::sample_index takes); progress from time to time.
    virtual void camera_pass(const RecordKernels& kernels, int sample_begin, int samples,
                             const PassProgress& progress) = 0;
    // Kernel and map counters of every camera pass so far (MPI: summed over the ranks).
    virtual void counters(KernelCounters& kernels, photon::MapCounters& maps) = 0;

    // Photon mapping's figures of the whole scene, which the driver's scene may hold only part of
    // (ddm::DomainBackend, docs/ddm.md "Photon mapping"): the total area of the non-specular
    // triangles, m^2 (the automatic gather radius) ...
    virtual double non_specular_area_m2() const = 0;
    // ... and traced_prims()[g], the global id the traced geometry reports for primitive g of the
    // driver's scene (empty: g itself), for photons aimed at a pane or leaving an emitter
    // (photon::PhotonEmitter).
    virtual std::span<const uint32_t> traced_prims() const { return {}; }

    // Photon mapping: traces one pass's photons and keeps what they store (replacing the last).
    virtual PassPhotons trace_photons(const photon::PhotonKernels& kernels) = 0;
    // Distinct cubes of side s (a grid aligned on the origin) the kept photons occupy.
    virtual uint64_t occupied_cells(bool caustic, float s) = 0;
    // Builds the maps of the kept photons for queries of radius up to `map.halo_m()`.
    virtual void build_maps(const photon::MapSettings& map) = 0;
    virtual uint64_t map_bytes() = 0;
    // --save-photons / --load-photons (render/photon/photon_file.h): copies of the photons the
    // last trace_photons kept, and photons kept in their place as if traced. Only the whole scene
    // (SceneBackend) holds every photon in one process; others refuse (InputError).
    virtual void kept_photons(std::vector<photon::Photon>&, std::vector<photon::Photon>&) const {
        input_error("--save-photons: not with a domain decomposition (--domains, a partition folder, MPI)");
    }
    virtual void keep_photons(std::vector<photon::Photon>, std::vector<photon::Photon>) {
        input_error("--load-photons: not with a domain decomposition (--domains, a partition folder, MPI)");
    }

    // A film everyone sees whole (MPI: every rank's film becomes the sum over the ranks).
    virtual void share_film(Film&) {}
    // Whether to stop, as decided by the first process (MPI: rank 0's decision for all).
    virtual bool agree(bool stop) { return stop; }
    // A count as decided by the first process (MPI: rank 0's value for all), e.g. the samples of
    // the next camera round, which the driver sizes by its own clock.
    virtual int64_t agree_count(int64_t n) { return n; }
    // The first camera round (render::round_samples; later ones are sized by their measured
    // time) has at most kRoundSampleBudget samples in all; when rounds_are_costly() (out of
    // core, ddm::DomainBackend under a memory budget: each round ends in a tail of loads,
    // docs/ddm.md "Rounds out of core") as many as that allows, up to spp.
    virtual bool rounds_are_costly() const { return false; }
    // Whether this process writes the image (MPI: rank 0 only).
    virtual bool writes_image() const { return true; }
    // Worker threads the passes use.
    virtual int threads() const = 0;
    // The backend's own figures, added at the end of a render (ddm: stats.extra["ddm"]).
    virtual void finish_stats(RenderStats&) {}
    // Runs the whole render. Under MPI an exception that only this rank sees is printed by it
    // and ends the job (docs/ddm.md, "Errors under MPI"): the other ranks may be waiting in a
    // collective this one will never enter.
    virtual void guard(const std::function<void()>& render) { render(); }
};

}  // namespace vitrail::render
