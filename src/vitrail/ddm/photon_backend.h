#pragma once
// Photon mapping over the sub-domains (ddm.md §7; internal to src/vitrail/ddm): the drivers of
// render/photon/photon_renderer.h run unchanged over this backend. A photon pass is a run of
// the engine over photon records (render/photon/photon_tracer.h PhotonKernels): photons are
// handed over like camera paths and stored in the sub-domain where they land. Before a camera
// pass each sub-domain receives ghost copies of the photons of its neighbours that lie within
// the halo (the largest gather radius, plus a margin) of its box, so that a query at any
// point of the box finds exactly the photons the whole-scene map would, and sums them in the
// same (key) order: the image is bit-identical to one domain. Figures the drivers read
// (photons stored, occupied cells, counters) are exact integers summed over ranks.
#include <vector>

#include "vitrail/ddm/session.h"
#include "vitrail/render/photon/photon_renderer.h"

namespace vitrail::ddm::detail {

class DdmPhotonBackend final : public render::photon::PhotonBackend {
public:
    DdmPhotonBackend(const scene::Scene& scene, const Session& session, const DdmOptions& opt, Comm& comm);

    render::photon::PassPhotons trace(const render::photon::PhotonKernels& kernels) override;
    uint64_t occupied_cells(bool caustic, float s) override;
    void build_maps(const render::photon::MapSettings& map) override;
    uint64_t map_bytes() override;
    void camera_pass(const render::Kernels& kernels, const render::photon::MapKernels& maps, int sample_begin, int samples,
                     const std::function<void(double)>& progress) override;
    void counters(render::KernelCounters& kernels, render::photon::MapCounters& maps) override;
    void share_pass_film(render::Film& film) override { m_comm.sum_film(film); }
    bool agree(bool stop) override { return m_comm.broadcast(stop); }

    // This process's engine counters over every run so far (and over the photon runs alone),
    // and the ghosts made.
    const DdmCounters& totals() const { return m_totals; }
    const DdmCounters& photon_totals() const { return m_photon_totals; }
    uint64_t ghosts() const { return m_ghosts; }
    int64_t live_at_end() const { return m_live; }
    double trace_s() const { return m_trace_s; }

private:
    void run(Run& run, DdmCounters* also);

    const scene::Scene& m_scene;
    const Session& m_session;
    const DdmOptions& m_opt;
    Comm& m_comm;
    render::Film m_no_film;  // photon runs deposit nothing
    std::vector<render::photon::PhotonStore> m_stores;  // per owned sub-domain, this pass
    std::vector<render::photon::PhotonMap> m_global, m_caustic;
    uint64_t m_total_global = 0, m_total_caustic = 0, m_ghosts = 0;
    render::KernelCounters m_kc;
    render::photon::MapCounters m_mc;
    DdmCounters m_totals, m_photon_totals;
    int64_t m_live = 0;
    double m_trace_s = 0;
};

bool is_photon_integrator(const scene::Scene& scene);
// A photon or sppm render over the session's sub-domains (every rank returns the whole image).
std::unique_ptr<render::Film> render_photon_domains(const scene::Scene& scene, const Session& session, const DdmOptions& opt,
                                                    Comm& comm, render::RenderStats& stats, DdmCounters* counters_out);
// Adds one run's counters to a total.
void accumulate(DdmCounters& total, const DdmCounters& run);
// The sub-domains whose box, enlarged by h in every direction, contains p.
void sub_domains_near(const Directory& dir, Vec3f p, float h, std::vector<int>& out);

}  // namespace vitrail::ddm::detail
