#pragma once
// The domain-decomposed renderer (docs/ddm.md): an orchestration of the same integrator
// kernels (render/kernels.h) over per-sub-domain queues of PathState records, driven by the one
// render driver (render/renderer.h) through ddm::DomainBackend (ddm/domain_backend.h).
// A segment is traced in one sub-domain at a time with its origin and direction untouched;
// when it leaves the sub-domain without an accepted hit, only its routing parameter moves to
// the exact t_exit and the record is handed to the next sub-domain's queue. Threads share the
// resident sub-domains' queues in chunks; a live-ray counter ends the render. Under a memory
// budget a loader thread keeps a resident set, loading the sub-domain with most waiting rays
// while tracing continues, evicting idle ones, and queues of absent sub-domains spill to disk.
// The film's fixed-point accumulators make the image bit-identical to the whole-scene backend.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "vitrail/ddm/partition.h"
#include "vitrail/render/film.h"
#include "vitrail/render/renderer.h"
#include "vitrail/render/stats.h"
#include "vitrail/scene/scene.h"

namespace vitrail::ddm {

// The decomposition's own settings, held next to render::RenderOptions (threads, film, progress
// and the rest are there).
struct DdmOptions {
    int64_t memory_budget_bytes = 0;         // resident sub-models; 0: everything resident
    std::filesystem::path spill_dir;         // queue spill files ("": a temporary folder)
    size_t chunk_rays = 1024;                // rays a worker takes at once
    size_t max_live_rays = size_t(1) << 20;  // camera generation throttle (G_max)
    size_t queue_memory_records = 0;         // per absent sub-domain, before spilling (0: from the budget)
    double emulated_disk_mib_s = 0;          // > 0: each read lasts at least bytes / bandwidth (benchmarks, tests)
    // MPI: owners by cost (a pilot run, then the runs before; docs/ddm.md "Owners"), or k % R.
    bool balance_owners = true;
    bool split_hot_sub_domains = true;  // a sub-domain costlier than a rank's share: two owners
    int pilot_stride = 8;  // the pilot traces every pilot_stride-th work item at 1 sample per pixel
    // MPI: records sent in batches as they fill, with non-blocking messages and a termination
    // detection (asynchronous), or rounds of all-to-all exchange (bulk-synchronous; docs/ddm.md).
    bool async_exchange = true;
    size_t exchange_window_bytes = size_t(16) << 20;  // asynchronous: bytes in flight to one rank at most
    size_t exchange_batch_records = 4096;             // asynchronous: records per message at most
};

// Where the sub-models come from: a partition in memory (all resident) or a folder.
struct SubModelSource {
    const Directory* directory = nullptr;
    std::vector<std::unique_ptr<SubModel>>* in_memory = nullptr;  // taken over when a budget forces files
    std::filesystem::path folder;                                 // partition folder (sub-model files)
};

// What the orchestration counted (also copied into RenderStats::extra by render_domains).
struct DdmCounters {
    uint64_t created = 0;             // records entering the system (camera, continuations, shadows)
    uint64_t retired = 0;             // records consumed (shaded, arrived, blocked, escaped)
    uint64_t handovers = 0;           // records moved to another sub-domain's queue
    uint64_t sent = 0, received = 0;  // records to / from other ranks (MPI)
    uint64_t sd_queries = 0;          // BVH queries (one per segment per sub-domain visited)
    uint64_t stuck = 0;               // routing made no progress (must stay 0)
    uint64_t loads = 0, evictions = 0, bytes_loaded = 0;
    uint64_t spilled_records = 0, spill_bytes = 0;
    double io_stall_s = 0;  // worker time waiting while only absent sub-domains had rays
    double load_s = 0;      // loader time reading files and building BVHs
    int64_t peak_resident_bytes = 0;
    std::vector<double> busy_s_per_thread;
    std::vector<uint64_t> queries_per_sd;
    std::vector<uint64_t> handover_matrix;  // [from * K + to], filled when K <= 64
};

// render::render over a DomainBackend (ddm/domain_backend.h) of `source`: `scene`, the full
// scene, over the sub-models, every integrator. Errors (InputError) before rendering when the
// budget is smaller than the largest sub-model. Under mpirun every rank calls it; ranks other
// than 0 get nullptr.
std::unique_ptr<render::Film> render_domains(const scene::Scene& scene, SubModelSource source,
                                             const render::RenderOptions& render_options, const DdmOptions& options,
                                             render::RenderStats& stats, DdmCounters* counters_out = nullptr);
// The same with the replicated part of the full scene instead (camera, settings, materials,
// lights: every process holds no more), and its figures of the full scene.
std::unique_ptr<render::Film> render_domains(const scene::Scene& part, const ReplicatedFigures& figures,
                                             SubModelSource source, const render::RenderOptions& render_options,
                                             const DdmOptions& options, render::RenderStats& stats,
                                             DdmCounters* counters_out = nullptr);
inline std::unique_ptr<render::Film> render_domains(const ReplicatedScene& part, SubModelSource source,
                                                    const render::RenderOptions& render_options,
                                                    const DdmOptions& options, render::RenderStats& stats,
                                                    DdmCounters* counters_out = nullptr) {
    return render_domains(part, part, std::move(source), render_options, options, stats, counters_out);
}

}  // namespace vitrail::ddm
