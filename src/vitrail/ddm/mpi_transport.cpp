// Every MPI call of vitrail (ddm.md §11-12). Bulk-synchronous mode: rounds of {each rank's
// engine traces its owned queues to empty (threads inside), MPI_Alltoallv of the ray records
// bound for other ranks, MPI_Allreduce of the records left}; done when the sum is 0, which is
// exact because between rounds no record is in transit. The partial films (int64 fixed point)
// are sum-reduced to rank 0, so the image is bit-identical to a one-process render. Photon
// mapping adds the photon exchange (ghosts), a gather of occupied-cell keys (the automatic
// radius), per-pass film sums and rank 0's stopping decision (MpiComm).
#include "vitrail/ddm/mpi_transport.h"

#include <cstdlib>
#include <optional>

#include "vitrail/core/error.h"
#include "vitrail/core/interrupt.h"
#include "vitrail/ddm/engine.h"
#include "vitrail/ddm/mpi_errors.h"
#include "vitrail/ddm/photon_backend.h"
#include "vitrail/ddm/session.h"

#ifdef VITRAIL_HAVE_MPI
#include <mpi.h>
#endif

namespace vitrail::ddm {
namespace fs = std::filesystem;

int launched_ranks() {
    const char* s = std::getenv("OMPI_COMM_WORLD_SIZE");
    return s ? std::max(1, std::atoi(s)) : 1;
}

#ifndef VITRAIL_HAVE_MPI

std::unique_ptr<render::Film> render_domains_mpi(const scene::Scene&, SubModelSource, const DdmOptions&,
                                                 render::RenderStats&) {
    input_error("mpirun: this vitrail was built without MPI (configure with -DVITRAIL_WITH_MPI=ON)");
}

#else

namespace {

struct MpiSession {
    MPI_Comm p2p = MPI_COMM_NULL, coll = MPI_COMM_NULL;
    int rank = 0, ranks = 1;
    detail::MpiGuard guard;  // [mpi_errors hook] no MPI_Finalize while unwinding from an unagreed error
    MpiSession() {
        int initialised = 0;
        MPI_Initialized(&initialised);
        if (!initialised) {
            int provided = 0;
            MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
        }
        // Errors end the job (a dead peer must not leave the others waiting).
        MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
        MPI_Comm_dup(MPI_COMM_WORLD, &p2p);
        MPI_Comm_dup(MPI_COMM_WORLD, &coll);
        MPI_Comm_rank(p2p, &rank);
        MPI_Comm_size(p2p, &ranks);
    }
    ~MpiSession() {
        if (guard.must_abort()) MPI_Abort(MPI_COMM_WORLD, kExitBug);  // [mpi_errors hook]
        MPI_Comm_free(&p2p);
        MPI_Comm_free(&coll);
        int finalised = 0;
        MPI_Finalized(&finalised);
        if (!finalised) MPI_Finalize();
    }
};

// Sends out[r] to rank r (trivially copyable records, as bytes) and returns what the other
// ranks sent here, in rank order; out is emptied.
template <typename T>
std::vector<T> exchange_records(std::vector<std::vector<T>>& out, MPI_Comm comm) {
    const int R = static_cast<int>(out.size());
    std::vector<int> send_n(R), recv_n(R), send_off(R), recv_off(R);
    std::vector<T> sendbuf;
    for (int r = 0; r < R; ++r) {
        send_off[r] = static_cast<int>(sendbuf.size() * sizeof(T));
        send_n[r] = static_cast<int>(out[r].size() * sizeof(T));
        sendbuf.insert(sendbuf.end(), out[r].begin(), out[r].end());
        out[r].clear();
    }
    MPI_Alltoall(send_n.data(), 1, MPI_INT, recv_n.data(), 1, MPI_INT, comm);
    size_t total = 0;
    for (int r = 0; r < R; ++r) {
        recv_off[r] = static_cast<int>(total);
        total += static_cast<size_t>(recv_n[r]);
    }
    std::vector<T> recvbuf(total / sizeof(T));
    MPI_Alltoallv(sendbuf.data(), send_n.data(), send_off.data(), MPI_BYTE, recvbuf.data(), recv_n.data(), recv_off.data(),
                  MPI_BYTE, comm);
    return recvbuf;
}

// The ranks of the job as the drivers see them (session.h).
class MpiComm final : public detail::Comm {
public:
    explicit MpiComm(MpiSession& mpi) : m_mpi(mpi) {}
    int rank() const override { return m_mpi.rank; }
    int ranks() const override { return m_mpi.ranks; }

