#pragma once
// The engine of the decomposed renderer (internal to src/vitrail/ddm): one run traces one pass
// of the render driver (render/renderer.h) over the sub-domains this process owns. Its parts,
// one file each:
//  - engine_queues.cpp: per-sub-domain queues of PathState records, spill files, outboxes for
//    other ranks, the merge of a worker's output and counters;
//  - engine_trace.cpp: work items, batches traced in one sub-model, the kernels at a hit
//    (render::step_record), hand-over to the next sub-domain;
//  - engine_workers.cpp: the run and its worker threads, progress, CPU counters;
//  - engine_loader.cpp: the out-of-core loader thread, sweep order, eviction.
// Driven by DomainBackend (domain_backend.cpp) through a Comm: one process, or MPI rounds
// (mpi_transport.cpp).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/owners.h"
#include "vitrail/ddm/route.h"
#include "vitrail/render/backend.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/map_kernels.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::ddm::detail {
namespace fs = std::filesystem;
using render::PathState;
using render::RayKind;

// The routing parameter: the exact float t at which the segment entered its current
// sub-domain (PathState::t_route; handed over, never recomputed: docs/ddm.md).
inline float t_route(const PathState& ps) { return ps.t_route; }
inline void set_t_route(PathState& ps, float t) { ps.t_route = t; }

// DdmOptions::emulated_disk_mib_s (benchmarks, tests): the seconds a read of `bytes` lasts on
// the emulated disk (0: none), and the wait that holds a read begun at t0 (render::now_s) until
// then; the loader's loads and the in-core reads of a partition folder alike.
inline double emulated_read_s(const DdmOptions& opt, double bytes) {
    return opt.emulated_disk_mib_s > 0 ? bytes / (opt.emulated_disk_mib_s * 1048576.0) : 0.0;
}
void hold_emulated_read(const DdmOptions& opt, double bytes, double t0);

inline double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

struct SdQueue {
    std::vector<std::vector<PathState>> chunks;
    size_t mem = 0;
    std::FILE* spill = nullptr;
    uint64_t spill_written = 0, spill_read = 0;  // records
    size_t pending() const { return mem + static_cast<size_t>(spill_written - spill_read); }
};

enum class SlotState { Absent, Loading, Resident };

struct Slot {
    std::unique_ptr<SubModel> owned;
    const SubModel* model = nullptr;
    SlotState state = SlotState::Absent;
    int in_flight = 0;
    uint64_t last_use = 0;
    int64_t bytes = 0;
    bool checked = false;  // its file's checksum verified at a load of this run (reloads skip it)
};

// What one run of the engine traces besides its kernels (render::RecordKernels: camera paths
// with the kernels of the integrator, photon mapping's map reads, or the photons of a pass).
struct PassConfig {
    std::vector<render::photon::MapSet> sd_maps;  // photon mapping: per sub-domain (own photons and ghosts)
    int sample_begin = 0, samples = 0;            // camera samples of each pixel (0: settings.spp)
    uint64_t photons_per_item = 4096;
    int item_stride = 1;  // > 1: a pilot run traces every item_stride-th work item only
    render::PassProgress progress;  // fraction of the run done, BVH queries so far
};

struct Local {
    std::vector<std::vector<PathState>> out;         // per destination sub-domain
    std::vector<render::photon::PhotonStore> store;  // photons stored, per sub-domain where they landed
    render::photon::PhotonCounters pc;
    render::photon::MapCounters mc;
    std::vector<PathState> cur, next_local, primary, cam, sh, shadows, next;
    std::vector<geometry::Ray> rays;
    std::vector<geometry::Hit> hits;
    std::vector<float> t_exit;
    render::KernelCounters kc;
    uint64_t created = 0, retired = 0, handovers = 0, queries = 0, stuck = 0;
    std::vector<uint64_t> queries_per_sd;
    std::vector<uint64_t> handover_matrix;  // from * K + to (K <= 64)
    int64_t live_delta() const { return static_cast<int64_t>(created) - static_cast<int64_t>(retired); }
};

