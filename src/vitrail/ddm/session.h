#pragma once
// The processes and the sub-models of a decomposed render (internal to src/vitrail/ddm), shared
// by every run of the engine in it (one for direct and path; a photon run and a camera run per
// photon-mapping pass):
//  - Session: where the runs' sub-models come from: all resident (a partition made in memory,
//    or this process's files read once), or loaded on demand under a memory budget (files,
//    checked before rendering; the queues of absent sub-domains spill to unnamed files in the
//    spill folder, TMPDIR by default);
//  - Comm: the processes: one (threads mode) or the ranks of an MPI job (mpi_transport.cpp),
//    with the few collective steps the drivers need. Rank r owns the sub-domains k with
//    owners().owns(k, r): the session's one owner map (ddm/owners.h; round-robin at first,
//    then by cost, set_owners), the same on every rank.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/owners.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/stats.h"

namespace vitrail::ddm::detail {

class Run;

class Comm {
public:
    virtual ~Comm() = default;
    virtual int rank() const { return 0; }
    virtual int ranks() const { return 1; }
    // Traces `run` to completion (MPI: rounds of tracing and ray exchange until no record is
    // left on any rank).
    virtual void drive(Run& run, int threads);
    // Sends out[r] to rank r; returns what the other ranks sent here.
    virtual std::vector<render::photon::Photon> exchange(std::vector<std::vector<render::photon::Photon>>&) {
        return {};
    }
    // v becomes the concatenation of every rank's v (rank order).
    virtual void gather_all(std::vector<uint64_t>&) {}
    virtual uint64_t sum(uint64_t x) { return x; }
    // v becomes the element-wise sum of every rank's v (the same size on every rank).
    virtual void sum(std::vector<double>&) {}
    // Every rank's film becomes the sum of all ranks' films.
    virtual void sum_film(render::Film&) {}
    // Rank 0's value, on every rank.
    virtual bool broadcast(bool b) { return b; }
    virtual int64_t broadcast(int64_t n) { return n; }
    // The job's figures into stats (MPI: counters summed over ranks, one entry per rank in
    // stats.extra["ddm"]["per_rank"]); `totals`: this process's engine counters, render_s its
    // seconds since the backend was made, `owned` the sub-domains it owns at the end.
    virtual void job_stats(render::RenderStats&, const DdmCounters& /*totals*/, double /*render_s*/, int /*owned*/) {}
    // Runs `step` (loading) so that an error any process sees is known to all (MPI: the lowest
    // failing rank prints its line, every rank throws JobError; ddm/mpi_errors.h).
    virtual void agree_on_errors(const std::function<void()>& step) { step(); }
    // Runs `step` (rendering); MPI: an error only this rank sees is printed and ends the job.
    virtual void run_or_abort(const std::function<void()>& step) { step(); }
    // Seconds spent in messages so far, rounds of exchange.
    double message_s = 0;
    int rounds = 0;
};

// The processes of this job: the MPI ranks when started by mpirun (mpi_transport.cpp; MPI is
// initialised here and finalised when the Comm is destroyed), else this process alone.
std::unique_ptr<Comm> make_comm();

// A folder created in the temporary directory (TMPDIR) and removed with everything in it when
// the owner is destroyed, whatever the exit path (an exception, a stop on a signal).
class TempFolder {
public:
    TempFolder() = default;
    // vitrail-ddm-PID-TAG-N in the temporary directory (InputError when it cannot be made).
    explicit TempFolder(const std::string& tag);
    ~TempFolder();
    TempFolder(TempFolder&& o) noexcept : m_path(std::move(o.m_path)) { o.m_path.clear(); }
    TempFolder& operator=(TempFolder&& o) noexcept;
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    const std::filesystem::path& path() const { return m_path; }

private:
    std::filesystem::path m_path;
};

class Session {
public:
    // Errors (InputError) when the budget is smaller than the largest sub-model.
    // threads: worker threads per process (0: all hardware threads).
    // visibility: the rendered scene's materials' (Directory::material_visibility).
    Session(const Directory& dir, SubModelSource src, const DdmOptions& opt, int threads, int rank, int ranks,
            const std::vector<geometry::Visibility>& visibility);
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    const Directory& directory() const { return m_dir; }
    // Gives a new run its sub-models (resident, or the loader's folder and budget, with what
    // the last run left loaded) and ranks.
    void attach(Run& run) const;
    // Out of core: keeps what a finished run has loaded for the next one (sppm makes two runs
    // per pass; without this each would load its sub-models again).
    void detach(Run& run) const;
    bool owns(int sd) const { return m_owners.owns(sd, m_rank); }
    const OwnerMap& owners() const { return m_owners; }
    int owned() const { return m_owners.owned(m_rank); }
    // A new owner map, between runs only (no record anywhere: the caller checks). Resident
    // sub-models: those this rank now owns are read from the partition folder (a partition in
    // memory keeps every sub-model under MPI), those it no longer owns are freed; out of core
    // the loader reads what it needs and what the last run left of another rank's is dropped.
    // Returns the sub-models read.
    int set_owners(OwnerMap owners);
    int ranks() const { return m_ranks; }
    int threads() const { return m_threads; }
    double setup_s() const { return m_setup_s; }

private:
    void check_owned_files() const;

    Directory m_dir;
    const DdmOptions& m_opt;
    int m_rank = 0, m_ranks = 1, m_threads = 1;
    OwnerMap m_owners;
    std::filesystem::path m_folder, m_spill;
    TempFolder m_temp_models;  // removed by its destructor, also when the constructor throws
    std::vector<std::unique_ptr<SubModel>> m_loaded;
    std::vector<std::unique_ptr<SubModel>>* m_models = nullptr;
    mutable std::vector<std::unique_ptr<SubModel>> m_kept;  // out of core, between runs
    size_t m_queue_cap = 0;
    double m_setup_s = 0;
};

}  // namespace vitrail::ddm::detail
