#pragma once
// The engine of the decomposed renderer (internal to src/vitrail/ddm): per-sub-domain queues
// of PathState records, worker threads tracing chunks of the resident sub-domains, the loader
// thread of the out-of-core mode, queue spill files, and the ray-conservation counters. Used by
// ddm_renderer.cpp (threads mode) and mpi_transport.cpp (one engine per rank, in rounds).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/core/interrupt.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/route.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/map_kernels.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::ddm::detail {
namespace fs = std::filesystem;
using render::PathState;
using render::RayKind;


// The routing parameter travels in the record's spare word: the exact float t at which the
// segment entered its current sub-domain (ddm.md §4.1: handed over, never recomputed).
inline float t_route(const PathState& ps) { return ps.t_route; }
inline void set_t_route(PathState& ps, float t) { ps.t_route = t; }

inline double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// A queue's spill file: made in the spill folder and unlinked at once, so that no exit path
// (an exception, a signal, not even SIGKILL) leaves it behind; the stream holds it until closed.
inline std::FILE* open_spill_file(const fs::path& dir) {
    std::string name = (dir / "vitrail-spill-XXXXXX").string();
    const int fd = ::mkstemp(name.data());
    if (fd < 0) input_error("{}: cannot create a spill file (TMPDIR): {}", dir.string(), std::strerror(errno));
    ::unlink(name.c_str());
    std::FILE* f = ::fdopen(fd, "w+b");
    if (!f) {
        ::close(fd);
        throw std::runtime_error("fdopen of a spill file failed");
    }
    return f;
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
};

// What one run of the engine traces: camera paths (the kernels of scene.settings.integrator,
// or the direct kernels plus photon-map reads), or the photons of one pass.
struct PassConfig {
    bool direct_kernels = false;                     // Kernels(scene, film, true): photon mapping
    const render::photon::MapKernels* maps = nullptr;  // camera vertices read their sub-domain's maps
    std::vector<render::photon::MapSet> sd_maps;     // per sub-domain (own photons and ghosts)
    int sample_begin = 0, samples = 0;               // camera samples of each pixel (0: settings.spp)
    const render::photon::PhotonKernels* photons = nullptr;  // a photon pass instead of camera paths
    uint64_t photons_per_item = 4096;
};

struct Local {
    std::vector<std::vector<PathState>> out;  // per destination sub-domain
    std::vector<render::photon::PhotonStore> store;  // photons stored, per sub-domain where they landed
    render::photon::PhotonCounters pc;
    render::photon::MapCounters mc;
    std::vector<PathState> cur, next_local, cam, sh, shadows, next, again;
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
    Run(const scene::Scene& scene, const Directory& dir, const DdmOptions& opt, render::Film& film, PassConfig cfg = {})
        : m_scene(scene), m_dir(dir), m_opt(opt), m_cfg(std::move(cfg)),
          m_kernels(m_cfg.direct_kernels ? render::Kernels(scene, film, true) : render::Kernels(scene, film)),
          m_K(dir.domains), m_queues(m_K), m_slots(m_K), m_store(m_K) {
        const auto& cam = scene.camera;
        m_tiles_x = (cam.width + kTile - 1) / kTile;
        m_tiles_y = (cam.height + kTile - 1) / kTile;
        m_samples = m_cfg.samples > 0 ? m_cfg.samples : scene.settings.spp;
        m_spp_chunk = std::max(1, std::min(m_samples, 64));
        m_chunks = (m_samples + m_spp_chunk - 1) / m_spp_chunk;
        m_items = m_tiles_x * m_tiles_y * m_chunks;
        if (m_cfg.photons) {
            const uint64_t n = m_cfg.photons->options().photons, per = std::max<uint64_t>(1, m_cfg.photons_per_item);
            m_items = static_cast<int>((n + per - 1) / per);
        }
        if (m_cfg.maps && m_cfg.sd_maps.size() != static_cast<size_t>(m_K)) throw std::logic_error("Run: one map set per sub-domain");
        m_pass_through = m_kernels.scene_has_pass_through();
        m_counters.queries_per_sd.assign(m_K, 0);
    }
    ~Run() {
        for (auto& q : m_queues)
            if (q.spill) std::fclose(q.spill);
    }

