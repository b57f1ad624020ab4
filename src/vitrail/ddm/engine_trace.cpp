// Tracing in the engine (ddm/engine.h), without the lock: work items (camera tiles or photon
// ranges), batches of segments traced in one sub-domain's sub-model over [t_lo, t_exit), the
// kernels of each record's kind at an accepted hit (render::step_record), and the hand-over
// of a segment that leaves the sub-domain from its exact t_exit (docs/ddm.md).
#include "vitrail/ddm/engine.h"

namespace vitrail::ddm::detail {

void Run::retire_escaped(PathState& ps, Local& local) {
    if (ps.kind != static_cast<uint8_t>(RayKind::Shadow)) {
        closest_hit(ps, nullptr, 0.0f, -1, local);
        return;
    }
    m_kernels.camera->shadow_arrive(ps, local.kc);
    ++local.retired;
}

void Run::closest_hit(const PathState& ps, const scene::SurfacePoint* sp, float t, int sd, Local& local) {
    local.shadows.clear();
    local.next.clear();
    render::StepOutput out{local.shadows, local.next, local.kc, local.mc, local.pc, &local.store[sp ? sd : 0]};
    render::step_record(m_kernels, ps, sp, t, sp && m_kernels.maps ? m_cfg.sd_maps[sd] : render::photon::MapSet{}, out);
    ++local.retired;
    local.kc.shadow_rays += local.shadows.size();
    local.created += local.shadows.size() + local.next.size();
    for (const auto& c : local.shadows) start(c, sd, local);
    for (const auto& c : local.next) start(c, sd, local);
}

void Run::dispatch(PathState& ps, int from, Local& local) {
    const RouteResult r = route(m_dir, ps.org, ps.dir, t_route(ps));
    if (r.sd < 0) {
        retire_escaped(ps, local);
        return;
    }
    ps.sd = static_cast<uint16_t>(r.sd);
    if (r.sd == from) {
        local.next_local.push_back(ps);
    } else {
        if (from >= 0) {
            ++local.handovers;
            if (!local.handover_matrix.empty()) ++local.handover_matrix[size_t(from) * m_domains + r.sd];
        }
        local.out[r.sd].push_back(ps);
    }
}

void Run::start(PathState ps, int from, Local& local) {
    ps.hops = 0;
    set_t_route(ps, ps.t_lo);
    dispatch(ps, from, local);
}

void Run::onward(PathState ps, float t_exit, int from, Local& local) {
    if (ps.kind == static_cast<uint8_t>(RayKind::Shadow) && !(t_exit < ps.t_hi)) {
        retire_escaped(ps, local);  // the whole interval was searched: the shadow ray arrives
        return;
    }
    if (!(t_exit > t_route(ps))) {
        ++local.stuck;
        ++local.retired;
        return;
    }
    set_t_route(ps, t_exit);
    if (ps.hops < 255) ++ps.hops;
    dispatch(ps, from, local);
}

Run::Item Run::item_of(int item) const {
    Item it;
    item *= m_cfg.item_stride;
    if (m_kernels.photons) {
        const uint64_t per = std::max<uint64_t>(1, m_cfg.photons_per_item);
        it.i0 = uint64_t(item) * per;
        it.i1 = std::min(it.i0 + per, m_kernels.photons->options().photons);
        return it;
    }
    const auto& cam = m_scene.camera;
    const int tiles = m_tiles_x * m_tiles_y;
    const int tile = item % tiles, chunk = item / tiles;
    it.x0 = (tile % m_tiles_x) * kTile, it.y0 = (tile / m_tiles_x) * kTile;
    it.x1 = std::min(it.x0 + kTile, cam.width), it.y1 = std::min(it.y0 + kTile, cam.height);
    it.s0 = chunk * m_spp_chunk, it.s1 = std::min(it.s0 + m_spp_chunk, m_samples);
    return it;
}

void Run::generate(int item, Local& local) {
    const Item it = item_of(item);
    PathState ps;
    for (uint64_t i = it.i0; i < it.i1; ++i) {
        if (m_kernels.photons->photon_path(i, ps))
            start(ps, -1, local);
        else
            ++local.retired;  // emits nothing
    }
    const int b = m_cfg.sample_begin;
    for (int y = it.y0; y < it.y1; ++y)
        for (int x = it.x0; x < it.x1; ++x)
            for (int s = it.s0; s < it.s1; ++s) {
                // An adaptive pass skips it, or its path starts black (outside a fisheye's
                // circle: RecordKernels::camera_sample); counted as created by item_rays.
                if (!m_kernels.camera_sample(x, y, b + s, ps)) {
                    ++local.retired;
                    continue;
                }
                ++local.kc.camera_rays;
                start(ps, -1, local);
            }
}

void Run::batch_queries(const std::vector<PathState>& batch, Local& local) const {
    const size_t n = batch.size();
    local.rays.resize(n);
    local.t_exit.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const PathState& ps = batch[i];
        local.t_exit[i] = route(m_dir, ps.org, ps.dir, t_route(ps)).t_exit;
        local.rays[i] = ps.ray();
        local.rays[i].t_hi = query_far(local.t_exit[i], ps.t_hi);
    }
}

