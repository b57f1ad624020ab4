// Every MPI call of vitrail (docs/ddm.md). The one render driver (render/renderer.h) runs on
// every rank over a ddm::DomainBackend whose Comm is the MpiComm below (make_comm): each run of
// this rank's engine is driven to the job's end (drive), the film is summed over the ranks by
// share_film (MPI_Allreduce of the int64 accumulators), stopping and interruption are rank 0's
// decision (broadcast), and job_stats gathers the per-rank figures on rank 0.
// Two modes of driving a run (docs/ddm.md "Exchange between ranks"):
//  - asynchronous (the default): the engine's workers trace continuously while this thread
//    sends the records bound for other ranks in batches as they fill (MPI_Isend, at most
//    DdmOptions::exchange_window_bytes in flight to one rank), receives what arrives (MPI_Iprobe)
//    and detects the end by waves of counters (Mattern 1987, the four-counter method): an idle
//    rank joins a wave (MPI_Iallreduce of its records sent and received); two consecutive waves
//    with equal totals, sent = received, mean no record is anywhere;
//  - bulk-synchronous (a check): rounds of {each rank's engine traces its owned queues to empty
//    (threads inside), MPI_Alltoallv of the ray records bound for other ranks, MPI_Allreduce of
//    the records left}; done when the sum is 0, exact because between rounds no record is in
//    transit.
// The partial films (int64 fixed point) are summed, so the image is bit-identical to a
// one-process render in both modes, whatever the order records arrive in. Photon mapping adds
// the photon exchange (ghosts), a gather of occupied-cell keys (the automatic radius), per-pass
// film sums and rank 0's stopping decision (MpiComm).
#include "vitrail/ddm/mpi_transport.h"