    void set_resident(int sd, const SubModel* m, int64_t bytes) {
        m_slots[sd].model = m;
        m_slots[sd].state = SlotState::Resident;
        m_slots[sd].bytes = bytes;
        m_resident_bytes += bytes;
        m_counters.peak_resident_bytes = std::max(m_counters.peak_resident_bytes, m_resident_bytes);
    }
    void enable_loading(const fs::path& folder, int64_t budget, const fs::path& spill_dir, size_t queue_cap) {
        m_folder = folder;
        m_budget = budget;
        m_spill_dir = spill_dir;
        m_queue_cap = queue_cap;
        for (int k = 0; k < m_K; ++k) m_slots[k].bytes = m_dir.sub_models[k].resident_bytes;
    }
    // Out of core: a sub-model an earlier run of the same render loaded, resident from the
    // start (after enable_loading; false, and the model is dropped, when it does not fit).
    bool adopt(int sd, std::unique_ptr<SubModel> m) {
        Slot& s = m_slots[sd];
        if (s.state != SlotState::Absent || m_resident_bytes + s.bytes > m_budget) return false;
        s.owned = std::move(m);
        s.model = s.owned.get();
        s.state = SlotState::Resident;
        m_resident_bytes += s.bytes;
        m_counters.peak_resident_bytes = std::max(m_counters.peak_resident_bytes, m_resident_bytes);
        return true;
    }
    // The sub-models this run loaded and holds at its end (for the next run), by sub-domain.
    std::vector<std::unique_ptr<SubModel>> release_loaded() {
        std::vector<std::unique_ptr<SubModel>> out(m_K);
        for (int k = 0; k < m_K; ++k) {
            Slot& s = m_slots[k];
            if (s.state != SlotState::Resident || !s.owned) continue;
            out[k] = std::move(s.owned);
            s.model = nullptr;
            s.state = SlotState::Absent;
            m_resident_bytes -= s.bytes;
        }
        return out;
    }

    // Round mode (MPI, bulk-synchronous): this engine owns the sub-domains k with
    // k % ranks == rank and generates the work items with item % ranks == rank; records for
    // other ranks' sub-domains collect in outboxes, taken by take_outgoing() between rounds.
    void set_ranks(int rank, int ranks) {
        m_rank = rank;
        m_ranks = ranks;
        m_round_mode = ranks > 1;
        m_next_item = rank;
        m_remote.assign(ranks, {});
    }
    bool owns(int sd) const { return !m_round_mode || sd % m_ranks == m_rank; }
    // One round: trace until every owned queue is empty and this rank's generation is done.
    void run_round(int threads) {
        m_finished = false;
        m_done = false;
        run(threads);
    }
    std::vector<std::vector<PathState>>& outgoing() { return m_remote; }
    void receive(std::vector<PathState>&& rays) {
        const uint64_t n = rays.size();
        m_counters.received += n;
        std::vector<std::vector<PathState>> by_sd(m_K);
        for (const auto& r : rays) {
            if (r.sd >= m_K || !owns(r.sd)) throw std::runtime_error("received a ray for a sub-domain this rank does not own");
            by_sd[r.sd].push_back(r);
        }
        for (int k = 0; k < m_K; ++k) push(k, std::move(by_sd[k]));
        m_live += n;
    }
    bool generation_left() const { return m_next_item < m_items; }

