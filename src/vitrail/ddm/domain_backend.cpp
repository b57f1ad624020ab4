#include "vitrail/ddm/domain_backend.h"

#include <algorithm>
#include <stdexcept>

#include "vitrail/ddm/engine.h"
#include "vitrail/ddm/owners.h"
#include "vitrail/ddm/session.h"
#include "vitrail/render/photon/photon_tracer.h"

namespace vitrail::ddm {
namespace detail {

void accumulate(DdmCounters& t, const DdmCounters& c) {
    t.created += c.created;
    t.retired += c.retired;
    t.handovers += c.handovers;
    t.sent += c.sent;
    t.received += c.received;
    t.sd_queries += c.sd_queries;
    t.stuck += c.stuck;
    t.loads += c.loads;
    t.evictions += c.evictions;
    t.bytes_loaded += c.bytes_loaded;
    t.spilled_records += c.spilled_records;
    t.spill_bytes += c.spill_bytes;
    t.io_stall_s += c.io_stall_s;
    t.load_s += c.load_s;
    t.peak_resident_bytes = std::max(t.peak_resident_bytes, c.peak_resident_bytes);
    auto add = [](auto& a, const auto& b) {
        if (a.size() < b.size()) a.resize(b.size(), 0);
        for (size_t i = 0; i < b.size(); ++i) a[i] += b[i];
    };
    add(t.busy_s_per_thread, c.busy_s_per_thread);
    add(t.queries_per_sd, c.queries_per_sd);
    add(t.handover_matrix, c.handover_matrix);
}

void sub_domains_near(const Directory& dir, Vec3f p, float h, std::vector<int>& out) {
    out.clear();
    int stack[128];
    int n = 0;
    stack[n++] = 0;
    while (n > 0) {
        const KdNode& node = dir.nodes[stack[--n]];
        if (node.leaf >= 0) {
            out.push_back(node.leaf);
            continue;
        }
        const float x = p[node.axis];
        if (x - h < node.plane && n < 128) stack[n++] = node.left;
        if (x + h >= node.plane && n < 128) stack[n++] = node.right;
    }
    std::sort(out.begin(), out.end());
}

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

}  // namespace detail

using detail::Run;
using render::photon::Photon;
using render::photon::PhotonMap;

DomainBackend::DomainBackend(const scene::Scene& scene, SubModelSource src, const render::RenderOptions& ro,
                             const DdmOptions& opt)
    : DomainBackend(scene, nullptr, src, ro, opt) {}

DomainBackend::DomainBackend(const scene::Scene& part, const ReplicatedFigures& figures, SubModelSource src,
                             const render::RenderOptions& ro, const DdmOptions& opt)
    : DomainBackend(part, &figures, src, ro, opt) {}

DomainBackend::DomainBackend(const scene::Scene& scene, const ReplicatedFigures* figures, const SubModelSource& src,
                             const render::RenderOptions& ro, const DdmOptions& opt)
    : m_scene(scene), m_figures(figures), m_opt(opt) {
    if (!src.directory) throw std::logic_error("DomainBackend: no directory");
    uint64_t triangles = 0;
    for (const auto& m : scene.meshes) triangles += m.triangle_count();
    if (!figures && triangles != src.directory->scene_triangles)
        throw std::logic_error("DomainBackend: the scene holds part of the partition's triangles, without its figures");
    m_comm = detail::make_comm();
    // Loading may fail on some ranks only (a sub-model file one rank owns): every rank learns it.
    m_comm->agree_on_errors([&] {
        m_session =
            std::make_unique<detail::Session>(*src.directory, src, m_opt, ro.threads, m_comm->rank(), m_comm->ranks(),
                                              scene.material_visibility);
    });
    m_t0 = render::now_s();
}

DomainBackend::~DomainBackend() {
    m_session.reset();  // before MPI is finalised (m_comm)
}

bool DomainBackend::writes_image() const { return m_comm->rank() == 0; }
int DomainBackend::threads() const { return m_session->threads(); }
void DomainBackend::share_film(render::Film& film) { m_comm->sum_film(film); }
bool DomainBackend::agree(bool stop) { return m_comm->broadcast(stop); }
int64_t DomainBackend::agree_count(int64_t n) { return m_comm->broadcast(n); }
bool DomainBackend::rounds_are_costly() const { return m_opt.memory_budget_bytes > 0; }
void DomainBackend::guard(const std::function<void()>& render) { m_comm->run_or_abort(render); }

namespace {
// Each sub-model's bytes once loaded (arrays and BVH), by sub-domain.
std::vector<int64_t> resident_bytes(const Directory& dir) {
    std::vector<int64_t> b;
    for (const auto& sm : dir.sub_models) b.push_back(sm.resident_bytes);
    return b;
}

// The BVH queries of a run per sub-domain, summed over the ranks.
std::vector<double> run_costs(detail::Comm& comm, const DdmCounters& c, double scale) {
    std::vector<double> q(c.queries_per_sd.begin(), c.queries_per_sd.end());
    comm.sum(q);
    for (double& x : q) x *= scale;
    return q;
}
}  // namespace

void DomainBackend::run(Run& r, bool photons, DdmCounters* also) {
    m_session->attach(r);
    m_comm->drive(r, m_session->threads());
    m_session->detach(r);
    m_in_flight = r.live();
    detail::accumulate(m_totals, r.counters());
    if (also) detail::accumulate(*also, r.counters());
    m_live += r.live();
    if (m_comm->ranks() > 1 && m_opt.balance_owners)
        (photons ? m_cost_photon : m_cost_camera) = run_costs(*m_comm, r.counters(), 1.0);
}

std::vector<double> DomainBackend::pilot(int samples) {
    const int stride = std::max(1, m_opt.pilot_stride);
    render::Film film(m_scene.camera.width, m_scene.camera.height, 1.0, spectral::Observer::cie1931(),
                      m_scene.settings.wavelengths);
    // Photon mapping's camera runs trace direct light and gathering: the direct kernels.
    const bool direct = m_scene.settings.integrator == scene::IntegratorKind::Photon ||
                        m_scene.settings.integrator == scene::IntegratorKind::Sppm;
    const render::Kernels kernels(m_scene, film, direct);
    detail::PassConfig cfg;
    cfg.samples = 1;
    cfg.item_stride = stride;
    Run r(m_scene, m_session->directory(), m_opt, render::RecordKernels{&kernels}, std::move(cfg));
    m_session->attach(r);
    m_comm->drive(r, m_session->threads());
    m_session->detach(r);
    if (r.live() != 0) throw std::logic_error("DomainBackend: the pilot left records");
    detail::accumulate(m_pilot_totals, r.counters());
    // Its CPU time is this rank's work (rank busy seconds), its records and queries are not the render's.
    DdmCounters busy;
    busy.busy_s_per_thread = r.counters().busy_s_per_thread;
    detail::accumulate(m_totals, busy);
    return run_costs(*m_comm, r.counters(), double(stride) * samples);
}

void DomainBackend::balance_owners(int samples) {
    const int R = m_comm->ranks();
    if (R <= 1 || !m_opt.balance_owners) return;
    if (m_in_flight != 0) throw std::logic_error("DomainBackend: owners may change only when no record is left");
    if (m_cost_camera.empty()) m_cost_camera = pilot(samples);
    std::vector<double> cost = m_cost_camera;
    if (m_scene.settings.integrator == scene::IntegratorKind::Sppm)
        for (size_t k = 0; k < m_cost_photon.size(); ++k) cost[k] += m_cost_photon[k];
    // Under a memory budget a rank should hold no more sub-models than fit in it (the budget
    // is per process): beyond it, its owned sub-models would be swapped (docs/ddm.md "Owners").
    const std::vector<int64_t> bytes = resident_bytes(m_session->directory());
    const int64_t cap = m_opt.memory_budget_bytes;
    const double now = owner_imbalance(cost, m_session->owners(), R);
    OwnerMap next = balanced_owners(cost, R, m_opt.split_hot_sub_domains, bytes, cap);
    const double then = owner_imbalance(cost, next, R);
    m_predicted_imbalance = now;
    // Hysteresis: a change reads sub-models again; LPT over slightly different costs may
    // shuffle the owners for nothing. A map that brings a rank back within the budget is taken.
    const bool fits_now = cap <= 0 || owner_max_bytes(bytes, m_session->owners(), R) <= cap;
    const bool fits_then = cap <= 0 || owner_max_bytes(bytes, next, R) <= cap;
    if (then * 1.03 >= now && (fits_now || !fits_then)) return;
    m_owner_reads += m_session->set_owners(std::move(next));
    ++m_owner_changes;
    m_predicted_imbalance = then;
}

double DomainBackend::non_specular_area_m2() const {
    return m_figures ? m_figures->non_specular_area_m2 : render::photon::non_specular_area_m2(m_scene);
}

std::span<const uint32_t> DomainBackend::traced_prims() const {
    if (m_figures) return m_figures->full_prim;
    return {};  // the full scene's ids are those of the sub-models
}

render::PassPhotons DomainBackend::trace_photons(const render::photon::PhotonKernels& kernels) {
    const double t0 = render::now_s();
    m_photon_passes = true;
    render::RecordKernels rk;
    rk.photons = &kernels;
    Run r(m_scene, m_session->directory(), m_opt, rk);
    run(r, true, &m_photon_totals);
    m_stores = std::move(r.photon_stores());
    uint64_t g = 0, c = 0;
    for (const auto& s : m_stores) g += s.global.size(), c += s.caustic.size();
    const auto& pc = r.photon_counters();
    render::PassPhotons out;
    out.stored_global = m_comm->sum(g);
    out.stored_caustic = m_comm->sum(c);
    out.rejected = m_comm->sum(pc.rejected);
    out.rays = m_comm->sum(pc.rays);
    out.trace_s = render::now_s() - t0;
    return out;
}

uint64_t DomainBackend::occupied_cells(bool caustic, float s) {
    std::vector<uint64_t> keys;
    for (const auto& st : m_stores) render::photon::append_cell_keys(caustic ? st.caustic : st.global, s, keys);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    m_comm->gather_all(keys);
    std::sort(keys.begin(), keys.end());
    return static_cast<uint64_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

void DomainBackend::build_maps(const render::photon::MapSettings& ms) {
    // The camera runs read the maps where they are built: their owners are chosen now.
    balance_owners(1);
    const Directory& dir = m_session->directory();
    const int domains = dir.domains, ranks = m_comm->ranks();
    // A query point lies in its sub-domain's box up to rounding of the hit point: a margin.
    const float halo = ms.halo_m() * 1.001f + 1e-5f * length(dir.root.diagonal());
    std::vector<int> near;
    m_global.assign(domains, PhotonMap());
    m_caustic.assign(domains, PhotonMap());
    m_ghosts = 0;
    for (int map = 0; map < 2; ++map) {
        if (map == 1 && !ms.caustic) break;
        std::vector<std::vector<Photon>> lists(domains);
        std::vector<std::vector<Photon>> out(ranks);
        for (int sd = 0; sd < static_cast<int>(m_stores.size()); ++sd) {
            auto& stored = map ? m_stores[sd].caustic : m_stores[sd].global;
            for (const Photon& ph : stored) {
                detail::sub_domains_near(dir, ph.position(), halo, near);
                for (int to : near) {
                    Photon copy = ph;
                    if (to != sd) {
                        copy.flags |= render::photon::kPhotonGhost;
                        ++m_ghosts;
                    }
                    // To every owner of `to` (two for a split sub-domain: both read its maps).
                    const OwnerMap& own = m_session->owners();
                    if (m_session->owns(to)) lists[to].push_back(copy);
                    copy.reserved = static_cast<uint16_t>(to);  // the destination, for the exchange
                    for (int r : {own.first[to], own.second[to]})
                        if (r >= 0 && r != m_comm->rank()) out[r].push_back(copy);
                }
            }
            stored.clear();
            stored.shrink_to_fit();
        }
        for (Photon& copy : m_comm->exchange(out)) {
            const int to = copy.reserved;
            copy.reserved = 0;
            if (to >= domains || !m_session->owns(to))
                throw std::runtime_error("received a photon for a sub-domain this rank does not own");
            lists[to].push_back(copy);
        }
        const float cell = map ? ms.caustic_radius : ms.global_radius;
        for (int sd = 0; sd < domains; ++sd)
            if (m_session->owns(sd)) (map ? m_caustic : m_global)[sd] = PhotonMap(std::move(lists[sd]), cell, ms.knn);
    }
    m_total_global = 0;
    m_total_caustic = 0;
    for (int sd = 0; sd < domains; ++sd) {
        if (m_session->owners().first[sd] != m_comm->rank()) continue;  // each sub-domain counted once
        for (const Photon& ph : m_global[sd].photons())
            m_total_global += (ph.flags & render::photon::kPhotonGhost) ? 0 : 1;
        for (const Photon& ph : m_caustic[sd].photons())
            m_total_caustic += (ph.flags & render::photon::kPhotonGhost) ? 0 : 1;
    }
    m_total_global = m_comm->sum(m_total_global);
    m_total_caustic = m_comm->sum(m_total_caustic);
    m_stores.clear();
}

uint64_t DomainBackend::map_bytes() {
    uint64_t bytes = 0;
    for (size_t sd = 0; sd < m_global.size(); ++sd) bytes += m_global[sd].memory_bytes() + m_caustic[sd].memory_bytes();
    return m_comm->sum(bytes);
}

void DomainBackend::camera_pass(const render::RecordKernels& kernels, int sample_begin, int samples,
                                const render::PassProgress& progress) {
    // Photon mapping's owners were chosen with its maps (build_maps).
    if (!kernels.maps) balance_owners(samples);
    const int domains = m_session->directory().domains;
    detail::PassConfig cfg;
    cfg.sample_begin = sample_begin;
    cfg.samples = samples;
    if (kernels.maps) {
        cfg.sd_maps.resize(domains);
        // As with one map for the whole scene: a map is read when it has photons anywhere.
        for (int sd = 0; sd < domains; ++sd) {
            if (!m_session->owns(sd)) continue;
            cfg.sd_maps[sd].global = m_total_global > 0 ? &m_global[sd] : nullptr;
            cfg.sd_maps[sd].caustic =
                kernels.maps->settings().caustic && m_total_caustic > 0 ? &m_caustic[sd] : nullptr;
        }
    }
    if (m_comm->rank() == 0) cfg.progress = progress;
    Run r(m_scene, m_session->directory(), m_opt, kernels, std::move(cfg));
    run(r, false, nullptr);
    m_kc += r.kernel_counters();
    m_mc += r.map_counters();
}

void DomainBackend::counters(render::KernelCounters& k, render::photon::MapCounters& m) {
    k.camera_rays = m_comm->sum(m_kc.camera_rays);
    k.continuation_rays = m_comm->sum(m_kc.continuation_rays);
    k.shadow_rays = m_comm->sum(m_kc.shadow_rays);
    k.deposits = m_comm->sum(m_kc.deposits);
    k.invalid_samples = m_comm->sum(m_kc.invalid_samples);
    m.lookups = m_comm->sum(m_mc.lookups);
    m.gather_rays = m_comm->sum(m_mc.gather_rays);
    m.deposits = m_comm->sum(m_mc.deposits);
    m.invalid_samples = m_comm->sum(m_mc.invalid_samples);
}

void DomainBackend::finish_stats(render::RenderStats& stats) {
    const Directory& dir = m_session->directory();
    nlohmann::json j = detail::ddm_stats(m_totals, m_live, dir, m_opt, stats.camera_rays);
    if (m_photon_passes) {
        // Hand-overs of the camera runs per camera path, of the photon runs per photon (summed
        // over ranks).
        const uint64_t photon_handovers = m_comm->sum(m_photon_totals.handovers);
        const uint64_t all_handovers = m_comm->sum(m_totals.handovers);
        const double shot = stats.extra.value("photons_shot", 0.0);
        j["photon_handovers"] = photon_handovers;
        j["handovers_per_photon"] = shot > 0 ? photon_handovers / shot : 0.0;
        j["camera_handovers_per_path"] =
            stats.camera_rays ? double(all_handovers - photon_handovers) / double(stats.camera_rays) : 0.0;
        j["photon_ghosts"] = m_comm->sum(m_ghosts);
    }
    if (m_comm->ranks() > 1) {
        j["owner_policy"] = m_opt.balance_owners ? "cost" : "round-robin";
        j["owners"] = m_session->owners().first;
        j["second_owners"] = m_session->owners().second;
        j["owner_changes"] = m_owner_changes;
        j["owner_sub_model_reads"] = m_comm->sum(static_cast<uint64_t>(m_owner_reads));
        j["predicted_rank_imbalance"] = m_predicted_imbalance;
        j["owner_max_resident_bytes"] = owner_max_bytes(resident_bytes(m_session->directory()), m_session->owners(),
                                                        m_comm->ranks());
        j["pilot"] = {{"records_created", m_comm->sum(m_pilot_totals.created)},
                      {"records_retired", m_comm->sum(m_pilot_totals.retired)},
                      {"sd_queries", m_comm->sum(m_pilot_totals.sd_queries)}};
    }
    stats.extra["ddm"] = j;
    stats.phase_s["sub_models"] = m_session->setup_s();
    m_comm->job_stats(stats, m_totals, render::now_s() - m_t0, m_session->owned());
}

namespace {

std::unique_ptr<render::Film> render_over(const scene::Scene& scene, DomainBackend& backend,
                                          const render::RenderOptions& ro, render::RenderStats& stats,
                                          DdmCounters* counters_out) {
    auto film = render::render(scene, ro, stats, backend);
    if (counters_out) *counters_out = backend.totals();
    if (!backend.writes_image()) return nullptr;
    return film;
}

}  // namespace

std::unique_ptr<render::Film> render_domains(const scene::Scene& scene, SubModelSource src,
                                             const render::RenderOptions& ro, const DdmOptions& opt,
                                             render::RenderStats& stats, DdmCounters* counters_out) {
    DomainBackend backend(scene, src, ro, opt);
    return render_over(scene, backend, ro, stats, counters_out);
}

std::unique_ptr<render::Film> render_domains(const scene::Scene& part, const ReplicatedFigures& figures,
                                             SubModelSource src, const render::RenderOptions& ro, const DdmOptions& opt,
                                             render::RenderStats& stats, DdmCounters* counters_out) {
    DomainBackend backend(part, figures, src, ro, opt);
    return render_over(part, backend, ro, stats, counters_out);
}

}  // namespace vitrail::ddm
