// The engine's threads (ddm/engine.h): a run, its worker threads (generate work, trace chunks
// of the resident sub-domains, wait), progress and the per-thread CPU counters.
#include "vitrail/ddm/engine.h"

#include <thread>

namespace vitrail::ddm::detail {

void Run::run_round(int threads) {
    m_finished = false;
    m_done = false;
    run(threads);
}

void Run::run(int threads) {
    start_threads(threads);
    join_threads();
}

void Run::start_threads(int threads) {
    m_t0 = render::now_s();
    m_last_report = m_t0;
    if (m_counters.busy_s_per_thread.size() != static_cast<size_t>(threads))
        m_counters.busy_s_per_thread.assign(threads, 0.0);
    if (m_budget > 0) m_loader = std::thread([this] { loader_loop(); });
    for (int t = 0; t < threads; ++t) m_pool.emplace_back([this, t] { worker(t); });
}

void Run::join_threads() {
    for (auto& th : m_pool) th.join();
    m_pool.clear();
    {
        std::lock_guard<std::mutex> lk(m_mutex);
        m_done = true;
    }
    m_loader_cv.notify_all();
    if (m_loader.joinable()) m_loader.join();
    if (m_error) std::rethrow_exception(m_error);
}

void Run::start_async(int threads) {
    m_finished = false;
    m_done = false;
    m_continuous = true;
    start_threads(threads);
}

void Run::stop_async() {
    {
        std::lock_guard<std::mutex> lk(m_mutex);
        m_finished = true;
        m_continuous = false;
    }
    m_cv.notify_all();
    m_loader_cv.notify_all();
    join_threads();
}

void Run::take_outgoing(std::vector<std::vector<PathState>>& into, size_t min_records) {
    std::lock_guard<std::mutex> lk(m_mutex);
    into.resize(m_remote.size());
    for (size_t r = 0; r < m_remote.size(); ++r) {
        auto& box = m_remote[r];
        if (box.empty() || box.size() < min_records) continue;
        if (into[r].empty())
            into[r].swap(box);
        else
            into[r].insert(into[r].end(), box.begin(), box.end());
        box.clear();
    }
}

void Run::receive_async(std::vector<PathState>&& rays) {
    {
        std::lock_guard<std::mutex> lk(m_mutex);
        receive(std::move(rays));
    }
    m_cv.notify_all();
    m_loader_cv.notify_all();
}

bool Run::idle() {
    std::lock_guard<std::mutex> lk(m_mutex);
    if (m_next_item < m_items || m_live != 0) return false;
    for (const auto& box : m_remote)
        if (!box.empty()) return false;
    return true;
}

bool Run::failed() {
    std::lock_guard<std::mutex> lk(m_mutex);
    return m_error != nullptr;
}

void Run::wait_activity(double seconds) {
    std::unique_lock<std::mutex> lk(m_mutex);
    m_comm_cv.wait_for(lk, std::chrono::duration<double>(seconds));
}

bool Run::absent_has_rays() const {
    for (int k = 0; k < m_domains; ++k)
        if (m_slots[k].state != SlotState::Resident && m_queues[k].pending() > 0) return true;
    return false;
}

void Run::report_progress(std::unique_lock<std::mutex>&) {
    if (!m_cfg.progress) return;
    const double t = render::now_s();
    if (t - m_last_report < 0.25) return;
    m_last_report = t;
    if (m_rank != 0) return;
    const double f = m_items ? std::min(0.99, double(m_next_item) / m_items * 0.9) : 0.99;
    m_cfg.progress(f, m_counters.sd_queries);
}

void Run::worker(int tid) {
    Local local;
    local.out.resize(m_domains);
    local.store.resize(m_domains);
    local.queries_per_sd.assign(m_domains, 0);
    if (m_domains <= 64) local.handover_matrix.assign(size_t(m_domains) * m_domains, 0);
    const double cpu0 = thread_cpu_s();
    std::unique_lock<std::mutex> lk(m_mutex);
    try {
        for (;;) {
            if (m_error) break;
            if (m_next_item < m_items && m_live < static_cast<int64_t>(m_opt.max_live_rays)) {
                const int item = m_next_item;
                m_next_item += m_ranks;
                const uint64_t n = item_rays(item);
                m_live += n;
                m_counters.created += n;
                lk.unlock();
                generate(item, local);
                lk.lock();
                flush(local);
                m_cv.notify_all();
                m_loader_cv.notify_all();
                if (m_continuous) m_comm_cv.notify_one();
                continue;
            }
            const int sd = pick();
            if (sd >= 0) {
                Slot& slot = m_slots[sd];
                pop(sd, local.cur);
                ++slot.in_flight;
                const SubModel* model = slot.model;
                lk.unlock();
                trace_chunk(sd, *model, local);
                lk.lock();
                --slot.in_flight;
                slot.last_use = ++m_clock;
                flush(local);
                report_progress(lk);
                m_cv.notify_all();
                m_loader_cv.notify_all();
                if (m_continuous) m_comm_cv.notify_one();  // records for other ranks, or no work left
                continue;
            }
            if (m_next_item >= m_items && m_live == 0 && !m_continuous) {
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
        m_comm_cv.notify_all();
    }
    m_counters.busy_s_per_thread[tid] += thread_cpu_s() - cpu0;
}

}  // namespace vitrail::ddm::detail