    void run(int threads) {
        m_t0 = render::now_s();
        m_last_report = m_t0;
        std::vector<std::thread> pool;
        if (m_counters.busy_s_per_thread.size() != static_cast<size_t>(threads)) m_counters.busy_s_per_thread.assign(threads, 0.0);
        std::thread loader;
        if (m_budget > 0) loader = std::thread([this] { loader_loop(); });
        for (int t = 0; t < threads; ++t) pool.emplace_back([this, t] { worker(t); });
        for (auto& th : pool) th.join();
        {
            std::lock_guard<std::mutex> lk(m_mutex);
            m_done = true;
        }
        m_loader_cv.notify_all();
        if (loader.joinable()) loader.join();
        if (m_error) std::rethrow_exception(m_error);
        // Stopped on a signal: in one process here; under MPI the round exchange agrees on it.
        if (!m_round_mode && core::interrupt_requested()) core::throw_interrupted();
    }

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
    void push(int sd, std::vector<PathState>&& rays) {
        if (rays.empty()) return;
        if (!owns(sd)) {
            const int to = sd % m_ranks;
            m_counters.sent += rays.size();
            m_live -= rays.size();
            auto& box = m_remote[to];
            box.insert(box.end(), rays.begin(), rays.end());
            rays.clear();
            return;
        }
        SdQueue& q = m_queues[sd];
        const bool absent = m_slots[sd].state != SlotState::Resident;
        if (m_queue_cap > 0 && absent && (q.mem + rays.size() > m_queue_cap || q.spill_written > q.spill_read)) {
            if (!q.spill) q.spill = open_spill_file(m_spill_dir);
            fseeko(q.spill, static_cast<off_t>(q.spill_written * sizeof(PathState)), SEEK_SET);
            if (std::fwrite(rays.data(), sizeof(PathState), rays.size(), q.spill) != rays.size())
                throw std::runtime_error("spill file write failed");
            q.spill_written += rays.size();
            m_counters.spilled_records += rays.size();
            m_counters.spill_bytes += rays.size() * sizeof(PathState);
            rays.clear();
            return;
        }
        q.mem += rays.size();
        q.chunks.push_back(std::move(rays));
        rays = {};
    }

    void pop(int sd, std::vector<PathState>& out) {
        SdQueue& q = m_queues[sd];
        out.clear();
        while (out.size() < m_opt.chunk_rays && !q.chunks.empty()) {
            auto& c = q.chunks.back();
            const size_t take = std::min(m_opt.chunk_rays - out.size(), c.size());
            out.insert(out.end(), c.end() - static_cast<std::ptrdiff_t>(take), c.end());
            c.resize(c.size() - take);
            q.mem -= take;
            if (c.empty()) q.chunks.pop_back();
        }
        if (out.empty() && q.spill_written > q.spill_read) {
            const size_t n = static_cast<size_t>(std::min<uint64_t>(m_opt.chunk_rays, q.spill_written - q.spill_read));
            out.resize(n);
            fseeko(q.spill, static_cast<off_t>(q.spill_read * sizeof(PathState)), SEEK_SET);
            if (std::fread(out.data(), sizeof(PathState), n, q.spill) != n) throw std::runtime_error("spill file read failed");
            q.spill_read += n;
            if (q.spill_read == q.spill_written) {
                q.spill_read = q.spill_written = 0;
                if (ftruncate(fileno(q.spill), 0) != 0) throw std::runtime_error("spill file truncate failed");
            }
        }
    }

    int pick() {
        if (m_active >= 0 && m_slots[m_active].state == SlotState::Resident && m_queues[m_active].pending() > 0)
            return m_active;
        int best = -1;
        size_t best_n = 0;
        for (int k = 0; k < m_K; ++k) {
            if (m_slots[k].state != SlotState::Resident) continue;
            const size_t n = m_queues[k].pending();
            if (n > best_n) best = k, best_n = n;
        }
        if (best >= 0) m_active = best;
        return best;
    }

    void flush(Local& L) {
        for (int k = 0; k < m_K; ++k)
            if (!L.out[k].empty()) push(k, std::move(L.out[k]));
        m_live += L.live_delta();
        m_kc += L.kc;
        m_pc += L.pc;
        m_mc += L.mc;
        L.pc = {};
        L.mc = {};
        for (int k = 0; k < static_cast<int>(L.store.size()); ++k) {
            for (int m = 0; m < 2; ++m) {
                auto& from = m ? L.store[k].caustic : L.store[k].global;
                auto& to = m ? m_store[k].caustic : m_store[k].global;
                to.insert(to.end(), from.begin(), from.end());
                from.clear();
            }
        }
        m_counters.created += L.created;
        m_counters.retired += L.retired;
        m_counters.handovers += L.handovers;
        m_counters.sd_queries += L.queries;
        m_counters.stuck += L.stuck;
        for (int k = 0; k < m_K; ++k) m_counters.queries_per_sd[k] += L.queries_per_sd[k];
        std::fill(L.queries_per_sd.begin(), L.queries_per_sd.end(), 0);
        if (!L.handover_matrix.empty()) {
            if (m_counters.handover_matrix.empty()) m_counters.handover_matrix.assign(L.handover_matrix.size(), 0);
            for (size_t i = 0; i < L.handover_matrix.size(); ++i) m_counters.handover_matrix[i] += L.handover_matrix[i];
            std::fill(L.handover_matrix.begin(), L.handover_matrix.end(), 0);
        }
        L.kc = {};
        L.created = L.retired = L.handovers = L.queries = L.stuck = 0;
    }

