// The out-of-core side of the engine (ddm/engine.h; docs/ddm.md): resident sub-models, the
// loader thread, its sweep order, the prediction of each sub-domain's inflow from the
// hand-over matrix, the eviction policy, and dropping a read file's pages.
#include "vitrail/ddm/engine.h"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace vitrail::ddm::detail {

void Run::set_resident(int sd, const SubModel* m, int64_t bytes) {
    m_slots[sd].model = m;
    m_slots[sd].state = SlotState::Resident;
    m_slots[sd].bytes = bytes;
    m_resident_bytes += bytes;
    m_counters.peak_resident_bytes = std::max(m_counters.peak_resident_bytes, m_resident_bytes);
}

void Run::enable_loading(const fs::path& folder, int64_t budget, const fs::path& spill_dir, size_t queue_cap) {
    m_folder = folder;
    m_budget = budget;
    m_spill_dir = spill_dir;
    m_queue_cap = queue_cap;
    for (int k = 0; k < m_domains; ++k) m_slots[k].bytes = m_dir.sub_models[k].resident_bytes;
}

bool Run::adopt(int sd, std::unique_ptr<SubModel> m) {
    Slot& s = m_slots[sd];
    if (s.state != SlotState::Absent || m_resident_bytes + s.bytes > m_budget) return false;
    s.owned = std::move(m);
    s.model = s.owned.get();
    s.state = SlotState::Resident;
    m_resident_bytes += s.bytes;
    m_counters.peak_resident_bytes = std::max(m_counters.peak_resident_bytes, m_resident_bytes);
    return true;
}

std::vector<std::unique_ptr<SubModel>> Run::release_loaded() {
    std::vector<std::unique_ptr<SubModel>> out(m_domains);
    for (int k = 0; k < m_domains; ++k) {
        Slot& s = m_slots[k];
        if (s.state != SlotState::Resident || !s.owned) continue;
        out[k] = std::move(s.owned);
        s.model = nullptr;
        s.state = SlotState::Absent;
        m_resident_bytes -= s.bytes;
    }
    return out;
}

double Run::predicted_inflow(int k) const {
    const auto& H = m_counters.handover_matrix;
    if (H.empty()) return 0;
    double in = 0;
    for (int j = 0; j < m_domains; ++j) {
        if (j == k || m_slots[j].state != SlotState::Resident) continue;
        const uint64_t q = m_counters.queries_per_sd[j];
        if (q == 0) continue;
        const double work = double(m_queues[j].pending()) + double(m_slots[j].in_flight) * double(m_opt.chunk_rays);
        in += work * double(H[size_t(j) * m_domains + k]) / double(q);
    }
    return in;
}

double Run::est_load_s(int k) const {
    const double bytes = double(m_dir.sub_models[k].file_bytes);
    if (m_counters.bytes_loaded > 0) return m_counters.load_s / double(m_counters.bytes_loaded) * bytes;
    return emulated_read_s(m_opt, bytes);
}

void hold_emulated_read(const DdmOptions& opt, double bytes, double t0) {
    const double left = emulated_read_s(opt, bytes) - (render::now_s() - t0);
    if (left > 0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
}

bool Run::resident_busy() const {
    for (int k = 0; k < m_domains; ++k)
        if (m_slots[k].state == SlotState::Resident && (m_queues[k].pending() > 0 || m_slots[k].in_flight > 0))
            return true;
    return false;
}

int Run::load_target(bool* fits) const {
    *fits = false;
    int best = -1;
    for (int pass = 0; pass < 2 && best < 0; ++pass) {
        const int dir = pass ? -m_sweep_dir : m_sweep_dir;
        for (int k = m_sweep_pos + dir; k >= 0 && k < m_domains; k += dir)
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
    for (int k = 0; k < m_domains; ++k)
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

bool Run::evictable(int k, size_t target_rays) const {
    const Slot& s = m_slots[k];
    return s.state == SlotState::Resident && s.in_flight == 0 && m_queues[k].pending() == 0 &&
           predicted_inflow(k) < std::max(double(m_opt.chunk_rays), 0.5 * double(target_rays));
}

void Run::loader_loop() {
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
                for (int k = 0; k < m_domains; ++k) {
                    if (!evictable(k, m_queues[target].pending())) continue;
                    const double in = predicted_inflow(k);
                    if (victim < 0 || in < victim_in ||
                        (in == victim_in && m_slots[k].last_use < m_slots[victim].last_use))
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
            // A reload skips the checksum its first load verified (8 ms of 50 at 17 MiB).
            std::unique_ptr<SubModel> model =
                read_sub_model(m_folder, m_dir, target, geometry::BuildQuality::Medium, !s.checked);
            drop_page_cache(m_folder / m_dir.sub_models[target].file);
            hold_emulated_read(m_opt, double(m_dir.sub_models[target].file_bytes), t0);
            const double dt = render::now_s() - t0;
            lk.lock();
            m_counters.load_s += dt;
            ++m_counters.loads;
            m_counters.bytes_loaded += static_cast<uint64_t>(m_dir.sub_models[target].file_bytes);
            s.owned = std::move(model);
            s.model = s.owned.get();
            s.checked = true;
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

void Run::drop_page_cache(const fs::path& file) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0) return;
    (void)::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
}

}  // namespace vitrail::ddm::detail