#include <cstdlib>
#include <list>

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
        // Errors end the job (a dead peer must not leave the others waiting).
        if (!initialised) {
            int provided = 0;
            MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
            MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
            // A rank that failed before MPI (a bad option, a file missing on its node) joins
            // this agreement from main (ddm::report_error): one line for the job, exit 2.
            detail::agree_on_start();
        }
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

    void drive(detail::Run& run, int threads) override {
        ++m_drives;
        if (run.options().async_exchange)
            drive_async(run, threads);
        else
            drive_bulk(run, threads);
    }

    // Bulk-synchronous rounds: trace the owned queues to empty, exchange the records bound for
    // other ranks, agree on the records left; done when the sum is 0.
    void drive_bulk(detail::Run& run, int threads) {
        m_async = false;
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

    // Asynchronous: the workers trace while this thread moves records (file comment). A run's
    // messages carry a tag of its parity: a rank that has seen the end of run n may send records
    // of run n + 1 to a rank still finishing run n's last wave; run n + 2 cannot start before
    // every rank has left run n.
    void drive_async(detail::Run& run, int threads) {
        m_async = true;
        using render::PathState;
        const DdmOptions& opt = run.options();
        const int R = m_mpi.ranks, tag = kTagRecords + (m_drives & 1);
        constexpr size_t rec = sizeof(PathState);
        const size_t window = std::max(opt.exchange_window_bytes, rec);
        const size_t per_msg = std::max<size_t>(1, std::min(opt.exchange_batch_records, window / rec));
        struct Send {
            MPI_Request req = MPI_REQUEST_NULL;
            std::vector<PathState> buf;
            int peer = 0;
        };
        std::list<Send> sends;
        std::vector<std::vector<PathState>> out(R), pend(R);  // taken from the engine, not yet posted
        std::vector<size_t> pend_off(R, 0), inflight(R, 0);
        unsigned long long counts[2] = {0, 0}, wave_in[2] = {0, 0}, wave_out[2] = {0, 0}, last[2] = {0, 0};
        bool have_last = false, done = false;
        MPI_Request wave = MPI_REQUEST_NULL;
        double last_flush = render::now_s();
        run.start_async(threads);
        while (!done && !run.failed()) {
            bool progressed = false;
            const double t = render::now_s();
            // Outgoing: full batches now; everything after kFlushS, or when this rank has no
            // work (a peer may be waiting for these few records).
            const bool force = t - last_flush >= kFlushS || run.idle();
            run.take_outgoing(out, force ? 1 : per_msg);
            if (force) last_flush = t;
            for (int p = 0; p < R; ++p) {
                if (out[p].empty()) continue;
                pend[p].insert(pend[p].end(), out[p].begin(), out[p].end());
                out[p].clear();
            }
            for (auto it = sends.begin(); it != sends.end();) {
                int flag = 0;
                MPI_Test(&it->req, &flag, MPI_STATUS_IGNORE);
                if (!flag) {
                    ++it;
                    continue;
                }
                inflight[it->peer] -= it->buf.size() * rec;
                it = sends.erase(it);
                progressed = true;
            }
            for (int p = 0; p < R; ++p) {  // post within each peer's window (one message always)
                while (pend_off[p] < pend[p].size()) {
                    const size_t n = std::min(per_msg, pend[p].size() - pend_off[p]);
                    if (inflight[p] > 0 && inflight[p] + n * rec > window) break;
                    Send& s = sends.emplace_back();
                    s.peer = p;
                    const auto first = pend[p].begin() + static_cast<std::ptrdiff_t>(pend_off[p]);
                    s.buf.assign(first, first + static_cast<std::ptrdiff_t>(n));
                    pend_off[p] += n;
                    MPI_Isend(s.buf.data(), static_cast<int>(n * rec), MPI_BYTE, p, tag, m_mpi.p2p, &s.req);
                    inflight[p] += n * rec;
                    counts[0] += n;
                    ++messages_sent;
                    progressed = true;
                }
                if (pend_off[p] == pend[p].size()) pend[p].clear(), pend_off[p] = 0;
            }
            for (;;) {  // incoming
                int flag = 0;
                MPI_Status st;
                MPI_Iprobe(MPI_ANY_SOURCE, tag, m_mpi.p2p, &flag, &st);
                if (!flag) break;
                int bytes = 0;
                MPI_Get_count(&st, MPI_BYTE, &bytes);
                std::vector<PathState> buf(static_cast<size_t>(bytes) / rec);
                MPI_Recv(buf.data(), bytes, MPI_BYTE, st.MPI_SOURCE, tag, m_mpi.p2p, MPI_STATUS_IGNORE);
                counts[1] += buf.size();
                ++messages_received;
                run.receive_async(std::move(buf));
                progressed = true;
            }
            bool idle = run.idle();
            for (int p = 0; p < R && idle; ++p) idle = pend[p].empty();
            // Termination (Mattern's four counters): an idle rank joins the next wave with a
            // copy of its counters; every rank sees the same results, so all end on the same one.
            if (wave == MPI_REQUEST_NULL) {
                if (idle) {
                    wave_in[0] = counts[0], wave_in[1] = counts[1];
                    MPI_Iallreduce(wave_in, wave_out, 2, MPI_UNSIGNED_LONG_LONG, MPI_SUM, m_mpi.coll, &wave);
                    ++waves;
                    progressed = true;
                }
            } else {
                int flag = 0;
                MPI_Test(&wave, &flag, MPI_STATUS_IGNORE);
                if (flag) {
                    done = have_last && wave_out[0] == wave_out[1] && wave_out[0] == last[0] && wave_out[1] == last[1];
                    last[0] = wave_out[0], last[1] = wave_out[1];
                    have_last = true;
                    progressed = true;
                }
            }
            if (!done && !progressed) {
                const double t0 = render::now_s();
                run.wait_activity(kPollS);
                if (idle) message_s += render::now_s() - t0;  // waiting for records or the end
            }
        }
        run.stop_async();  // rethrows a worker's error (run_or_abort ends the job)
        for (auto& s : sends) MPI_Wait(&s.req, MPI_STATUS_IGNORE);  // all received: complete
        sent_records += counts[0];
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
    int64_t broadcast(int64_t n) override {
        MPI_Bcast(&n, 1, MPI_INT64_T, 0, m_mpi.coll);
        return n;
    }

    void job_stats(render::RenderStats& stats, const DdmCounters& totals, double render_s, int owned) override;

    uint64_t photons_sent = 0;
    uint64_t messages_sent = 0, messages_received = 0, sent_records = 0;
    int waves = 0;

private:
    static constexpr int kTagRecords = 10;     // and 11: a run's records, by the run's parity
    static constexpr double kFlushS = 0.002;   // a partial batch waits at most this long
    static constexpr double kPollS = 0.0005;   // MPI polled at least this often
    MpiSession m_mpi;
    int m_drives = 0;
    bool m_async = true;
};

// Per-rank figures gathered on rank 0 for --stats.
struct RankFigures {
    double cpu_s, trace_s, io_stall_s, message_s, peak_rss_mib;
    double rays, handovers, sent, received, loads, evictions, sub_domains, rounds, photons_sent, messages_sent,
        messages_received;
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
                  double(m_async ? waves : rounds),
                  double(photons_sent),
                  double(messages_sent),
                  double(messages_received)};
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
                         {"messages_sent", g.messages_sent},
                         {"messages_received", g.messages_received},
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
    j["mode"] = m_async ? "mpi-asynchronous" : "mpi-bulk-synchronous";
    j["ranks"] = R;
    // Bulk: exchange rounds; asynchronous: termination waves (two after the last record).
    j[m_async ? "termination_waves" : "rounds"] = m_async ? waves : rounds;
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