template <typename AtHit>
void Run::accepted_hits(const std::vector<PathState>& batch, int sd, const SubModel& model, Local& local,
                        geometry::Accel::Coherence coherence, AtHit&& at_hit) {
    const size_t n = batch.size();
    local.hits.resize(n);
    model.accel().intersect(local.rays, local.hits, coherence);
    for (size_t i = 0; i < n; ++i) {
        const geometry::Hit& h = local.hits[i];
        if (h.valid() && h.t < local.t_exit[i]) {
            const scene::SurfacePoint sp = model.surface(h);
            at_hit(i, sp, h.t);
        } else {
            onward(batch[i], local.t_exit[i], sd, local);
        }
    }
}

void Run::trace_chunk(int sd, const SubModel& model, Local& local) {
    const auto& accel = model.accel();
    while (!local.cur.empty()) {
        local.next_local.clear();
        local.primary.clear();
        local.cam.clear();
        local.sh.clear();
        for (const auto& ps : local.cur) {
            const auto kind = static_cast<RayKind>(ps.kind);
            (kind == RayKind::Shadow                     ? local.sh
             : kind == RayKind::Camera && ps.depth == 0 ? local.primary
                                                         : local.cam)
                .push_back(ps);
        }
        local.queries += local.cur.size();
        local.queries_per_sd[sd] += local.cur.size();
        // Camera, photon and gathering segments: closest hit, accepted only inside [t_enter, t_exit);
        // the cameras' primary rays (generated tile by tile) as a coherent stream.
        using geometry::Accel;
        for (auto* batch : {&local.primary, &local.cam}) {
            if (batch->empty()) continue;
            batch_queries(*batch, local);
            accepted_hits(*batch, sd, model, local,
                          batch == &local.primary ? Accel::Coherence::Coherent : Accel::Coherence::Incoherent,
                          [&](size_t i, const scene::SurfacePoint& sp, float t) {
                              closest_hit((*batch)[i], &sp, t, sd, local);
                          });
        }
        // Shadow segments: one occlusion query over the ray up to the sub-domain's end, through
        // the thin panes it crosses inside the sub-domain's interval (Kernels::cross_panes,
        // from the ray's pane cursor on: the panes of earlier sub-domains are not counted again).
        if (!local.sh.empty()) {
            const size_t n = local.sh.size();
            batch_queries(local.sh, local);
            geometry::ShadowHits hits;
            for (size_t i = 0; i < n; ++i) {
                PathState& ps = local.sh[i];
                bool blocked = false;
                if (!m_pass_through) {
                    blocked = accel.occluded(local.rays[i]);
                } else {
                    const auto surface_of = [&](const geometry::Hit& h) { return model.surface(h); };
                    do {  // again only past ShadowHits::kMaxPanes panes
                        accel.shadow(local.rays[i], ps.pane_cursor(), local.t_exit[i],
                                     m_kernels.camera->pane_materials(), hits);
                        blocked = hits.blocked || !m_kernels.camera->cross_panes(ps, hits, surface_of);
                    } while (!blocked && hits.more);
                }
                if (blocked)
                    ++local.retired;
                else
                    onward(ps, local.t_exit[i], sd, local);
            }
        }
        std::swap(local.cur, local.next_local);
    }
}

}  // namespace vitrail::ddm::detail
