// The engine's queues and routing between ranks (ddm/engine.h): per-sub-domain queues of
// records (spilled to a file while the sub-domain is absent under a budget), the outboxes of
// other ranks' sub-domains, the choice of the next sub-domain to trace, and the merge of a
// worker's local output and counters. Called with the engine's mutex held.
#include "vitrail/ddm/engine.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>

#include "vitrail/core/error.h"

namespace vitrail::ddm::detail {

namespace {

// A queue's spill file: made in the spill folder and unlinked at once, so that no exit path
// (an exception, a signal, not even SIGKILL) leaves it behind; the stream holds it until closed.
std::FILE* open_spill_file(const fs::path& dir) {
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

}  // namespace

void Run::set_ranks(int rank, int ranks, OwnerMap owners) {
    if (owners.domains() != m_domains) throw std::logic_error("Run::set_ranks: one owner per sub-domain");
    m_owners = std::move(owners);
    m_rank = rank;
    m_ranks = ranks;
    m_round_mode = ranks > 1;
    m_next_item = rank;
    m_remote.assign(ranks, {});
}

void Run::receive(std::vector<PathState>&& rays) {
    const uint64_t n = rays.size();
    m_counters.received += n;
    std::vector<std::vector<PathState>> by_sd(m_domains);
    for (const auto& r : rays) {
        if (r.sd >= m_domains || !owns(r.sd))
            throw std::runtime_error("received a ray for a sub-domain this rank does not own");
        by_sd[r.sd].push_back(r);
    }
    for (int k = 0; k < m_domains; ++k) push(k, std::move(by_sd[k]));
    m_live += n;
}

void Run::push(int sd, std::vector<PathState>&& rays) {
    if (rays.empty()) return;
    if (!owns(sd)) {
        m_counters.sent += rays.size();
        m_live -= rays.size();
        if (m_owners.second[sd] < 0) {
            auto& box = m_remote[m_owners.first[sd]];
            box.insert(box.end(), rays.begin(), rays.end());
        } else {
            for (const PathState& r : rays) m_remote[m_owners.pick(sd, r.pixel, r.sample, r.branch)].push_back(r);
        }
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

void Run::pop(int sd, std::vector<PathState>& out) {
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
        if (std::fread(out.data(), sizeof(PathState), n, q.spill) != n)
            throw std::runtime_error("spill file read failed");
        q.spill_read += n;
        if (q.spill_read == q.spill_written) {
            q.spill_read = q.spill_written = 0;
            if (ftruncate(fileno(q.spill), 0) != 0) throw std::runtime_error("spill file truncate failed");
        }
    }
}

int Run::pick() {
    if (m_active >= 0 && m_slots[m_active].state == SlotState::Resident && m_queues[m_active].pending() > 0)
        return m_active;
    int best = -1;
    size_t best_n = 0;
    for (int k = 0; k < m_domains; ++k) {
        if (m_slots[k].state != SlotState::Resident) continue;
        const size_t n = m_queues[k].pending();
        if (n > best_n) best = k, best_n = n;
    }
    if (best >= 0) m_active = best;
    return best;
}

void Run::flush(Local& local) {
    for (int k = 0; k < m_domains; ++k)
        if (!local.out[k].empty()) push(k, std::move(local.out[k]));
    m_live += local.live_delta();
    m_kc += local.kc;
    m_pc += local.pc;
    m_mc += local.mc;
    local.pc = {};
    local.mc = {};
    for (int k = 0; k < static_cast<int>(local.store.size()); ++k) {
        for (int m = 0; m < 2; ++m) {
            auto& from = m ? local.store[k].caustic : local.store[k].global;
            auto& to = m ? m_store[k].caustic : m_store[k].global;
            to.insert(to.end(), from.begin(), from.end());
            from.clear();
        }
    }
    m_counters.created += local.created;
    m_counters.retired += local.retired;
    m_counters.handovers += local.handovers;
    m_counters.sd_queries += local.queries;
    m_counters.stuck += local.stuck;
    for (int k = 0; k < m_domains; ++k) m_counters.queries_per_sd[k] += local.queries_per_sd[k];
    std::fill(local.queries_per_sd.begin(), local.queries_per_sd.end(), 0);
    if (!local.handover_matrix.empty()) {
        if (m_counters.handover_matrix.empty()) m_counters.handover_matrix.assign(local.handover_matrix.size(), 0);
        for (size_t i = 0; i < local.handover_matrix.size(); ++i)
            m_counters.handover_matrix[i] += local.handover_matrix[i];
        std::fill(local.handover_matrix.begin(), local.handover_matrix.end(), 0);
    }
    local.kc = {};
    local.created = local.retired = local.handovers = local.queries = local.stuck = 0;
}

}  // namespace vitrail::ddm::detail
