#include "vitrail/ddm/session.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/ddm/engine.h"

namespace vitrail::ddm::detail {
namespace fs = std::filesystem;

namespace {
fs::path temp_directory() {
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    if (ec) input_error("temporary directory (TMPDIR): {}", ec.message());
    return tmp;
}
}  // namespace

TempFolder::TempFolder(const std::string& tag) {
    static std::atomic<int> counter{0};
    std::error_code ec;
    const fs::path p = temp_directory() / fmt::format("vitrail-ddm-{}-{}-{}", getpid(), tag, counter++);
    if (!fs::create_directories(p, ec) || ec)
        input_error("{}: cannot create a temporary folder (TMPDIR): {}", p.string(), ec ? ec.message() : "exists");
    m_path = p;
}

TempFolder::~TempFolder() {
    std::error_code ec;
    if (!m_path.empty()) fs::remove_all(m_path, ec);
}

TempFolder& TempFolder::operator=(TempFolder&& o) noexcept {
    if (this != &o) {
        std::error_code ec;
        if (!m_path.empty()) fs::remove_all(m_path, ec);
        m_path = std::move(o.m_path);
        o.m_path.clear();
    }
    return *this;
}

void Comm::drive(Run& run, int threads) { run.run(threads); }

Session::Session(const Directory& dir, SubModelSource src, const DdmOptions& opt, int threads, int rank, int ranks,
                 const std::vector<geometry::Visibility>& visibility)
    : m_dir(dir), m_opt(opt), m_rank(rank), m_ranks(ranks), m_owners(round_robin_owners(dir.domains, ranks)) {
    m_dir.material_visibility = visibility;
    const int K = m_dir.domains;
    const bool budget = opt.memory_budget_bytes > 0;
    if (budget && opt.memory_budget_bytes < m_dir.largest_resident_bytes())
        input_error(
            "--memory-budget: {:.2f} MiB is smaller than the largest sub-model ({:.2f} MiB resident); "
            "use more --domains or a larger budget",
            opt.memory_budget_bytes / 1048576.0, m_dir.largest_resident_bytes() / 1048576.0);
    if (budget && src.folder.empty() && ranks > 1)
        input_error(
            "--memory-budget under mpirun needs a partition folder (vitrail partition SCENE --domains K -o DIR)");
    const double t0 = render::now_s();
    m_folder = src.folder;
    if (budget) {
        if (m_folder.empty()) {
            // A scene partitioned in memory: write its sub-models out, keep none resident.
            if (!src.in_memory) throw std::logic_error("Session: no sub-models");
            m_temp_models = TempFolder("models");
            for (int k = 0; k < K; ++k) {
                m_dir.sub_models[k].file = fmt::format("sd_{:04d}.vsm", k);
                m_dir.sub_models[k].file_bytes =
                    write_sub_model(*(*src.in_memory)[k], m_dir, m_temp_models.path() / m_dir.sub_models[k].file);
            }
            src.in_memory->clear();
            m_folder = m_temp_models.path();
        } else {
            check_owned_files();
        }
        // Spill files are unnamed (engine_queues.cpp: open_spill_file): no folder of their own to leave behind.
        if (opt.spill_dir.empty()) {
            m_spill = temp_directory();
        } else {
            m_spill = opt.spill_dir;
            fs::create_directories(m_spill);
        }
        m_queue_cap = opt.queue_memory_records;
        if (m_queue_cap == 0)
            m_queue_cap = std::max<size_t>(
                4096, static_cast<size_t>(opt.memory_budget_bytes / 4 / sizeof(render::PathState) / K));
    } else if (src.in_memory) {
        // Every process partitioned the whole scene: under MPI each keeps every sub-model, so
        // that any may become its own when the owners change (set_owners).
        m_models = src.in_memory;
    } else {
        m_loaded.resize(K);
        for (int k = 0; k < K; ++k) {
            if (!owns(k)) continue;
            const double r0 = render::now_s();
            m_loaded[k] = read_sub_model(m_folder, m_dir, k);
            hold_emulated_read(opt, double(m_dir.sub_models[k].file_bytes), r0);
        }
        m_models = &m_loaded;
    }
    m_threads = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    m_setup_s = render::now_s() - t0;
}

// Out of core the sub-models are read during the render (by the loader thread): a missing or
// truncated file this process may own is found here, before rendering (under MPI any sub-domain
// may become this rank's when the owners change: every file is checked; where only some ranks
// see an error, the ranks agree on it after loading: mpi_errors.h).
void Session::check_owned_files() const {
    for (int k = 0; k < m_dir.domains; ++k) {
        const fs::path f = m_folder / m_dir.sub_models[k].file;
        std::error_code ec;
        if (!fs::is_regular_file(f, ec)) input_error("{}: cannot open the sub-model file", f.string());
        const auto size = fs::file_size(f, ec);
        if (ec || static_cast<int64_t>(size) != m_dir.sub_models[k].file_bytes)
            input_error("{}: truncated or altered sub-model file ({} bytes, partition.json says {})", f.string(),
                        ec ? 0 : size, m_dir.sub_models[k].file_bytes);
    }
}

void Session::detach(Run& run) const {
    if (m_opt.memory_budget_bytes > 0) m_kept = run.release_loaded();
}

int Session::set_owners(OwnerMap owners) {
    if (owners.domains() != m_owners.domains()) throw std::logic_error("Session::set_owners: one owner per sub-domain");
    m_owners = std::move(owners);
    int read = 0;
    const bool budget = m_opt.memory_budget_bytes > 0;
    for (int k = 0; k < m_dir.domains; ++k) {
        if (budget) {
            if (!owns(k) && k < static_cast<int>(m_kept.size())) m_kept[k].reset();
        } else if (m_models == &m_loaded) {
            if (owns(k) && !m_loaded[k]) m_loaded[k] = read_sub_model(m_folder, m_dir, k), ++read;
            if (!owns(k)) m_loaded[k].reset();
        }
    }
    return read;
}

void Session::attach(Run& run) const {
    if (m_ranks > 1) run.set_ranks(m_rank, m_ranks, m_owners);
    if (m_opt.memory_budget_bytes > 0) {
        run.enable_loading(m_folder, m_opt.memory_budget_bytes, m_spill, m_queue_cap);
        for (size_t k = 0; k < m_kept.size(); ++k)
            if (m_kept[k]) run.adopt(static_cast<int>(k), std::move(m_kept[k]));
        m_kept.clear();
        return;
    }
    for (int k = 0; k < m_dir.domains; ++k)
        if (owns(k)) run.set_resident(k, (*m_models)[k].get(), (*m_models)[k]->resident_bytes());
}

}  // namespace vitrail::ddm::detail