    // ---- tracing (no lock) ----
    void retire_escaped(PathState& ps, Local& L) {
        if (ps.kind != static_cast<uint8_t>(RayKind::Shadow)) {
            closest_hit(ps, nullptr, 0.0f, -1, L);
            return;
        }
        L.again.clear();
        m_kernels.shadow_step(ps, nullptr, 0.0f, L.again, L.kc);
        ++L.retired;
    }

    // The closest hit of a camera, photon or gathering segment in sub-domain k (sp = nullptr,
    // k = -1: it left the scene): the kernels of its kind, then its new segments start from k.
    void closest_hit(const PathState& ps, const scene::SurfacePoint* sp, float t, int k, Local& L) {
        L.shadows.clear();
        L.next.clear();
        if (ps.kind == static_cast<uint8_t>(RayKind::Photon))
            m_cfg.photons->step(ps, sp, t, L.next, L.store[sp ? k : 0], L.pc);
        else if (m_cfg.maps)
            m_cfg.maps->step(ps, sp, t, sp ? m_cfg.sd_maps[k] : render::photon::MapSet{}, L.shadows, L.next, L.kc, L.mc);
        else
            m_kernels.shade(ps, sp, t, L.shadows, L.next, L.kc);
        ++L.retired;
        L.kc.shadow_rays += L.shadows.size();
        L.created += L.shadows.size() + L.next.size();
        for (const auto& c : L.shadows) start(c, k, L);
        for (const auto& c : L.next) start(c, k, L);
    }

    void dispatch(PathState& ps, int from, Local& L) {
        const RouteResult r = route(m_dir, ps.org, ps.dir, t_route(ps));
        if (r.sd < 0) {
            retire_escaped(ps, L);
            return;
        }
        ps.sd = static_cast<uint16_t>(r.sd);
        if (r.sd == from) {
            L.next_local.push_back(ps);
        } else {
            if (from >= 0) {
                ++L.handovers;
                if (!L.handover_matrix.empty()) ++L.handover_matrix[size_t(from) * m_K + r.sd];
            }
            L.out[r.sd].push_back(ps);
        }
    }

    // A new segment (camera ray, continuation, shadow ray) starts routing at its t_lo.
    void start(PathState ps, int from, Local& L) {
        ps.hops = 0;
        set_t_route(ps, ps.t_lo);
        dispatch(ps, from, L);
    }

    // No accepted hit in sub-domain `from`: on to the next one from the exact t_exit.
    void onward(PathState ps, float t_exit, int from, Local& L) {
        if (ps.kind == static_cast<uint8_t>(RayKind::Shadow) && !(t_exit < ps.t_hi)) {
            retire_escaped(ps, L);  // the whole interval was searched: the shadow ray arrives
            return;
        }
        if (!(t_exit > t_route(ps))) {
            ++L.stuck;
            ++L.retired;
            return;
        }
        set_t_route(ps, t_exit);
        if (ps.hops < 255) ++ps.hops;
        dispatch(ps, from, L);
    }

