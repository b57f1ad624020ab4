// `vitrail render` options of the domain decomposition (--domains, --memory-budget), loading
// the replicated part of a partition folder, and the choice of the render backend: the whole
// scene (render::SceneBackend) or the decomposition (ddm::DomainBackend: threads, out of core,
// MPI ranks). The one driver, render::render, does the rest.
#include <filesystem>

#include "render_options.h"
#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/mpi_transport.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/ddm/replicated_file.h"
#include "vitrail/render/scene_backend.h"

namespace vitrail::app {
namespace fs = std::filesystem;

void add_domain_options(CLI::App& cmd, DomainArgs& a) {
    cmd.add_option("--domains", a.domains,
                   "Sub-domains the scene is cut into (1: no decomposition; a partition folder brings its own)")
        ->capture_default_str();
    cmd.add_option("--memory-budget", a.memory_budget_mib,
                   "Resident sub-model budget in MiB per process (0: all resident); sub-models are swapped");
    cmd.add_option("--owners", a.owners,
                   "Under mpirun: sub-domains go to ranks by predicted cost (cost) or k % ranks (round-robin)")
        ->capture_default_str();
    cmd.add_option("--exchange", a.exchange,
                   "Under mpirun: records sent in batches as they fill, the end detected by counter waves (async), "
                   "or rounds of all-to-all exchange (bulk); the same image")
        ->capture_default_str();
    cmd.add_option("--exchange-window", a.exchange_window_kib,
                   "Under mpirun, async: KiB of records in flight to one rank at most (at least one record)")
        ->capture_default_str();
}

bool is_partition_folder(const std::string& arg) {
    std::error_code ec;
    return !arg.empty() && fs::is_directory(arg, ec) && ddm::is_partition_dir(arg);
}

scene::Scene load_render_scene(const std::string& arg, const SceneArgOptions& so, const DomainArgs&) {
    if (!is_partition_folder(arg)) return load_scene_arg(arg, so);
    const ddm::Directory d = ddm::read_directory(arg);
    // The replicated part: the source scene's description (camera, settings, materials, lights)
    // is read again, its geometry is not: the partition's replicated file (emitters, portals,
    // the full scene's bounds) stands in for the mesh files, so no process holds it whole.
    SceneArgOptions src_opt = so;
    std::string src;
    try {
        src = d.source.value("scene", "");
        src_opt.bays = d.source.value("bays", so.bays);
        const std::string up = d.source.value("up", std::string(1, so.up_axis));
        src_opt.up_axis = up.empty() ? 'y' : up[0];
    } catch (const nlohmann::json::exception& e) {
        input_error("{}/partition.json: malformed source: {}", arg, e.what());
    }
    return ddm::load_replicated_scene(arg, d, [&](const scene::LoadOptions& lo) {
        SceneArgOptions o = src_opt;
        o.load = lo;
        return load_scene_arg(src, o);
    });
}

std::unique_ptr<render::Film> render_with_domains(const scene::Scene& scene, const render::RenderOptions& ro,
                                                  const DomainArgs& a, render::RenderStats& stats) {
    if (a.memory_budget_mib < 0) input_error("--memory-budget: {} MiB is negative", a.memory_budget_mib);
    if (a.domains < 1 || a.domains > 4096) input_error("--domains: {} is outside [1, 4096]", a.domains);
    if (a.owners != "cost" && a.owners != "round-robin")
        input_error("--owners: '{}' is not cost or round-robin", a.owners);
    if (a.exchange != "async" && a.exchange != "bulk") input_error("--exchange: '{}' is not async or bulk", a.exchange);
    if (!(a.exchange_window_kib > 0) || a.exchange_window_kib > 16777216)
        input_error("--exchange-window: {} KiB is outside (0, 16777216]", a.exchange_window_kib);
    if (a.memory_budget_mib > 0) writable_temp_dir("--memory-budget");  // spills go there
    const bool folder = is_partition_folder(scene.source);
    if (!folder && a.domains == 1 && a.memory_budget_mib == 0 && ddm::launched_ranks() <= 1) {
        render::SceneBackend backend(scene, ro);
        return render::render(scene, ro, stats, backend);
    }

    ddm::DdmOptions o;
    o.memory_budget_bytes = static_cast<int64_t>(a.memory_budget_mib * 1048576.0);
    o.balance_owners = a.owners == "cost";
    o.async_exchange = a.exchange == "async";
    o.exchange_window_bytes = static_cast<size_t>(a.exchange_window_kib * 1024.0);
    ddm::Directory dir;
    ddm::Partition part;
    ddm::SubModelSource src;
    if (folder) {
        dir = ddm::read_directory(scene.source);
        if (a.domains != 1 && a.domains != dir.domains)
            input_error("--domains {}: the partition {} has {} sub-domains", a.domains, scene.source, dir.domains);
        src.directory = &dir;
        src.folder = scene.source;
        // The scene is the folder's replicated part (load_render_scene): its figures of the
        // full scene, read again with the directory.
        const ddm::ReplicatedFigures figures = ddm::read_replicated_file(scene.source, dir).figures;
        return ddm::render_domains(scene, figures, src, ro, o, stats);  // nullptr on MPI ranks other than 0
    } else {
        part = ddm::partition_scene(scene, a.domains);
        src.directory = &part.directory;
        src.in_memory = &part.sub_models;
    }
    return ddm::render_domains(scene, src, ro, o, stats);  // nullptr on MPI ranks other than 0
}

}  // namespace vitrail::app
