#include "vitrail/render/scene_backend.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <mutex>

namespace vitrail::render {

namespace {
// Serialises the benchmarks' ray recorders (RenderOptions::record_rays).
std::mutex g_record_mutex;
}  // namespace

SceneBackend::SceneBackend(const scene::Scene& scene, const RenderOptions& opt)
    : m_scene(scene), m_opt(opt), m_threads(opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency()) {}

// Traces the records in s.paths against the whole scene until none is left: each wavefront is
// intersected as one batch, each record handed to its kernels with its hit, then the
// wavefront's shadow rays are traced. The first wavefront is a tile's primary rays: a coherent
// stream (geometry::Accel::Coherence).
void SceneBackend::trace_wavefront(const RecordKernels& k, const photon::MapSet& maps, Scratch& s) {
    StepOutput out{s.shadows, s.next, s.kernel_counters, s.map_counters, s.photon_counters};
    using geometry::Accel;
    for (auto coherence = Accel::Coherence::Coherent; !s.paths.empty(); coherence = Accel::Coherence::Incoherent) {
        s.rays.resize(s.paths.size());
        s.hits.resize(s.paths.size());
        for (size_t i = 0; i < s.paths.size(); ++i) s.rays[i] = s.paths[i].ray();
        if (m_opt.record_rays) {
            std::lock_guard<std::mutex> lock(g_record_mutex);
            m_opt.record_rays->insert(m_opt.record_rays->end(), s.rays.begin(), s.rays.end());
        }
        m_scene.accel().intersect(s.rays, s.hits, coherence);
        s.next.clear();
        s.shadows.clear();
        for (size_t i = 0; i < s.paths.size(); ++i) {
            const geometry::Hit& h = s.hits[i];
            if (!h.valid()) {
                step_record(k, s.paths[i], nullptr, 0.0f, maps, out);
                continue;
            }
            const scene::SurfacePoint sp = m_scene.surface(s.rays[i], h);
            step_record(k, s.paths[i], &sp, h.t, maps, out);
        }
        trace_shadows(*k.camera, s);
        std::swap(s.paths, s.next);
    }
}

// Traces the wavefront's shadow rays: each is one occlusion query through the thin panes on
// its way (Kernels::cross_panes); it arrives (deposits) or is blocked.
void SceneBackend::trace_shadows(const Kernels& k, Scratch& s) {
    const auto& accel = m_scene.accel();
    KernelCounters& c = s.kernel_counters;
    c.shadow_rays += s.shadows.size();
    if (m_opt.record_shadow_rays) {
        std::lock_guard<std::mutex> lock(g_record_mutex);
        for (const auto& ps : s.shadows) m_opt.record_shadow_rays->push_back(ps.ray());
    }
    if (!k.scene_has_pass_through()) {
        for (const auto& ps : s.shadows)
            if (!accel.occluded(ps.ray())) k.shadow_arrive(ps, c);
        return;
    }
    geometry::ShadowHits hits;
    for (PathState& ps : s.shadows) {
        const geometry::Ray ray = ps.ray();
        const auto surface_of = [&](const geometry::Hit& h) { return m_scene.surface(ray, h); };
        bool arrives = true;
        do {  // again only when the ray crosses more than ShadowHits::kMaxPanes panes
            accel.shadow(ray, ps.pane_cursor(), kInfinity, k.pane_materials(), hits);
            if (hits.blocked || !k.cross_panes(ps, hits, surface_of)) {
                arrives = false;
                break;
            }
        } while (hits.more);
        if (arrives) k.shadow_arrive(ps, c);
    }
}

void SceneBackend::run_tile(const RecordKernels& k, const photon::MapSet& maps, int x0, int y0, int x1, int y1,
                            int sample_begin, int samples, Scratch& s) {
    s.paths.clear();
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int i = 0; i < samples; ++i) {
                PathState ps;
                if (k.camera_sample(static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                                    static_cast<uint32_t>(sample_begin + i), ps))
                    s.paths.push_back(ps);
            }
    s.kernel_counters.camera_rays += s.paths.size();
    trace_wavefront(k, maps, s);
}

