// Every MPI call of vitrail (docs/ddm.md). The one render driver (render/renderer.h) runs on
// every rank over a ddm::DomainBackend whose Comm is the MpiComm below (make_comm): each pass
// of the driver is a run of this rank's engine in rounds (drive), the film is summed over the
// ranks by share_film (MPI_Allreduce of the int64 accumulators), stopping and interruption are
// rank 0's decision (broadcast), and job_stats gathers the per-rank figures on rank 0.
// Bulk-synchronous mode: rounds of {each rank's
// engine traces its owned queues to empty (threads inside), MPI_Alltoallv of the ray records
// bound for other ranks, MPI_Allreduce of the records left}; done when the sum is 0, which is
// exact because between rounds no record is in transit. The partial films (int64 fixed point)
// are summed, so the image is bit-identical to a one-process render. Photon
// mapping adds the photon exchange (ghosts), a gather of occupied-cell keys (the automatic
// radius), per-pass film sums and rank 0's stopping decision (MpiComm).
#include "vitrail/ddm/mpi_transport.h"

#include <cstdlib>

#include "vitrail/core/error.h"
#include "vitrail/ddm/engine.h"
#include "vitrail/ddm/domain_backend.h"
#include "vitrail/ddm/mpi_errors.h"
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

std::unique_ptr<detail::Comm> detail::make_comm() {
    if (launched_ranks() > 1)
        input_error("mpirun: this vitrail was built without MPI (configure with -DVITRAIL_WITH_MPI=ON)");
    return std::make_unique<Comm>();
}

#else

namespace {

struct MpiSession {
    MPI_Comm p2p = MPI_COMM_NULL, coll = MPI_COMM_NULL;
    int rank = 0, ranks = 1;
    detail::MpiGuard guard;  // no MPI_Finalize while unwinding from an error the other ranks do not know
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
        if (guard.must_abort()) MPI_Abort(MPI_COMM_WORLD, kExitBug);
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
    MPI_Alltoallv(sendbuf.data(), send_n.data(), send_off.data(), MPI_BYTE, recvbuf.data(), recv_n.data(),
                  recv_off.data(), MPI_BYTE, comm);
    return recvbuf;
}

// The ranks of the job as the drivers see them (session.h).
class MpiComm final : public detail::Comm {
public:
    MpiComm() = default;
    int rank() const override { return m_mpi.rank; }
    int ranks() const override { return m_mpi.ranks; }

