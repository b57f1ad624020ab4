#pragma once
// The domain decomposition as a render backend (render/backend.h; docs/ddm.md): the one render
// driver runs over it unchanged. Each pass is a run of the engine (ddm/engine.h) over the
// sub-domains this process owns: threads in one process, with the sub-models resident or
// loaded out of core under a budget, or the ranks of an MPI job (mpi_transport.cpp) when the
// process was started by mpirun.
//  - A camera pass traces camera records (the kernels of the integrator, or photon mapping's
//    map reads and gathering) handed over between sub-domains.
//  - A photon pass traces photon records (render/photon/photon_tracer.h PhotonKernels): they
//    are handed over like camera paths and stored in the sub-domain where they land. Before a
//    camera pass each sub-domain receives ghost copies of the photons of its neighbours that
//    lie within the halo (the largest gather radius, plus a margin) of its box, so that a
//    query at any point of the box finds exactly the photons the whole-scene map would, and
//    sums them in the same (key) order.
// Every figure the driver reads (photons stored, occupied cells, counters, films) is an exact
// integer summed over ranks: the image is bit-identical to one domain. The driver's scene is the
// full scene or its replicated part (partition.h ReplicatedScene); the photon figures of the full
// scene (non_specular_area_m2, traced_prims) come from the one or the part's ReplicatedFigures.
#include <memory>
#include <span>
#include <vector>

#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/render/backend.h"
#include "vitrail/render/photon/photon_map.h"

namespace vitrail::ddm {

namespace detail {
class Comm;
class Run;
class Session;
}  // namespace detail

class DomainBackend final : public render::Backend {
public:
    // The sub-models of `source` (source.directory must be set); render_options.threads is read.
    // Under mpirun this joins the job (MPI is initialised here and finalised by the destructor).
    // Errors (InputError) when the budget is smaller than the largest sub-model.
    // `scene` is the full scene whose partition source is (std::logic_error if it holds fewer
    // triangles: a replicated part needs its figures, below).
    DomainBackend(const scene::Scene& scene, SubModelSource source, const render::RenderOptions& render_options,
                  const DdmOptions& options);
    // `part`, the replicated part of the full scene, with its figures of the full scene (kept
    // by reference: they outlive the backend).
    DomainBackend(const scene::Scene& part, const ReplicatedFigures& figures, SubModelSource source,
                  const render::RenderOptions& render_options, const DdmOptions& options);
    DomainBackend(const ReplicatedScene& part, SubModelSource source, const render::RenderOptions& render_options,
                  const DdmOptions& options)
        : DomainBackend(part, part, std::move(source), render_options, options) {}
    ~DomainBackend() override;
    DomainBackend(const DomainBackend&) = delete;
    DomainBackend& operator=(const DomainBackend&) = delete;

    void camera_pass(const render::RecordKernels& kernels, int sample_begin, int samples,
                     const render::PassProgress& progress) override;
    void counters(render::KernelCounters& kernels, render::photon::MapCounters& maps) override;
    double non_specular_area_m2() const override;
    std::span<const uint32_t> traced_prims() const override;
    render::PassPhotons trace_photons(const render::photon::PhotonKernels& kernels) override;
    uint64_t occupied_cells(bool caustic, float s) override;
    void build_maps(const render::photon::MapSettings& map) override;
    uint64_t map_bytes() override;
    void share_film(render::Film& film) override;
    bool agree(bool stop) override;
    int64_t agree_count(int64_t n) override;
    // Out of core (a memory budget): the first round as large as kRoundSampleBudget allows.
    bool rounds_are_costly() const override;
    void guard(const std::function<void()>& render) override;
    bool writes_image() const override;
    int threads() const override;
    // stats.extra["ddm"] (under MPI: the job's figures and one entry per rank) and the
    // "sub_models" phase.
    void finish_stats(render::RenderStats& stats) override;

    // This process's engine counters over every run so far.
    const DdmCounters& totals() const { return m_totals; }

private:
    DomainBackend(const scene::Scene& scene, const ReplicatedFigures* figures, const SubModelSource& source,
                  const render::RenderOptions& render_options, const DdmOptions& options);
    // A run of the engine on this process's sub-domains; its counters into the totals (and
    // `also`), its BVH queries per sub-domain (summed over ranks) into the costs of its kind.
    void run(detail::Run& run, bool photons, DdmCounters* also);
    // Owners (docs/ddm.md "Owners"), MPI only: before a camera run (direct, path) or the maps
    // of photon mapping's camera runs, a new owner map when LPT over the predicted costs (the
    // last camera run's BVH queries per sub-domain, or a pilot's; plus the last photon run's
    // under sppm, whose next photon run keeps the map) is clearly better balanced.
    void balance_owners(int samples);
    // The pilot: every pilot_stride-th tile at 1 sample per pixel into a film of its own
    // (kernels of the integrator, or direct ones under photon mapping); its BVH queries per
    // sub-domain summed over ranks, scaled to a run of `samples` samples per pixel.
    std::vector<double> pilot(int samples);

    const scene::Scene& m_scene;
    const ReplicatedFigures* m_figures = nullptr;  // null: m_scene is the full scene
    const DdmOptions m_opt;
    std::unique_ptr<detail::Comm> m_comm;
    std::unique_ptr<detail::Session> m_session;
    std::vector<render::photon::PhotonStore> m_stores;  // per owned sub-domain, this pass
    std::vector<render::photon::PhotonMap> m_global, m_caustic;
    uint64_t m_total_global = 0, m_total_caustic = 0, m_ghosts = 0;
    bool m_photon_passes = false;
    render::KernelCounters m_kc;
    render::photon::MapCounters m_mc;
    DdmCounters m_totals, m_photon_totals, m_pilot_totals;
    int64_t m_live = 0, m_in_flight = 0;
    std::vector<double> m_cost_camera, m_cost_photon;  // per sub-domain, summed over ranks
    int m_owner_changes = 0, m_owner_reads = 0;
    double m_predicted_imbalance = 1.0;
    double m_t0 = 0;
};

namespace detail {
// Adds one run's counters to a total.
void accumulate(DdmCounters& total, const DdmCounters& run);
// The sub-domains whose box, enlarged by h in every direction, contains p.
void sub_domains_near(const Directory& dir, Vec3f p, float h, std::vector<int>& out);
// The "ddm" statistics of a render (stats.extra["ddm"]) from one process's counters.
nlohmann::json ddm_stats(const DdmCounters& c, int64_t live, const Directory& dir, const DdmOptions& opt,
                         uint64_t camera_rays);
}  // namespace detail

}  // namespace vitrail::ddm
