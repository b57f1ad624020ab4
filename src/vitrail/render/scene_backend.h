#pragma once
// The whole scene as a render backend (render/backend.h): oneTBB work-sharing over image tiles;
// inside a tile the kernels run as a wavefront over batches of path states (generate ->
// intersect -> kernels of each record's kind -> shadow rays and continuations). Photons are
// traced by photon::trace_photons into one global and one caustic map. The film's fixed-point
// atomics make the image independent of the thread count and the schedule.
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "vitrail/render/backend.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/renderer.h"

namespace vitrail::render {

class SceneBackend final : public Backend {
public:
    // Reads options.threads, tile_size and the ray recorders (benchmarks).
    SceneBackend(const scene::Scene& scene, const RenderOptions& options);

    void camera_pass(const RecordKernels& kernels, int sample_begin, int samples,
                     const PassProgress& progress) override;
    void counters(KernelCounters& kernels, photon::MapCounters& maps) override;
    // The whole scene's (photon::non_specular_area_m2); its primitive ids are the traced ones.
    double non_specular_area_m2() const override;
    PassPhotons trace_photons(const photon::PhotonKernels& kernels) override;
    uint64_t occupied_cells(bool caustic, float s) override;
    void build_maps(const photon::MapSettings& map) override;
    uint64_t map_bytes() override;
    void kept_photons(std::vector<photon::Photon>& global, std::vector<photon::Photon>& caustic) const override;
    void keep_photons(std::vector<photon::Photon> global, std::vector<photon::Photon> caustic) override;
    int threads() const override { return m_threads; }

    // One thread's scratch: the records of the wavefront, its rays and hits, its counters.
    struct Scratch {
        std::vector<PathState> paths, next, shadows;
        std::vector<geometry::Ray> rays;
        std::vector<geometry::Hit> hits;
        KernelCounters kernel_counters;
        photon::MapCounters map_counters;
        photon::PhotonCounters photon_counters;  // unused: photons are traced by trace_photons
    };

private:
    void run_tile(const RecordKernels& kernels, const photon::MapSet& maps, int x0, int y0, int x1, int y1,
                  int sample_begin, int samples, Scratch& s);
    void trace_wavefront(const RecordKernels& kernels, const photon::MapSet& maps, Scratch& s);
    void trace_shadows(const Kernels& kernels, Scratch& s);

    const scene::Scene& m_scene;
    const RenderOptions& m_opt;
    int m_threads = 1;
    std::vector<photon::Photon> m_global, m_caustic;
    photon::PhotonMap m_global_map, m_caustic_map;
    tbb::enumerable_thread_specific<Scratch> m_scratch;
};

}  // namespace vitrail::render