    // A work item: photon indices [i0, i1), or a tile's pixels [x0, x1) x [y0, y1) and samples
    // [s0, s1) (offset by the run's first sample).
    struct Item {
        uint64_t i0 = 0, i1 = 0;
        int x0 = 0, y0 = 0, x1 = 0, y1 = 0, s0 = 0, s1 = 0;
        uint64_t records() const { return i1 - i0 + uint64_t(x1 - x0) * (y1 - y0) * (s1 - s0); }
    };
    Item item_of(int item) const {
        Item it;
        if (m_cfg.photons) {
            const uint64_t per = std::max<uint64_t>(1, m_cfg.photons_per_item);
            it.i0 = uint64_t(item) * per;
            it.i1 = std::min(it.i0 + per, m_cfg.photons->options().photons);
            return it;
        }
        const auto& cam = m_scene.camera;
        const int tiles = m_tiles_x * m_tiles_y;
        const int tile = item % tiles, chunk = item / tiles;
        it.x0 = (tile % m_tiles_x) * kTile, it.y0 = (tile / m_tiles_x) * kTile;
        it.x1 = std::min(it.x0 + kTile, cam.width), it.y1 = std::min(it.y0 + kTile, cam.height);
        it.s0 = chunk * m_spp_chunk, it.s1 = std::min(it.s0 + m_spp_chunk, m_samples);
        return it;
    }

    void generate(int item, Local& L) {
        const Item it = item_of(item);
        PathState ps;
        for (uint64_t i = it.i0; i < it.i1; ++i) {
            if (m_cfg.photons->photon_path(i, ps)) start(ps, -1, L);
            else ++L.retired;  // emits nothing
        }
        const int b = m_cfg.sample_begin;
        for (int y = it.y0; y < it.y1; ++y)
            for (int x = it.x0; x < it.x1; ++x)
                for (int s = it.s0; s < it.s1; ++s) {
                    ++L.kc.camera_rays;
                    start(m_cfg.maps ? m_cfg.maps->camera_path(x, y, b + s) : m_kernels.camera_path(x, y, b + s), -1, L);
                }
    }

    uint64_t item_rays(int item) const { return item_of(item).records(); }