    // Bulk-synchronous rounds: trace the owned queues to empty, exchange the records bound for
    // other ranks, agree on the records left; done when the sum is 0.
    void drive(detail::Run& run, int threads) override {
        for (;;) {
            run.run_round(threads);
            ++rounds;
            const double tm = render::now_s();
            // [mpi_errors hook] Stopping on a signal: nothing is handed over or received (the
            // run is abandoned); the sum below carries the stop flag (any rank's), so every rank
            // leaves after the same round (docs/ddm.md, "Errors under MPI").
            const bool stop = core::interrupt_requested();
            if (stop)
                for (auto& box : run.outgoing()) box.clear();
            std::vector<render::PathState> recvbuf = exchange_records(run.outgoing(), m_mpi.p2p);
            if (!stop) run.receive(std::move(recvbuf));
            // Work left anywhere? (records on engines, plus generation not yet done)
            long long left[2] = {run.live() + (run.generation_left() ? 1 : 0), stop ? 1 : 0};
            long long all[2] = {0, 0};
            MPI_Allreduce(left, all, 2, MPI_LONG_LONG, MPI_SUM, m_mpi.coll);
            message_s += render::now_s() - tm;
            if (all[1] > 0) detail::throw_agreed_stop();
            const long long left_all = all[0];
            if (left_all == 0) break;
        }
    }

    std::vector<render::photon::Photon> exchange(std::vector<std::vector<render::photon::Photon>>& out) override {
        const double tm = render::now_s();
        for (const auto& v : out) photons_sent += v.size();
        std::vector<render::photon::Photon> recvbuf = exchange_records(out, m_mpi.p2p);
        message_s += render::now_s() - tm;
        return recvbuf;
    }

    void gather_all(std::vector<uint64_t>& v) override {
        const int R = m_mpi.ranks;
        int n = static_cast<int>(v.size());
        std::vector<int> counts(R), offs(R);
        MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, m_mpi.coll);
        int total = 0;
        for (int r = 0; r < R; ++r) offs[r] = total, total += counts[r];
        std::vector<uint64_t> all(static_cast<size_t>(total));
        MPI_Allgatherv(v.data(), n, MPI_UINT64_T, all.data(), counts.data(), offs.data(), MPI_UINT64_T, m_mpi.coll);
        v = std::move(all);
    }

    uint64_t sum(uint64_t x) override {
        unsigned long long in = x, out = 0;
        MPI_Allreduce(&in, &out, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, m_mpi.coll);
        return out;
    }

    void sum_film(render::Film& film) override {
        const std::vector<int64_t> raw = film.raw_accumulators();
        std::vector<int64_t> all(raw.size());
        MPI_Allreduce(raw.data(), all.data(), static_cast<int>(raw.size()), MPI_INT64_T, MPI_SUM, m_mpi.coll);
        for (size_t i = 0; i < raw.size(); ++i) all[i] -= raw[i];
        film.add_raw_accumulators(all);
        int overflow = film.overflowed() ? 1 : 0, any = 0;
        MPI_Allreduce(&overflow, &any, 1, MPI_INT, MPI_LOR, m_mpi.coll);
        if (any) film.set_overflowed();
    }

    bool broadcast(bool b) override {
        int v = b ? 1 : 0;
        MPI_Bcast(&v, 1, MPI_INT, 0, m_mpi.coll);
        return v != 0;
    }