class Run {
public:
    Run(const scene::Scene& scene, const Directory& dir, const DdmOptions& opt, const render::RecordKernels& kernels,
        PassConfig cfg = {})
        : m_scene(scene),
          m_dir(dir),
          m_opt(opt),
          m_cfg(std::move(cfg)),
          m_kernels(kernels),
          m_domains(dir.domains),
          m_queues(m_domains),
          m_slots(m_domains),
          m_store(m_domains) {
        const auto& cam = scene.camera;
        m_tiles_x = (cam.width + kTile - 1) / kTile;
        m_tiles_y = (cam.height + kTile - 1) / kTile;
        m_samples = m_cfg.samples > 0 ? m_cfg.samples : scene.settings.spp;
        m_spp_chunk = std::max(1, std::min(m_samples, 64));
        m_chunks = (m_samples + m_spp_chunk - 1) / m_spp_chunk;
        m_items = m_tiles_x * m_tiles_y * m_chunks;
        if (m_kernels.photons) {
            const uint64_t n = m_kernels.photons->options().photons,
                           per = std::max<uint64_t>(1, m_cfg.photons_per_item);
            m_items = static_cast<int>((n + per - 1) / per);
        }
        if (m_cfg.item_stride > 1) m_items = (m_items + m_cfg.item_stride - 1) / m_cfg.item_stride;
        if (m_kernels.maps && m_cfg.sd_maps.size() != static_cast<size_t>(m_domains))
            throw std::logic_error("Run: one map set per sub-domain");
        m_pass_through = m_kernels.camera && m_kernels.camera->scene_has_pass_through();
        m_counters.queries_per_sd.assign(m_domains, 0);
    }
    ~Run() {
        if (!m_pool.empty()) {  // an asynchronous run left by an exception: end its threads
            {
                std::lock_guard<std::mutex> lk(m_mutex);
                m_finished = m_done = true;
            }
            m_cv.notify_all();
            m_loader_cv.notify_all();
            for (auto& th : m_pool) th.join();
            if (m_loader.joinable()) m_loader.join();
        }
        for (auto& q : m_queues)
            if (q.spill) std::fclose(q.spill);
    }

    void set_resident(int sd, const SubModel* m, int64_t bytes);
    void enable_loading(const fs::path& folder, int64_t budget, const fs::path& spill_dir, size_t queue_cap);
    // Out of core: a sub-model an earlier run of the same render loaded, resident from the
    // start (after enable_loading; false, and the model is dropped, when it does not fit).
    bool adopt(int sd, std::unique_ptr<SubModel> m);
    // The sub-models this run loaded and holds at its end (for the next run), by sub-domain.
    std::vector<std::unique_ptr<SubModel>> release_loaded();

    // Round mode (MPI, bulk-synchronous): this engine owns the sub-domains k with
    // owners.owns(k, rank) (the session's owner map, ddm/owners.h) and generates the work
    // items with item % ranks == rank; records for other ranks' sub-domains collect in
    // outboxes (a split sub-domain's: by OwnerMap::pick), taken by outgoing() between rounds.
    void set_ranks(int rank, int ranks, OwnerMap owners);
    bool owns(int sd) const { return !m_round_mode || m_owners.owns(sd, m_rank); }
    // One round: trace until every owned queue is empty and this rank's generation is done.
    void run_round(int threads);
    std::vector<std::vector<PathState>>& outgoing() { return m_remote; }
    void receive(std::vector<PathState>&& rays);
    bool generation_left() const { return m_next_item < m_items; }

    // Asynchronous mode (MPI, ddm/mpi_transport.cpp; docs/ddm.md "Asynchronous exchange"): the
    // workers trace while the calling thread exchanges records with the other ranks; a worker
    // with no work waits instead of ending, until stop_async (the job's termination detected).
    // The calls in between are thread-safe.
    void start_async(int threads);
    // Ends the workers; rethrows a worker's error.
    void stop_async();
    // Moves every outbox holding at least min_records records into into[rank] (appended).
    void take_outgoing(std::vector<std::vector<PathState>>& into, size_t min_records);
    void receive_async(std::vector<PathState>&& rays);
    // No work here: generation done, no record on this engine, the outboxes empty.
    bool idle();
    bool failed();
    // Waits until a worker signals (an outbox filled, this engine ran out of work) or `seconds`.
    void wait_activity(double seconds);
    const DdmOptions& options() const { return m_opt; }

    void run(int threads);

    const render::KernelCounters& kernel_counters() const { return m_kc; }
    const render::photon::PhotonCounters& photon_counters() const { return m_pc; }
    const render::photon::MapCounters& map_counters() const { return m_mc; }
    // The photons stored by a photon pass, by the sub-domain where they landed.
    std::vector<render::photon::PhotonStore>& photon_stores() { return m_store; }
    const scene::Scene& scene() const { return m_scene; }
    DdmCounters& counters() { return m_counters; }
    int64_t live() const { return m_live; }

private:
    static constexpr int kTile = 16;

    // ---- queues (called with the mutex held) ----
    void push(int sd, std::vector<PathState>&& rays);

    void pop(int sd, std::vector<PathState>& out);

    int pick();

    void flush(Local& local);

    // ---- tracing (no lock) ----
    void retire_escaped(PathState& ps, Local& local);

    // The closest hit of a camera, photon or gathering segment in sub-domain k (sp = nullptr,
    // k = -1: it left the scene): the kernels of its kind, then its new segments start from k.
    void closest_hit(const PathState& ps, const scene::SurfacePoint* sp, float t, int sd, Local& local);

    void dispatch(PathState& ps, int from, Local& local);

    // A new segment (camera ray, continuation, shadow ray) starts routing at its t_lo.
    void start(PathState ps, int from, Local& local);

    // No accepted hit in sub-domain `from`: on to the next one from the exact t_exit.
    void onward(PathState ps, float t_exit, int from, Local& local);