    // The BVH queries of a batch in its sub-domain: t_exit of each segment's interval there and
    // the ray searched over [t_lo, t_exit + margin] (ddm.md §4.1).
    void batch_queries(const std::vector<PathState>& batch, Local& L) const {
        const size_t n = batch.size();
        L.rays.resize(n);
        L.t_exit.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const PathState& ps = batch[i];
            L.t_exit[i] = route(m_dir, ps.org, ps.dir, t_route(ps)).t_exit;
            L.rays[i] = {ps.org, ps.dir, ps.t_lo, query_far(L.t_exit[i], ps.t_hi)};
        }
    }

    void trace_chunk(int k, const SubModel& M, Local& L) {
        const auto& accel = M.accel();
        while (!L.cur.empty()) {
            L.next_local.clear();
            L.cam.clear();
            L.sh.clear();
            for (const auto& ps : L.cur) (ps.kind == static_cast<uint8_t>(RayKind::Shadow) ? L.sh : L.cam).push_back(ps);
            L.queries += L.cur.size();
            L.queries_per_sd[k] += L.cur.size();
            // Camera, photon and gathering segments: closest hit, accepted only inside [t_enter, t_exit).
            if (!L.cam.empty()) {
                const size_t n = L.cam.size();
                batch_queries(L.cam, L);
                L.hits.resize(n);
                accel.intersect(L.rays, L.hits);
                for (size_t i = 0; i < n; ++i) {
                    const geometry::Hit& h = L.hits[i];
                    if (h.valid() && h.t < L.t_exit[i]) {
                        const scene::SurfacePoint sp = M.surface(h);
                        closest_hit(L.cam[i], &sp, h.t, k, L);
                    } else {
                        onward(L.cam[i], L.t_exit[i], k, L);
                    }
                }
            }
            // Shadow segments: occlusion in the sub-domain's interval, or closest hit when
            // some surface lets shadow rays through (thin glass).
            if (!L.sh.empty()) {
                const size_t n = L.sh.size();
                batch_queries(L.sh, L);
                if (!m_pass_through) {
                    for (size_t i = 0; i < n; ++i) {
                        if (accel.occluded(L.rays[i]))
                            ++L.retired;  // blocked
                        else
                            onward(L.sh[i], L.t_exit[i], k, L);
                    }
                } else {
                    L.hits.resize(n);
                    accel.intersect(L.rays, L.hits);
                    for (size_t i = 0; i < n; ++i) {
                        const geometry::Hit& h = L.hits[i];
                        if (h.valid() && h.t < L.t_exit[i]) {
                            const scene::SurfacePoint sp = M.surface(h);
                            L.again.clear();
                            m_kernels.shadow_step(L.sh[i], &sp, h.t, L.again, L.kc);
                            ++L.retired;
                            L.kc.shadow_rays += L.again.size();
                            L.created += L.again.size();
                            for (const auto& c : L.again) start(c, k, L);
                        } else {
                            onward(L.sh[i], L.t_exit[i], k, L);
                        }
                    }
                }
            }
            std::swap(L.cur, L.next_local);
        }
    }

    bool absent_has_rays() const {
        for (int k = 0; k < m_K; ++k)
            if (m_slots[k].state != SlotState::Resident && m_queues[k].pending() > 0) return true;
        return false;
    }

    void report_progress(std::unique_lock<std::mutex>&) {
        if (!m_opt.on_progress) return;
        const double t = render::now_s();
        if (t - m_last_report < 0.25) return;
        m_last_report = t;
        if (m_rank != 0) return;
        const double f = m_items ? std::min(0.99, double(m_next_item) / m_items * 0.9) : 0.99;
        m_opt.on_progress({f, t - m_t0, m_counters.sd_queries});
    }

    void worker(int tid) {
        Local L;
        L.out.resize(m_K);
        L.store.resize(m_K);
        L.queries_per_sd.assign(m_K, 0);
        if (m_K <= 64) L.handover_matrix.assign(size_t(m_K) * m_K, 0);
        const double cpu0 = thread_cpu_s();
        std::unique_lock<std::mutex> lk(m_mutex);
        try {
            for (;;) {
                if (m_error) break;
                if (core::interrupt_requested()) {  // stop poll: leave the run (or the MPI round)
                    m_cv.notify_all();
                    break;
                }
                if (m_next_item < m_items && m_live < static_cast<int64_t>(m_opt.max_live_rays)) {
                    const int item = m_next_item;
                    m_next_item += m_ranks;
                    const uint64_t n = item_rays(item);
                    m_live += n;
                    m_counters.created += n;
                    lk.unlock();
                    generate(item, L);
                    lk.lock();
                    flush(L);
                    m_cv.notify_all();
                    m_loader_cv.notify_all();
                    continue;
                }
                const int sd = pick();
                if (sd >= 0) {
                    Slot& slot = m_slots[sd];
                    pop(sd, L.cur);
                    ++slot.in_flight;
                    const SubModel* M = slot.model;
                    lk.unlock();
                    trace_chunk(sd, *M, L);
                    lk.lock();
                    --slot.in_flight;
                    slot.last_use = ++m_clock;
                    flush(L);
                    report_progress(lk);
                    m_cv.notify_all();
                    m_loader_cv.notify_all();
                    continue;
                }
                if (m_next_item >= m_items && m_live == 0) {
                    m_finished = true;
                    m_cv.notify_all();
                    m_loader_cv.notify_all();
                    break;
                }
                if (m_finished) break;
                const bool io = absent_has_rays();
                const double t0 = render::now_s();
                m_cv.wait(lk);
                if (io) m_counters.io_stall_s += render::now_s() - t0;
            }
        } catch (...) {
            if (!lk.owns_lock()) lk.lock();
            if (!m_error) m_error = std::current_exception();
            m_cv.notify_all();
            m_loader_cv.notify_all();
        }
        m_counters.busy_s_per_thread[tid] += thread_cpu_s() - cpu0;
    }

    // ---- loader (budget mode; ddm.md §9) ----
    // Rays k is predicted to receive soon: the rays queued and in flight in the other resident
    // sub-domains times the fraction of their BVH queries handed over to k so far (the
    // hand-over matrix, counted as the render goes; none when K > 64).
    double predicted_inflow(int k) const {
        const auto& H = m_counters.handover_matrix;
        if (H.empty()) return 0;
        double in = 0;
        for (int j = 0; j < m_K; ++j) {
            if (j == k || m_slots[j].state != SlotState::Resident) continue;
            const uint64_t q = m_counters.queries_per_sd[j];
            if (q == 0) continue;
            const double work = double(m_queues[j].pending()) + double(m_slots[j].in_flight) * double(m_opt.chunk_rays);
            in += work * double(H[size_t(j) * m_K + k]) / double(q);
        }
        return in;
    }
    // Estimated seconds to load k: the load time per file byte measured so far, or the
    // emulated disk's bandwidth before the first load.
    double est_load_s(int k) const {
        const double bytes = double(m_dir.sub_models[k].file_bytes);
        if (m_counters.bytes_loaded > 0) return m_counters.load_s / double(m_counters.bytes_loaded) * bytes;
        if (m_opt.emulated_disk_mib_s > 0) return bytes / (m_opt.emulated_disk_mib_s * 1048576.0);
        return 0;
    }
    bool resident_busy() const {
        for (int k = 0; k < m_K; ++k)
            if (m_slots[k].state == SlotState::Resident && (m_queues[k].pending() > 0 || m_slots[k].in_flight > 0)) return true;
        return false;
    }

    // The absent sub-domain to load next, and whether it may be loaded now.
    // Order: a sweep over the sub-domains in leaf order (depth first, so neighbours in space
    // are near in order), forward then back (boustrophedon), visiting those with waiting
    // rays: rays handed on in the sweep's direction are served by the next loads of the same
    // sweep instead of waiting for a later one (fewer loads than argmax of waiting rays, the
    // baseline of TACC/SpRay, in the tail of a render where few rays are spread everywhere).
    // Now: when it fits into free room (prefetch, ddm.md §9.2), or after evicting idle
    // sub-domains if it is worth a load: while resident sub-domains still have work, it must
    // have R_min = max(8 chunks, load time x ray rate) waiting rays (§9.6 hysteresis).
    int load_target(bool* fits) const {
        *fits = false;
        int best = -1;
        for (int pass = 0; pass < 2 && best < 0; ++pass) {
            const int dir = pass ? -m_sweep_dir : m_sweep_dir;
            for (int k = m_sweep_pos + dir; k >= 0 && k < m_K; k += dir)
                if (m_slots[k].state == SlotState::Absent && m_queues[k].pending() > 0) {
                    best = k;
                    break;
                }
        }
        if (best < 0 && m_sweep_pos >= 0 && m_slots[m_sweep_pos].state == SlotState::Absent &&
            m_queues[m_sweep_pos].pending() > 0)
            best = m_sweep_pos;  // the only one with rays: evicted and handed rays again
        if (best < 0) return -1;
        const size_t best_n = m_queues[best].pending();
        if (m_resident_bytes + m_slots[best].bytes <= m_budget) {
            *fits = true;
            return best;
        }
        int64_t freeable = 0;
        for (int k = 0; k < m_K; ++k)
            if (evictable(k, best_n)) freeable += m_slots[k].bytes;
        *fits = m_resident_bytes - freeable + m_slots[best].bytes <= m_budget;
        if (*fits && resident_busy()) {
            double r_min = double(8 * m_opt.chunk_rays);
            const double elapsed = render::now_s() - m_t0;
            if (elapsed > 0) r_min = std::max(r_min, est_load_s(best) * double(m_counters.sd_queries) / elapsed);
            if (double(best_n) < r_min) *fits = false;
        }
        return best;
    }
    // Idle (no waiting rays, no chunk in flight) and not about to refill (ddm.md §9.3): its
    // predicted inflow is below one chunk, or below half the rays the load would serve.
    bool evictable(int k, size_t target_rays) const {
        const Slot& s = m_slots[k];
        return s.state == SlotState::Resident && s.in_flight == 0 && m_queues[k].pending() == 0 &&
               predicted_inflow(k) < std::max(double(m_opt.chunk_rays), 0.5 * double(target_rays));
    }

    void loader_loop() {
        std::unique_lock<std::mutex> lk(m_mutex);
        try {
            for (;;) {
                int target = -1;
                bool fits = false;
                m_loader_cv.wait(lk, [&] {
                    if (m_done || m_finished || m_error) return true;
                    target = load_target(&fits);
                    return target >= 0 && fits;
                });
                if (m_done || m_finished || m_error) break;
                // Evict idle sub-domains until the target fits: least predicted inflow first,
                // then least recently used.
                while (m_resident_bytes + m_slots[target].bytes > m_budget) {
                    int victim = -1;
                    double victim_in = 0;
                    for (int k = 0; k < m_K; ++k) {
                        if (!evictable(k, m_queues[target].pending())) continue;
                        const double in = predicted_inflow(k);
                        if (victim < 0 || in < victim_in || (in == victim_in && m_slots[k].last_use < m_slots[victim].last_use))
                            victim = k, victim_in = in;
                    }
                    if (victim < 0) break;
                    Slot& v = m_slots[victim];
                    v.owned.reset();
                    v.model = nullptr;
                    v.state = SlotState::Absent;
                    m_resident_bytes -= v.bytes;
                    ++m_counters.evictions;
                }
                if (m_resident_bytes + m_slots[target].bytes > m_budget) continue;
                Slot& s = m_slots[target];
                s.state = SlotState::Loading;
                if (target != m_sweep_pos) m_sweep_dir = target > m_sweep_pos ? 1 : -1;
                m_sweep_pos = target;
                m_resident_bytes += s.bytes;
                m_counters.peak_resident_bytes = std::max(m_counters.peak_resident_bytes, m_resident_bytes);
                lk.unlock();
                const double t0 = render::now_s();
                // Medium build quality: a sub-model is loaded many times, its build is on the
                // critical path of the tail of the render (the hit does not depend on it).
                std::unique_ptr<SubModel> model = read_sub_model(m_folder, m_dir, target, geometry::BuildQuality::Medium);
                drop_page_cache(m_folder / m_dir.sub_models[target].file);
                if (m_opt.emulated_disk_mib_s > 0) {
                    const double s_need = m_dir.sub_models[target].file_bytes / (m_opt.emulated_disk_mib_s * 1048576.0);
                    const double left = s_need - (render::now_s() - t0);
                    if (left > 0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
                }
                const double dt = render::now_s() - t0;
                lk.lock();
                m_counters.load_s += dt;
                ++m_counters.loads;
                m_counters.bytes_loaded += static_cast<uint64_t>(m_dir.sub_models[target].file_bytes);
                s.owned = std::move(model);
                s.model = s.owned.get();
                s.state = SlotState::Resident;
                // Rays spilled while it was absent are read back as it is traced.
                m_cv.notify_all();
            }
        } catch (...) {
            if (!lk.owns_lock()) lk.lock();
            if (!m_error) m_error = std::current_exception();
            m_cv.notify_all();
        }
    }
    // An evicted sub-model is read again later: drop the file's pages after reading it, so
    // that the next read goes to the disk, not the page cache (clean pages only; a file just
    // written is dropped once written back).
    static void drop_page_cache(const fs::path& file) {
        const int fd = ::open(file.c_str(), O_RDONLY);
        if (fd < 0) return;
        (void)::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
        ::close(fd);
    }
    int m_sweep_pos = -1, m_sweep_dir = 1;  // the loader's sweep: last sub-domain loaded, direction

    const scene::Scene& m_scene;
    const Directory& m_dir;
    const DdmOptions& m_opt;
    PassConfig m_cfg;
    render::Kernels m_kernels;
    int m_K;
    bool m_pass_through = false;
    int m_tiles_x = 0, m_tiles_y = 0, m_samples = 1, m_spp_chunk = 1, m_chunks = 1, m_items = 0;

    std::mutex m_mutex;
    std::condition_variable m_cv, m_loader_cv;
    std::vector<SdQueue> m_queues;
    std::vector<Slot> m_slots;
    int m_next_item = 0;
    int m_rank = 0, m_ranks = 1;
    bool m_round_mode = false;
    std::vector<std::vector<PathState>> m_remote;
    int64_t m_live = 0;  // records on this engine (queued, in flight); hand-overs to other ranks leave it
    int m_active = -1;
    uint64_t m_clock = 0;
    bool m_finished = false, m_done = false;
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

// The "ddm" statistics of a render (stats.extra["ddm"]) from the engine's counters.
nlohmann::json ddm_stats(const DdmCounters& c, int64_t live, const Directory& dir, const DdmOptions& opt,
                         uint64_t camera_rays);
// Copies the engine's counters into stats (and stats.extra["ddm"]).
void fill_stats(Run& run, const Directory& dir, const DdmOptions& opt, double trace_s, int threads,
                const render::Film& film, render::RenderStats& stats);

}  // namespace vitrail::ddm::detail