void SceneBackend::camera_pass(const RecordKernels& k, int sample_begin, int samples, const PassProgress& progress) {
    const photon::MapSet maps{m_global_map.empty() ? nullptr : &m_global_map,
                              m_caustic_map.empty() ? nullptr : &m_caustic_map};
    const auto& cam = m_scene.camera;
    const int ts = std::max(1, m_opt.tile_size);
    const int tiles_x = (cam.width + ts - 1) / ts, tiles_y = (cam.height + ts - 1) / ts;
    const int tiles = tiles_x * tiles_y;
    // Bound a batch's memory: at most 64 samples per pixel at once.
    const int spp_chunk = std::max(1, std::min(samples, 64));
    const int chunks = (samples + spp_chunk - 1) / spp_chunk;
    const int work_items = tiles * chunks;
    std::atomic<int> done{0};
    std::atomic<uint64_t> rays{0};
    std::mutex progress_mutex;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, work_items, 1),
        [&](const tbb::blocked_range<int>& r) {
            Scratch& s = m_scratch.local();
            for (int item = r.begin(); item != r.end(); ++item) {
                const int tile = item % tiles, chunk = item / tiles;
                const int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
                const int s0 = chunk * spp_chunk, s1 = std::min(s0 + spp_chunk, samples);
                const uint64_t before = s.kernel_counters.rays() + s.map_counters.gather_rays;
                run_tile(k, maps, x0, y0, std::min(x0 + ts, cam.width), std::min(y0 + ts, cam.height),
                         sample_begin + s0, s1 - s0, s);
                rays += s.kernel_counters.rays() + s.map_counters.gather_rays - before;
                const int d = ++done;
                if (!progress) continue;
                std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
                if (lock.owns_lock()) progress(double(d) / work_items, rays.load());
            }
        },
        tbb::simple_partitioner());
}

double SceneBackend::non_specular_area_m2() const { return photon::non_specular_area_m2(m_scene); }

void SceneBackend::counters(KernelCounters& k, photon::MapCounters& m) {
    k = {};
    m = {};
    for (const auto& s : m_scratch) {
        k += s.kernel_counters;
        m += s.map_counters;
    }
}

PassPhotons SceneBackend::trace_photons(const photon::PhotonKernels& kernels) {
    photon::PhotonTraceResult tr = photon::trace_photons(m_scene, kernels);
    m_global = std::move(tr.global);
    m_caustic = std::move(tr.caustic);
    return {m_global.size(), m_caustic.size(), tr.rejected, tr.rays, tr.trace_s};
}

uint64_t SceneBackend::occupied_cells(bool caustic, float s) {
    std::vector<uint64_t> keys;
    photon::append_cell_keys(caustic ? m_caustic : m_global, s, keys);
    std::sort(keys.begin(), keys.end());
    return static_cast<uint64_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

void SceneBackend::build_maps(const photon::MapSettings& m) {
    m_global_map = photon::PhotonMap(std::move(m_global), m.global_radius, m.knn);
    m_caustic_map =
        photon::PhotonMap(m.caustic ? std::move(m_caustic) : std::vector<photon::Photon>{}, m.caustic_radius, m.knn);
    m_global.clear();
    m_caustic.clear();
}

void SceneBackend::kept_photons(std::vector<photon::Photon>& global, std::vector<photon::Photon>& caustic) const {
    global = m_global;
    caustic = m_caustic;
}

void SceneBackend::keep_photons(std::vector<photon::Photon> global, std::vector<photon::Photon> caustic) {
    m_global = std::move(global);
    m_caustic = std::move(caustic);
}

uint64_t SceneBackend::map_bytes() { return m_global_map.memory_bytes() + m_caustic_map.memory_bytes(); }

}  // namespace vitrail::render
