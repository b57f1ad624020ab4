#pragma once
// Helpers of the domain-decomposition tests: the one-domain reference, a decomposed render of
// a scene partitioned in memory, and a glazed test room.
#include <string>

#include "support/scenes.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/render/renderer.h"

namespace vitrail::test {

inline uint64_t reference_checksum(const scene::Scene& s, int threads) {
    render::RenderOptions ro;
    ro.threads = threads;
    render::RenderStats st;
    return render::render_image(s, ro, st)->checksum();
}

struct DdmRun {
    uint64_t checksum = 0;
    ddm::DdmCounters counters;
    render::RenderStats stats;
    ddm::Directory dir;
};

// `scene` cut into K sub-domains in memory and rendered with `o` and `threads` (chunks of 256
// records unless o says otherwise).
inline DdmRun ddm_render(const scene::Scene& s, int K, const ddm::DdmOptions& o, int threads) {
    ddm::Partition p = ddm::partition_scene(s, K);
    DdmRun r;
    r.dir = p.directory;
    ddm::SubModelSource src;
    src.directory = &p.directory;
    src.in_memory = &p.sub_models;
    render::RenderOptions ro;
    ro.threads = threads;
    r.checksum = ddm::render_domains(s, src, ro, o, r.stats, &r.counters)->checksum();
    return r;
}

inline ddm::DdmOptions ddm_options(int64_t budget = 0, size_t queue_records = 0, double disk_mib_s = 0) {
    ddm::DdmOptions o;
    o.memory_budget_bytes = budget;
    o.queue_memory_records = queue_records;
    o.emulated_disk_mib_s = disk_mib_s;
    o.chunk_rays = 256;
    return o;
}

// A closed 1 m room (walls "wall") with a 0.4 m opening in the ceiling, glazed with a quad
// "pane" when `glazed`.
inline geometry::TriangleMesh glazed_room(bool glazed) {
    const Vec3f ex{1, 0, 0}, ey{0, 1, 0}, ez{0, 0, 1}, o{0, 0, 0};
    geometry::TriangleMesh m = quad_mesh(o, ex, ey, "wall");
    m = merge(m, quad_mesh(o, ez, ex, "wall"));
    m = merge(m, quad_mesh(o + ey, ex, ez, "wall"));
    m = merge(m, quad_mesh(o, ey, ez, "wall"));
    m = merge(m, quad_mesh(o + ex, ez, ey, "wall"));
    m = merge(m, quad_mesh({0, 0, 1}, {0, 0.3f, 0}, {1, 0, 0}, "wall"));
    m = merge(m, quad_mesh({0, 0.7f, 1}, {0, 0.3f, 0}, {1, 0, 0}, "wall"));
    m = merge(m, quad_mesh({0, 0.3f, 1}, {0, 0.4f, 0}, {0.3f, 0, 0}, "wall"));
    m = merge(m, quad_mesh({0.7f, 0.3f, 1}, {0, 0.4f, 0}, {0.3f, 0, 0}, "wall"));
    if (glazed) m = merge(m, quad_mesh({0.3f, 0.3f, 1}, {0, 0.4f, 0}, {0.4f, 0, 0}, "pane"));
    return m;
}

}  // namespace vitrail::test