    uint64_t photons_sent = 0;

private:
    MpiSession& m_mpi;
};

// Per-rank figures gathered on rank 0 for --stats.
struct RankFigures {
    double cpu_s, trace_s, io_stall_s, message_s, peak_rss_mib;
    double rays, handovers, sent, received, loads, evictions, sub_domains, rounds, photons_sent;
};

}  // namespace

namespace {

std::unique_ptr<render::Film> render_ranks(MpiSession& mpi, const scene::Scene& scene, SubModelSource src,
                                           const DdmOptions& opt, render::RenderStats& stats) {
    const Directory dir = *src.directory;
    const int K = dir.domains;
    const int rank = mpi.rank, R = mpi.ranks;
    const auto& cam = scene.camera;
    DdmOptions o = opt;
    if (rank != 0) {
        o.on_progress = nullptr;
        o.on_intermediate = nullptr;
    }
    // [mpi_errors hook] Loading (the budget checks, the owned sub-models) may fail on some ranks
    // only: every rank learns it here and the job ends with the first failing rank's line.
    std::optional<detail::Session> loaded;
    detail::agree_after_load([&] { loaded.emplace(dir, src, o, rank, R); });
    detail::Session& session = *loaded;
    MpiComm comm(mpi);
    const int threads = session.threads();

    const double t0 = render::now_s();
    std::unique_ptr<render::Film> photon_film;
    std::unique_ptr<render::Film> film_ptr;
    DdmCounters totals;
    if (detail::is_photon_integrator(scene)) {
        // The drivers share every pass image across ranks: each rank ends with the whole image.
        photon_film = detail::render_photon_domains(scene, session, o, comm, stats, &totals);
    }
    const double trace_s = render::now_s() - t0;
    render::Film film(photon_film ? 1 : cam.width, photon_film ? 1 : cam.height, scene.reference_luminance(),
                      spectral::Observer::cie1931(), scene.settings.wavelengths, opt.spectral_bins);
    std::unique_ptr<detail::Run> run_ptr;
    if (!photon_film) {
        run_ptr = std::make_unique<detail::Run>(scene, session.directory(), o, film);
        session.attach(*run_ptr);
        comm.drive(*run_ptr, threads);
        detail::fill_stats(*run_ptr, dir, o, render::now_s() - t0, threads, film, stats);
        totals = run_ptr->counters();
    }
    const double render_s = render::now_s() - t0;
    const double message_s = comm.message_s;
    const int rounds = comm.rounds;
    (void)trace_s;
    // Film reduction: sum of the int64 accumulators on rank 0 (photon mapping: done per pass).
    std::vector<int64_t> sum;
    int overflow_any = 0;
    if (!photon_film) {
        const std::vector<int64_t> raw = film.raw_accumulators();
        sum.resize(rank == 0 ? raw.size() : 0);
        MPI_Reduce(raw.data(), sum.data(), static_cast<int>(raw.size()), MPI_INT64_T, MPI_SUM, 0, mpi.coll);
        int overflow = film.overflowed() ? 1 : 0;
        MPI_Reduce(&overflow, &overflow_any, 1, MPI_INT, MPI_LOR, 0, mpi.coll);
    }
    // Counters summed over ranks (so rank 0's stats describe the whole job), per-rank figures.
    // (The photon drivers already sum the ray counters.)
    const auto& c = totals;
    const bool summed = photon_film != nullptr;
    unsigned long long mine[9] = {summed ? 0 : stats.camera_rays, summed ? 0 : stats.continuation_rays,
                                  summed ? 0 : stats.shadow_rays, summed ? 0 : stats.deposits,
                                  summed ? 0 : stats.invalid_samples, summed ? 0 : stats.rays, c.created, c.retired, c.stuck};
    unsigned long long all[9] = {};
    MPI_Reduce(mine, all, 9, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, mpi.coll);
    const nlohmann::json& jd = stats.extra["ddm"];
    RankFigures f{jd["cpu_s"].get<double>(), render_s, c.io_stall_s, message_s, render::peak_rss_mib(),
                  double(c.sd_queries), double(c.handovers), double(c.sent), double(c.received), double(c.loads),
                  double(c.evictions), double((K - rank + R - 1) / R), double(rounds), double(comm.photons_sent)};
    std::vector<RankFigures> figs(rank == 0 ? R : 0);
    MPI_Gather(&f, sizeof f, MPI_BYTE, figs.data(), sizeof f, MPI_BYTE, 0, mpi.coll);
    if (rank != 0) return nullptr;

    std::unique_ptr<render::Film> result;
    if (photon_film) {
        result = std::move(photon_film);
    } else {
        result = std::make_unique<render::Film>(cam.width, cam.height, scene.reference_luminance(),
                                                spectral::Observer::cie1931(), scene.settings.wavelengths,
                                                opt.spectral_bins);
        result->add_raw_accumulators(sum);
        if (overflow_any) result->set_overflowed();
        stats.camera_rays = all[0];
        stats.continuation_rays = all[1];
        stats.shadow_rays = all[2];
        stats.deposits = all[3];
        stats.invalid_samples = all[4];
        stats.rays = all[5];
        stats.film_overflow = overflow_any != 0;
    }
    stats.mrays_per_s = render_s > 0 ? stats.rays / render_s / 1e6 : 0;
    nlohmann::json ranks = nlohmann::json::array();
    double cpu_max = 0, cpu_sum = 0, hand = 0, sent = 0;
    for (int r = 0; r < R; ++r) {
        const RankFigures& g = figs[r];
        cpu_max = std::max(cpu_max, g.cpu_s);
        cpu_sum += g.cpu_s;
        hand += g.handovers;
        sent += g.sent;
        ranks.push_back({{"rank", r}, {"cpu_s", g.cpu_s}, {"trace_s", g.trace_s}, {"io_stall_s", g.io_stall_s},
                         {"message_s", g.message_s}, {"peak_rss_mib", g.peak_rss_mib}, {"sd_queries", g.rays},
                         {"handovers", g.handovers}, {"records_sent", g.sent}, {"records_received", g.received},
                         {"bytes_sent", g.sent * sizeof(render::PathState)},
                         {"bytes_received", g.received * sizeof(render::PathState)}, {"loads", g.loads},
                         {"evictions", g.evictions}, {"sub_domains", g.sub_domains},
                         {"photon_records_sent", g.photons_sent},
                         {"photon_bytes_sent", g.photons_sent * sizeof(render::photon::Photon)}});
    }
    auto& j = stats.extra["ddm"];
    j["mode"] = "mpi-bulk-synchronous";
    j["ranks"] = R;
    j["rounds"] = rounds;
    // Conservation over the job: records are created on one rank and may retire on another.
    j["records_created"] = all[6];
    j["records_retired"] = all[7];
    j["stuck_rays"] = all[8];
    j["per_rank"] = ranks;
    j["handovers"] = hand;
    j["handovers_per_path"] = stats.camera_rays ? hand / stats.camera_rays : 0.0;
    j["inter_rank_records"] = sent;
    j["bytes_per_path"] = stats.camera_rays ? sent * sizeof(render::PathState) / stats.camera_rays : 0.0;
    j["rank_busy_imbalance"] = cpu_sum > 0 ? cpu_max / (cpu_sum / R) : 1.0;
    return result;
}

}  // namespace

// [mpi_errors hook] An exception on one rank during the render ends the job (MPI_Abort, exit
// code 2 for an input error) after that rank printed its line: the others may be waiting in a
// collective it will never enter. The session is destroyed (temporary folders removed) first.
std::unique_ptr<render::Film> render_domains_mpi(const scene::Scene& scene, SubModelSource src, const DdmOptions& opt,
                                                 render::RenderStats& stats) {
    MpiSession mpi;
    std::unique_ptr<render::Film> film;
    detail::run_or_abort([&] { film = render_ranks(mpi, scene, src, opt, stats); });
    return film;
}

#endif

}  // namespace vitrail::ddm