    // Bulk-synchronous rounds: trace the owned queues to empty, exchange the records bound for
    // other ranks, agree on the records left; done when the sum is 0.
    void drive(detail::Run& run, int threads) override {
        for (;;) {
            run.run_round(threads);
            ++rounds;
            const double tm = render::now_s();
            std::vector<render::PathState> recvbuf = exchange_records(run.outgoing(), m_mpi.p2p);
            run.receive(std::move(recvbuf));
            // Work left anywhere? (records on engines, plus generation not yet done)
            long long left = run.live() + (run.generation_left() ? 1 : 0), left_all = 0;
            MPI_Allreduce(&left, &left_all, 1, MPI_LONG_LONG, MPI_SUM, m_mpi.coll);
            message_s += render::now_s() - tm;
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

    void sum(std::vector<double>& v) override {
        std::vector<double> all(v.size());
        MPI_Allreduce(v.data(), all.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, m_mpi.coll);
        v = std::move(all);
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

    void agree_on_errors(const std::function<void()>& step) override { detail::agree_after_load(step); }
    void run_or_abort(const std::function<void()>& step) override { detail::run_or_abort(step); }

    bool broadcast(bool b) override {
        int v = b ? 1 : 0;
        MPI_Bcast(&v, 1, MPI_INT, 0, m_mpi.coll);
        return v != 0;
    }

    void job_stats(render::RenderStats& stats, const DdmCounters& totals, double render_s, int owned) override;

    uint64_t photons_sent = 0;

private:
    MpiSession m_mpi;
};

// Per-rank figures gathered on rank 0 for --stats.
struct RankFigures {
    double cpu_s, trace_s, io_stall_s, message_s, peak_rss_mib;
    double rays, handovers, sent, received, loads, evictions, sub_domains, rounds, photons_sent;
};

void MpiComm::job_stats(render::RenderStats& stats, const DdmCounters& c, double render_s, int owned) {
    const int rank = m_mpi.rank, R = m_mpi.ranks;
    // Counters summed over ranks (the ray counters already are: the driver reads them through
    // the backend), per-rank figures gathered on rank 0 for --stats.
    unsigned long long mine[3] = {c.created, c.retired, c.stuck};
    unsigned long long all[3] = {};
    MPI_Reduce(mine, all, 3, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, m_mpi.coll);
    const nlohmann::json& jd = stats.extra["ddm"];
    RankFigures f{jd["cpu_s"].get<double>(),
                  render_s,
                  c.io_stall_s,
                  message_s,
                  render::peak_rss_mib(),
                  double(c.sd_queries),
                  double(c.handovers),
                  double(c.sent),
                  double(c.received),
                  double(c.loads),
                  double(c.evictions),
                  double(owned),
                  double(rounds),
                  double(photons_sent)};
    std::vector<RankFigures> figs(rank == 0 ? R : 0);
    MPI_Gather(&f, sizeof f, MPI_BYTE, figs.data(), sizeof f, MPI_BYTE, 0, m_mpi.coll);
    if (rank != 0) return;
    nlohmann::json ranks = nlohmann::json::array();
    double cpu_max = 0, cpu_sum = 0, hand = 0, sent = 0;
    for (int r = 0; r < R; ++r) {
        const RankFigures& g = figs[r];
        cpu_max = std::max(cpu_max, g.cpu_s);
        cpu_sum += g.cpu_s;
        hand += g.handovers;
        sent += g.sent;
        ranks.push_back({{"rank", r},
                         {"cpu_s", g.cpu_s},
                         {"trace_s", g.trace_s},
                         {"io_stall_s", g.io_stall_s},
                         {"message_s", g.message_s},
                         {"peak_rss_mib", g.peak_rss_mib},
                         {"sd_queries", g.rays},
                         {"handovers", g.handovers},
                         {"records_sent", g.sent},
                         {"records_received", g.received},
                         {"bytes_sent", g.sent * sizeof(render::PathState)},
                         {"bytes_received", g.received * sizeof(render::PathState)},
                         {"loads", g.loads},
                         {"evictions", g.evictions},
                         {"sub_domains", g.sub_domains},
                         {"photon_records_sent", g.photons_sent},
                         {"photon_bytes_sent", g.photons_sent * sizeof(render::photon::Photon)}});
    }
    auto& j = stats.extra["ddm"];
    j["mode"] = "mpi-bulk-synchronous";
    j["ranks"] = R;
    j["rounds"] = rounds;
    // Conservation over the job: records are created on one rank and may retire on another.
    j["records_created"] = all[0];
    j["records_retired"] = all[1];
    j["stuck_rays"] = all[2];
    j["per_rank"] = ranks;
    j["handovers"] = hand;
    j["handovers_per_path"] = stats.camera_rays ? hand / stats.camera_rays : 0.0;
    j["inter_rank_records"] = sent;
    j["bytes_per_path"] = stats.camera_rays ? sent * sizeof(render::PathState) / stats.camera_rays : 0.0;
    j["rank_busy_imbalance"] = cpu_sum > 0 ? cpu_max / (cpu_sum / R) : 1.0;
}

}  // namespace

std::unique_ptr<detail::Comm> detail::make_comm() {
    if (launched_ranks() <= 1) return std::make_unique<Comm>();
    return std::make_unique<MpiComm>();
}

#endif

}  // namespace vitrail::ddm
