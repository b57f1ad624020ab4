#include "vitrail/ddm/ddm_renderer.h"

#include <algorithm>
#include <exception>

#include "vitrail/core/error.h"
#include "vitrail/ddm/engine.h"
#include "vitrail/ddm/photon_backend.h"
#include "vitrail/ddm/session.h"

namespace vitrail::ddm {
using render::PathState;

namespace detail {

nlohmann::json ddm_stats(const DdmCounters& c, int64_t live, const Directory& dir, const DdmOptions& opt,
                         uint64_t camera_rays) {
    const bool budget = opt.memory_budget_bytes > 0;
    double busy_max = 0, busy_sum = 0;
    for (double b : c.busy_s_per_thread) busy_max = std::max(busy_max, b), busy_sum += b;
    const double busy_mean = c.busy_s_per_thread.empty() ? 0 : busy_sum / c.busy_s_per_thread.size();
    nlohmann::json j;
    j["mode"] = budget ? "threads-out-of-core" : "threads";
    j["domains"] = dir.domains;
    j["records_created"] = c.created;
    j["records_retired"] = c.retired;
    j["live_at_end"] = live;
    j["handovers"] = c.handovers;
    j["records_sent"] = c.sent;
    j["records_received"] = c.received;
    j["bytes_sent"] = c.sent * sizeof(PathState);
    j["bytes_received"] = c.received * sizeof(PathState);
    j["handovers_per_path"] = camera_rays ? double(c.handovers) / camera_rays : 0.0;
    j["sd_queries"] = c.sd_queries;
    j["queries_per_sd"] = c.queries_per_sd;
    j["stuck_rays"] = c.stuck;
    j["loads"] = c.loads;
    j["evictions"] = c.evictions;
    j["bytes_loaded"] = c.bytes_loaded;
    j["load_s"] = c.load_s;
    j["io_stall_s"] = c.io_stall_s;
    j["spilled_records"] = c.spilled_records;
    j["spill_bytes"] = c.spill_bytes;
    j["peak_resident_sub_model_bytes"] = c.peak_resident_bytes;
    j["memory_budget_bytes"] = opt.memory_budget_bytes;
    j["cpu_s"] = busy_sum;
    j["busy_s_per_thread"] = c.busy_s_per_thread;
    j["busy_imbalance"] = busy_mean > 0 ? busy_max / busy_mean : 1.0;
    j["duplicated_triangles"] = dir.duplicated_triangles();
    j["peak_rss_mib"] = render::peak_rss_mib();
    return j;
}

void fill_stats(Run& run, const Directory& dir, const DdmOptions& opt, double trace_s, int threads,
                const render::Film& film, render::RenderStats& stats) {
    const auto& cam = run.scene().camera;
    const render::KernelCounters& kc = run.kernel_counters();
    stats.phase_s["trace"] = trace_s;
    render::record_counters(kc, stats);
    stats.samples = uint64_t(cam.width) * cam.height * run.scene().settings.spp;
    stats.mrays_per_s = trace_s > 0 ? kc.rays() / trace_s / 1e6 : 0;
    stats.threads = threads;
    stats.film_bytes = static_cast<int64_t>(film.memory_bytes());
    stats.film_overflow = film.overflowed();
    stats.extra["ddm"] = ddm_stats(run.counters(), run.live(), dir, opt, stats.camera_rays);
}

bool is_photon_integrator(const scene::Scene& scene) {
    return scene.settings.integrator == scene::IntegratorKind::Photon || scene.settings.integrator == scene::IntegratorKind::Sppm;
}

std::unique_ptr<render::Film> render_photon_domains(const scene::Scene& scene, const Session& session, const DdmOptions& opt,
                                                    Comm& comm, render::RenderStats& stats, DdmCounters* counters_out) {
    render::RenderOptions ro;
    ro.threads = session.threads();
    ro.spectral_bins = opt.spectral_bins;
    if (comm.rank() == 0) {
        ro.on_progress = opt.on_progress;
        ro.on_intermediate = opt.on_intermediate;
    }
    DdmPhotonBackend backend(scene, session, opt, comm);
    auto film = render::photon::render_photon_with(scene, ro, stats, backend);
    nlohmann::json j = ddm_stats(backend.totals(), backend.live_at_end(), session.directory(), opt, stats.camera_rays);
    // Hand-overs of the camera runs per camera path, of the photon runs per photon (summed
    // over ranks; the MPI driver sums the totals themselves).
    const DdmCounters& ph = backend.photon_totals();
    const uint64_t photon_handovers = comm.sum(ph.handovers), all_handovers = comm.sum(backend.totals().handovers);
    const double shot = stats.extra.value("photons_shot", 0.0);
    j["photon_handovers"] = photon_handovers;
    j["handovers_per_photon"] = shot > 0 ? photon_handovers / shot : 0.0;
    j["camera_handovers_per_path"] =
        stats.camera_rays ? double(all_handovers - photon_handovers) / double(stats.camera_rays) : 0.0;
    j["photon_ghosts"] = comm.sum(backend.ghosts());
    stats.extra["ddm"] = j;
    stats.phase_s["sub_models"] = session.setup_s();
    if (counters_out) *counters_out = backend.totals();
    return film;
}

}  // namespace detail

std::unique_ptr<render::Film> render_domains(const scene::Scene& scene, SubModelSource src, const DdmOptions& opt,
                                             render::RenderStats& stats, DdmCounters* counters_out) {
    if (!src.directory) throw std::logic_error("render_domains: no directory");
    detail::Session session(*src.directory, src, opt, 0, 1);
    if (detail::is_photon_integrator(scene)) {
        detail::Comm comm;
        return detail::render_photon_domains(scene, session, opt, comm, stats, counters_out);
    }
    const auto& cam = scene.camera;
    auto film = std::make_unique<render::Film>(cam.width, cam.height, scene.reference_luminance(),
                                               spectral::Observer::cie1931(), scene.settings.wavelengths,
                                               opt.spectral_bins);
    detail::Run run(scene, session.directory(), opt, *film);
    session.attach(run);
    const double t0 = render::now_s();
    run.run(session.threads());
    const double trace_s = render::now_s() - t0;
    detail::fill_stats(run, session.directory(), opt, trace_s, session.threads(), *film, stats);
    stats.phase_s["sub_models"] = session.setup_s();
    if (counters_out) *counters_out = run.counters();
    if (opt.on_progress) opt.on_progress({1.0, trace_s, stats.rays});
    return film;
}

}  // namespace vitrail::ddm
