#include "vitrail/ddm/photon_backend.h"

#include <algorithm>

#include "vitrail/ddm/engine.h"

namespace vitrail::ddm::detail {

using render::photon::MapSet;
using render::photon::Photon;
using render::photon::PhotonMap;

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

DdmPhotonBackend::DdmPhotonBackend(const scene::Scene& scene, const Session& session, const DdmOptions& opt, Comm& comm)
    : m_scene(scene), m_session(session), m_opt(opt), m_comm(comm),
      m_no_film(1, 1, 1.0, spectral::Observer::cie1931(), scene.settings.wavelengths, 0) {}

void DdmPhotonBackend::run(Run& r, DdmCounters* also) {
    m_session.attach(r);
    const double t0 = render::now_s();
    m_comm.drive(r, m_session.threads());
    m_session.detach(r);
    m_trace_s += render::now_s() - t0;
    accumulate(m_totals, r.counters());
    if (also) accumulate(*also, r.counters());
    m_live += r.live();
}

render::photon::PassPhotons DdmPhotonBackend::trace(const render::photon::PhotonKernels& kernels) {
    const double t0 = render::now_s();
    PassConfig cfg;
    cfg.photons = &kernels;
    DdmOptions o = m_opt;
    o.on_progress = nullptr;
    Run r(m_scene, m_session.directory(), o, m_no_film, cfg);
    run(r, &m_photon_totals);
    m_stores = std::move(r.photon_stores());
    uint64_t g = 0, c = 0;
    for (const auto& s : m_stores) g += s.global.size(), c += s.caustic.size();
    const auto& pc = r.photon_counters();
    render::photon::PassPhotons out;
    out.stored_global = m_comm.sum(g);
    out.stored_caustic = m_comm.sum(c);
    out.rejected = m_comm.sum(pc.rejected);
    out.rays = m_comm.sum(pc.rays);
    out.trace_s = render::now_s() - t0;
    return out;
}

uint64_t DdmPhotonBackend::occupied_cells(bool caustic, float s) {
    std::vector<uint64_t> keys;
    for (const auto& st : m_stores) render::photon::append_cell_keys(caustic ? st.caustic : st.global, s, keys);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    m_comm.gather_all(keys);
    std::sort(keys.begin(), keys.end());
    return static_cast<uint64_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

void DdmPhotonBackend::build_maps(const render::photon::MapSettings& ms) {
    const Directory& dir = m_session.directory();
    const int K = dir.domains, R = m_comm.ranks();
    // A query point lies in its sub-domain's box up to rounding of the hit point: a margin.
    const float h = ms.halo_m() * 1.001f + 1e-5f * length(dir.root.diagonal());
    std::vector<int> near;
    m_global.assign(K, PhotonMap());
    m_caustic.assign(K, PhotonMap());
    m_ghosts = 0;
    for (int m = 0; m < 2; ++m) {
        if (m == 1 && !ms.caustic) break;
        std::vector<std::vector<Photon>> lists(K);
        std::vector<std::vector<Photon>> out(R);
        for (int k = 0; k < static_cast<int>(m_stores.size()); ++k) {
            auto& v = m ? m_stores[k].caustic : m_stores[k].global;
            for (const Photon& ph : v) {
                sub_domains_near(dir, ph.position(), h, near);
                for (int j : near) {
                    Photon c = ph;
                    if (j != k) {
                        c.flags |= render::photon::kPhotonGhost;
                        ++m_ghosts;
                    }
                    if (m_session.owns(j)) {
                        lists[j].push_back(c);
                    } else {
                        c.reserved = static_cast<uint16_t>(j);  // the destination, for the exchange
                        out[j % R].push_back(c);
                    }
                }
            }
            v.clear();
            v.shrink_to_fit();
        }
        for (Photon& c : m_comm.exchange(out)) {
            const int j = c.reserved;
            c.reserved = 0;
            if (j >= K || !m_session.owns(j)) throw std::runtime_error("received a photon for a sub-domain this rank does not own");
            lists[j].push_back(c);
        }
        const float cell = m ? ms.caustic_radius : ms.global_radius;
        for (int j = 0; j < K; ++j)
            if (m_session.owns(j)) (m ? m_caustic : m_global)[j] = PhotonMap(std::move(lists[j]), cell);
    }
    m_total_global = 0;
    m_total_caustic = 0;
    for (int j = 0; j < K; ++j) {
        if (!m_session.owns(j)) continue;
        for (const Photon& ph : m_global[j].photons()) m_total_global += (ph.flags & render::photon::kPhotonGhost) ? 0 : 1;
        for (const Photon& ph : m_caustic[j].photons()) m_total_caustic += (ph.flags & render::photon::kPhotonGhost) ? 0 : 1;
    }
    m_total_global = m_comm.sum(m_total_global);
    m_total_caustic = m_comm.sum(m_total_caustic);
    m_stores.clear();
}

uint64_t DdmPhotonBackend::map_bytes() {
    uint64_t b = 0;
    for (size_t j = 0; j < m_global.size(); ++j) b += m_global[j].memory_bytes() + m_caustic[j].memory_bytes();
    return m_comm.sum(b);
}

void DdmPhotonBackend::camera_pass(const render::Kernels& kernels, const render::photon::MapKernels& mk, int sample_begin,
                                   int samples, const std::function<void(double)>& progress) {
    const int K = m_session.directory().domains;
    PassConfig cfg;
    cfg.direct_kernels = true;
    cfg.maps = &mk;
    cfg.sample_begin = sample_begin;
    cfg.samples = samples;
    cfg.sd_maps.resize(K);
    // As with one map for the whole scene: a map is read when it has photons anywhere.
    for (int k = 0; k < K; ++k) {
        if (!m_session.owns(k)) continue;
        cfg.sd_maps[k].global = m_total_global > 0 ? &m_global[k] : nullptr;
        cfg.sd_maps[k].caustic = mk.settings().caustic && m_total_caustic > 0 ? &m_caustic[k] : nullptr;
    }
    DdmOptions o = m_opt;
    o.on_progress = nullptr;
    if (progress) o.on_progress = [&progress](const render::Progress& p) { progress(p.fraction); };
    Run r(m_scene, m_session.directory(), o, kernels.film(), std::move(cfg));
    run(r, nullptr);
    m_kc += r.kernel_counters();
    m_mc += r.map_counters();
}

void DdmPhotonBackend::counters(render::KernelCounters& k, render::photon::MapCounters& m) {
    k.camera_rays = m_comm.sum(m_kc.camera_rays);
    k.continuation_rays = m_comm.sum(m_kc.continuation_rays);
    k.shadow_rays = m_comm.sum(m_kc.shadow_rays);
    k.deposits = m_comm.sum(m_kc.deposits);
    k.invalid_samples = m_comm.sum(m_kc.invalid_samples);
    m.lookups = m_comm.sum(m_mc.lookups);
    m.gather_rays = m_comm.sum(m_mc.gather_rays);
    m.deposits = m_comm.sum(m_mc.deposits);
    m.invalid_samples = m_comm.sum(m_mc.invalid_samples);
}

}  // namespace vitrail::ddm::detail