    // A work item: photon indices [i0, i1), or a tile's pixels [x0, x1) x [y0, y1) and samples
    // [s0, s1) (offset by the run's first sample).
    struct Item {
        uint64_t i0 = 0, i1 = 0;
        int x0 = 0, y0 = 0, x1 = 0, y1 = 0, s0 = 0, s1 = 0;
        uint64_t records() const { return i1 - i0 + uint64_t(x1 - x0) * (y1 - y0) * (s1 - s0); }
    };
    Item item_of(int item) const;

    void generate(int item, Local& local);

    uint64_t item_rays(int item) const { return item_of(item).records(); }

    // The BVH queries of a batch in its sub-domain: t_exit of each segment's interval there and
    // the ray searched over [t_lo, t_exit + margin] (docs/ddm.md).
    void batch_queries(const std::vector<PathState>& batch, Local& local) const;

    // The closest hits of `batch` (rays set by batch_queries) in sub-domain sd's sub-model,
    // accepted only inside [t_enter, t_exit): at_hit(index, surface, t); the others go on
    // from their t_exit. coherence: how the batch's rays relate (geometry::Accel::Coherence).
    template <typename AtHit>
    void accepted_hits(const std::vector<PathState>& batch, int sd, const SubModel& model, Local& local,
                       geometry::Accel::Coherence coherence, AtHit&& at_hit);
    void trace_chunk(int sd, const SubModel& model, Local& local);

    bool absent_has_rays() const;

    void report_progress(std::unique_lock<std::mutex>&);

    void worker(int tid);
    void start_threads(int threads);
    void join_threads();  // rethrows a worker's error

    // ---- loader (budget mode; docs/ddm.md) ----
    // Rays k is predicted to receive soon: the rays queued and in flight in the other resident
    // sub-domains times the fraction of their BVH queries handed over to k so far (the
    // hand-over matrix, counted as the render goes; none when K > 64).
    double predicted_inflow(int k) const;
    // Estimated seconds to load k: the load time per file byte measured so far, or the
    // emulated disk's bandwidth before the first load.
    double est_load_s(int k) const;
    bool resident_busy() const;

    // The absent sub-domain to load next, and whether it may be loaded now.
    // Order: a sweep over the sub-domains in leaf order (depth first, so neighbours in space
    // are near in order), forward then back (boustrophedon), visiting those with waiting
    // rays: rays handed on in the sweep's direction are served by the next loads of the same
    // sweep instead of waiting for a later one (fewer loads than argmax of waiting rays, the
    // baseline of TACC/SpRay, in the tail of a render where few rays are spread everywhere).
    // Now: when it fits into free room (prefetch), or after evicting idle
    // sub-domains if it is worth a load: while resident sub-domains still have work, it must
    // have R_min = max(8 chunks, load time x ray rate) waiting rays (a hysteresis; docs/ddm.md).
    int load_target(bool* fits) const;
    // Idle (no waiting rays, no chunk in flight) and not about to refill: its
    // predicted inflow is below one chunk, or below half the rays the load would serve.
    bool evictable(int k, size_t target_rays) const;

    void loader_loop();
    // An evicted sub-model is read again later: drop the file's pages after reading it, so
    // that the next read goes to the disk, not the page cache (clean pages only; a file just
    // written is dropped once written back).
    static void drop_page_cache(const fs::path& file);
    int m_sweep_pos = -1, m_sweep_dir = 1;  // the loader's sweep: last sub-domain loaded, direction

    const scene::Scene& m_scene;
    const Directory& m_dir;
    const DdmOptions& m_opt;
    PassConfig m_cfg;
    render::RecordKernels m_kernels;
    int m_domains;
    bool m_pass_through = false;
    int m_tiles_x = 0, m_tiles_y = 0, m_samples = 1, m_spp_chunk = 1, m_chunks = 1, m_items = 0;

    std::mutex m_mutex;
    std::condition_variable m_cv, m_loader_cv;
    std::vector<SdQueue> m_queues;
    std::vector<Slot> m_slots;
    int m_next_item = 0;
    int m_rank = 0, m_ranks = 1;
    OwnerMap m_owners;  // round mode
    bool m_round_mode = false;
    std::vector<std::vector<PathState>> m_remote;
    int64_t m_live = 0;  // records on this engine (queued, in flight); hand-overs to other ranks leave it
    int m_active = -1;
    uint64_t m_clock = 0;
    bool m_finished = false, m_done = false;
    bool m_continuous = false;  // asynchronous mode: idle workers wait for records or the end
    std::condition_variable m_comm_cv;
    std::vector<std::thread> m_pool;
    std::thread m_loader;
    std::exception_ptr m_error;
    render::KernelCounters m_kc;
    render::photon::PhotonCounters m_pc;
    render::photon::MapCounters m_mc;
    std::vector<render::photon::PhotonStore> m_store;
    DdmCounters m_counters;
    int64_t m_resident_bytes = 0, m_budget = 0;
    fs::path m_folder, m_spill_dir;
    size_t m_queue_cap = 0;
    double m_t0 = 0, m_last_report = 0;
};

}  // namespace vitrail::ddm::detail
