#include "vitrail/geometry/accel.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "vitrail/core/error.h"

namespace vitrail::geometry {

// One mesh as the filters read it (their user data), with Embree's enlarged copy.
struct MeshData {
    const float* positions;
    const uint32_t* indices;
    const uint32_t* global_prim;
    uint32_t prim_offset;
    const uint32_t* material;                           // per triangle (null: no panes)
    const AlphaMask* alpha;                             // cut-out over uvs (null: none)
    const Vec2f* uvs;                                   // per vertex, with alpha
    const Visibility* visibility;                       // by material (null: every triangle All)
    const std::vector<std::unique_ptr<MeshData>>* all;  // every mesh of the Accel, by geometry id
    std::vector<float> enlarged;   // Embree's copy: each triangle's own 3 vertices, pushed outwards
    std::vector<uint32_t> serial;  // 0, 1, 2, ...: Embree's index buffer of the copy
    // The original vertices again, 9 floats per triangle: the filters read one triangle's 36
    // contiguous bytes instead of its 3 indices and 3 scattered vertices (the cache misses
    // that were most of their cost).
    std::vector<float> own;
    uint32_t global(uint32_t prim) const { return global_prim ? global_prim[prim] : prim_offset + prim; }
    // From the caller's arrays (at build).
    void load_source(uint32_t prim, float (&p)[3][3]) const {
        for (int k = 0; k < 3; ++k) {
            const float* q = positions + 3 * size_t(indices[3 * size_t(prim) + k]);
            p[k][0] = q[0], p[k][1] = q[1], p[k][2] = q[2];
        }
    }
    void load(uint32_t prim, float (&p)[3][3]) const { std::memcpy(p, &own[9 * size_t(prim)], sizeof(p)); }
    // The cut-out at barycentrics (u, v) of triangle prim: the uv interpolated as
    // scene::interpolate_surface interpolates it (the same floats), then the mask's texel.
    bool present(uint32_t prim, float u, float v) const {
        const uint32_t* t = indices + 3 * size_t(prim);
        const Vec2f a = uvs[t[0]], b = uvs[t[1]], c = uvs[t[2]];
        const float w = 1.0f - u - v;
        return alpha->at(a.x * w + b.x * u + c.x * v, a.y * w + b.y * u + c.y * v);
    }
    // Whether a ray from the camera (or not) sees triangle prim (Visibility).
    bool seen(uint32_t prim, bool from_camera) const {
        if (!visibility) return true;
        const Visibility v = visibility[material[prim]];
        return v == Visibility::All || (v == Visibility::CameraOnly) == from_camera;
    }
};

struct Accel::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::atomic<int64_t> bytes{0};
    std::vector<std::unique_ptr<MeshData>> meshes;
};

namespace {

// Woop, Benthin & Wald 2013, "Watertight Ray/Triangle Intersection", JCGT 2(1), section 3
// (figure 3): the ray is turned into +z by an axis permutation and a shear, the three edge
// functions are evaluated in 2D, again in double when one is exactly 0, and a hit needs them
// all of one sign. The answer is a function of the ray and the triangle's three vertices
// only (see docs/ddm.md, determinism): it cannot depend on the BVH.
struct RayFrame {
    int kx, ky, kz;
    float sx, sy, sz;
    float org[3];
    bool from_camera = false;  // Ray::from_camera
    RayFrame() = default;
    RayFrame(const float (&o)[3], const float (&d)[3]) {
        const float ax = std::fabs(d[0]), ay = std::fabs(d[1]), az = std::fabs(d[2]);
        kz = (ax > ay) ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (d[kz] < 0.0f) std::swap(kx, ky);  // keeps the winding: the sign test is unchanged
        sx = d[kx] / d[kz];
        sy = d[ky] / d[kz];
        sz = 1.0f / d[kz];
        org[0] = o[0], org[1] = o[1], org[2] = o[2];
    }
};

inline RayFrame frame_of(const Ray& r) {
    const float o[3] = {r.org.x, r.org.y, r.org.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
    RayFrame f(o, d);
    f.from_camera = r.from_camera;
    return f;
}

struct TriHit {
    float t, u, v;  // u, v: barycentrics of vertices 1 and 2 (Embree's convention)
};

// True when the ray meets the triangle (either side) at t in [t_lo, t_hi].
inline bool watertight(const RayFrame& r, const float (&p)[3][3], float t_lo, float t_hi, TriHit& out) {
    float x[3], y[3], z[3];
    for (int k = 0; k < 3; ++k) {
        const float dz = p[k][r.kz] - r.org[r.kz];
        x[k] = (p[k][r.kx] - r.org[r.kx]) - r.sx * dz;
        y[k] = (p[k][r.ky] - r.org[r.ky]) - r.sy * dz;
        z[k] = r.sz * dz;
    }
    // e0 = U (weight of vertex 0), e1 = V (vertex 1), e2 = W (vertex 2).
    float e0 = x[2] * y[1] - y[2] * x[1];
    float e1 = x[0] * y[2] - y[0] * x[2];
    float e2 = x[1] * y[0] - y[1] * x[0];
    if (e0 == 0.0f || e1 == 0.0f || e2 == 0.0f) {
        e0 = float(double(x[2]) * y[1] - double(y[2]) * x[1]);
        e1 = float(double(x[0]) * y[2] - double(y[0]) * x[2]);
        e2 = float(double(x[1]) * y[0] - double(y[1]) * x[0]);
    }
    if ((e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) && (e0 > 0.0f || e1 > 0.0f || e2 > 0.0f)) return false;
    const float det = e0 + e1 + e2;
    if (det == 0.0f) return false;
    const float inv = 1.0f / det;
    const float t = (e0 * z[0] + e1 * z[1] + e2 * z[2]) * inv;
    if (!(t >= t_lo && t <= t_hi)) return false;
    out = {t, e1 * inv, e2 * inv};
    return true;
}

// The hit kept so far for one ray, and its interval.
struct Best {
    float t_lo, t_hi;
    Hit hit;
};

// A shadow query's pane window, its pane materials and what it found (Accel::shadow).
struct ShadowState {
    float pane_lo, pane_hi;
    const uint8_t* pane_material;
    ShadowHits* out;
};

// Every query passes this context (Embree hands it to the filters): per ray (by RTCRay::id)
// its frame, computed once per query, and the hit kept so far; for a shadow query (shadow
// set, one ray) the panes it crosses.
struct FrameContext {
    RTCIntersectContext ctx;  // first: Embree passes &ctx to the filters
    const RayFrame* frames;
    Best* best;
    ShadowState* shadow = nullptr;
};

// Adds a pane to a shadow query's sorted list, once: the traversal may report a triangle
// more than once (a triangle referenced by several leaves) and meets the panes in no
// particular order, so the list keeps the first kMaxPanes by (t, global id).
inline void add_pane(ShadowHits& out, const PaneHit& p) {
    const auto before = [](const PaneHit& a, const PaneHit& b) {
        return a.hit.t < b.hit.t || (a.hit.t == b.hit.t && a.global < b.global);
    };
    int i = out.count;
    while (i > 0 && before(p, out.panes[i - 1])) --i;
    if (i > 0 && out.panes[i - 1].hit.t == p.hit.t && out.panes[i - 1].global == p.global) return;  // again
    if (i == ShadowHits::kMaxPanes) {
        out.more = true;
        return;
    }
    if (out.count == ShadowHits::kMaxPanes) {
        out.more = true;
        --out.count;
    }
    for (int k = out.count; k > i; --k) out.panes[k] = out.panes[k - 1];
    out.panes[i] = p;
    ++out.count;
}

// Margin of Embree's interval over ours: Embree computes t on the enlarged copy, a few
// roundings away from the test's t; it must not cull a candidate the test would accept.
inline float widen(float t) { return t + std::fabs(t) * 0x1p-12f + 0x1p-100f; }

// Embree's triangles are enlarged copies (below), so Embree reports every triangle the
// watertight test could accept, plus a hair more; each report is decided here by the test on
// the original vertices. The hit kept is in the context, Embree's tfar only culls (widened).
// kAlpha: the mesh has a cut-out, a triangle the test accepts counts only where the mask is
// present (before the tie-break: an absent face never wins a tie); meshes without one get the
// instance without that test.
template <bool kAlpha>
void filter_intersect(const RTCFilterFunctionNArguments* args) {
    auto* fc = reinterpret_cast<const FrameContext*>(args->context);
    const auto* m = static_cast<const MeshData*>(args->geometryUserPtr);
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] == 0) continue;
        const unsigned id = RTCRayN_id(args->ray, N, i);
        Best& b = fc->best[id];
        const uint32_t prim = RTCHitN_primID(args->hit, N, i), geom = RTCHitN_geomID(args->hit, N, i);
        float p[3][3];
        m->load(prim, p);
        TriHit h;
        bool take = watertight(fc->frames[id], p, b.t_lo, b.hit.valid() ? b.hit.t : b.t_hi, h) &&
                    m->seen(prim, fc->frames[id].from_camera);
        if constexpr (kAlpha) take = take && m->present(prim, h.u, h.v);
        // Of faces at the same t (coplanar, overlapping), the lowest global primitive id wins.
        if (take && b.hit.valid() && h.t == b.hit.t && m->global(prim) >= (*m->all)[b.hit.mesh]->global(b.hit.prim))
            take = false;
        if (!take) {
            args->valid[i] = 0;
            continue;
        }
        b.hit.t = h.t, b.hit.u = h.u, b.hit.v = h.v, b.hit.mesh = geom, b.hit.prim = prim;
        RTCRayN_tfar(args->ray, N, i) = widen(h.t);
    }
}

// The same test: occluded(r) == intersect(r).valid(). A shadow query (fc->shadow) lets the
// ray go on through a pane (valid = 0) and notes it; any other triangle stops it (kAlpha: where
// its cut-out is present).
template <bool kAlpha>
void filter_occluded(const RTCFilterFunctionNArguments* args) {
    auto* fc = reinterpret_cast<const FrameContext*>(args->context);
    const auto* m = static_cast<const MeshData*>(args->geometryUserPtr);
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] == 0) continue;
        const unsigned id = RTCRayN_id(args->ray, N, i);
        const Best& b = fc->best[id];
        const uint32_t prim = RTCHitN_primID(args->hit, N, i);
        float p[3][3];
        m->load(prim, p);
        TriHit h;
        bool take = watertight(fc->frames[id], p, b.t_lo, b.t_hi, h) && m->seen(prim, fc->frames[id].from_camera);
        if constexpr (kAlpha) take = take && m->present(prim, h.u, h.v);
        if (!take) {
            args->valid[i] = 0;
            continue;
        }
        const ShadowState* sh = fc->shadow;
        if (!sh || !m->material || !sh->pane_material[m->material[prim]]) continue;  // blocks
        // A pane: the ray goes on.
        args->valid[i] = 0;
        if (h.t >= sh->pane_lo && h.t < sh->pane_hi)
            add_pane(*sh->out, {{h.t, RTCHitN_geomID(args->hit, N, i), prim, h.u, h.v}, m->global(prim)});
    }
}

// Embree's copy of a triangle: each vertex moved outwards along its angle's bisector so that
// every edge moves out by `pad` (2^-14 of the largest coordinate, at least 2^-14 m), the
// move capped at 16 pad for sharp angles; in the triangle's plane.
void enlarge(const float (&p)[3][3], float* out) {
    double mag = 1.0;
    for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) mag = std::max(mag, std::fabs(double(p[k][a])));
    const double pad = mag * 0x1p-14;
    for (int k = 0; k < 3; ++k) {
        double e1[3], e2[3], l1 = 0, l2 = 0;
        for (int a = 0; a < 3; ++a) {
            e1[a] = double(p[(k + 1) % 3][a]) - p[k][a];
            e2[a] = double(p[(k + 2) % 3][a]) - p[k][a];
            l1 += e1[a] * e1[a];
            l2 += e2[a] * e2[a];
        }
        l1 = std::sqrt(l1), l2 = std::sqrt(l2);
        double bis[3], lb = 0, cosang = 0;
        for (int a = 0; a < 3; ++a) {
            e1[a] /= l1, e2[a] /= l2;
            bis[a] = e1[a] + e2[a];
            lb += bis[a] * bis[a];
            cosang += e1[a] * e2[a];
        }
        lb = std::sqrt(lb);
        const double sin_half = std::sqrt(std::max(0.0, (1.0 - cosang) / 2.0));
        const double move = pad / std::max(sin_half, 1.0 / 16.0);
        for (int a = 0; a < 3; ++a) {
            const double q = double(p[k][a]) - bis[a] / lb * move;
            out[3 * k + a] = std::isfinite(q) ? float(q) : p[k][a];  // degenerate: unchanged
        }
    }
}

}  // namespace

static void embree_error(void*, RTCError code, const char* message) {
    // Embree errors are bugs or resource exhaustion, not user input; an exception must not
    // cross Embree's C interface, so report and stop.
    std::fprintf(stderr, "vitrail: internal error: Embree error %d: %s\n", static_cast<int>(code),
                 message ? message : "");
    std::abort();
}

static bool embree_memory(void* user, ssize_t bytes, bool /*post*/) {
    static_cast<Accel::Impl*>(user)->bytes += bytes;
    return true;
}

Accel::Accel(BuildQuality quality) : m_impl(std::make_unique<Impl>()) {
    m_impl->device = rtcNewDevice("verbose=0");
    if (!m_impl->device) throw std::runtime_error("cannot create the Embree device");
    rtcSetDeviceErrorFunction(m_impl->device, embree_error, nullptr);
    rtcSetDeviceMemoryMonitorFunction(m_impl->device, embree_memory, m_impl.get());
    m_impl->scene = rtcNewScene(m_impl->device);
    rtcSetSceneBuildQuality(m_impl->scene,
                            quality == BuildQuality::High ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
    rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST);
}

Accel::~Accel() {
    if (m_impl->scene) rtcReleaseScene(m_impl->scene);
    if (m_impl->device) rtcReleaseDevice(m_impl->device);
}

uint32_t Accel::add_mesh(const AccelMeshView& mesh) {
    m_impl->meshes.push_back(std::make_unique<MeshData>(MeshData{mesh.positions,
                                                                 mesh.indices,
                                                                 mesh.global_prim,
                                                                 mesh.prim_offset,
                                                                 mesh.material,
                                                                 mesh.alpha,
                                                                 mesh.uvs,
                                                                 nullptr,
                                                                 &m_impl->meshes,
                                                                 {},
                                                                 {},
                                                                 {}}));
    if ((mesh.alpha == nullptr) != (mesh.uvs == nullptr))
        throw std::logic_error("Accel::add_mesh: an alpha cut-out needs the mesh's uvs");
    MeshData& md = *m_impl->meshes.back();
    const size_t n = mesh.triangle_count;
    // The visibility test only for a mesh with a restricted triangle: the others pay nothing.
    if (mesh.material && mesh.material_visibility)
        for (size_t t = 0; t < n && !md.visibility; ++t)
            if (mesh.material_visibility[mesh.material[t]] != Visibility::All) md.visibility = mesh.material_visibility;
    md.enlarged.resize(9 * n + 1);  // + 1: Embree reads vertices with 16-byte loads
    md.serial.resize(3 * n);
    md.own.resize(9 * n);
    // In parallel: a sub-model loaded out of core is on the tail's critical path (docs/ddm.md).
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
            float p[3][3];
            md.load_source(static_cast<uint32_t>(t), p);
            std::memcpy(&md.own[9 * t], p, sizeof(p));
            enlarge(p, &md.enlarged[9 * t]);
            for (size_t i = 3 * t; i < 3 * t + 3; ++i) md.serial[i] = static_cast<uint32_t>(i);
        }
    });
    m_impl->bytes += static_cast<int64_t>((md.enlarged.size() + md.own.size()) * sizeof(float) +
                                          md.serial.size() * sizeof(uint32_t));
    RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, md.enlarged.data(), 0,
                               3 * sizeof(float), 3 * n);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, md.serial.data(), 0,
                               3 * sizeof(uint32_t), n);
    rtcSetGeometryUserData(geom, &md);
    rtcSetGeometryIntersectFilterFunction(geom, mesh.alpha ? filter_intersect<true> : filter_intersect<false>);
    rtcSetGeometryOccludedFilterFunction(geom, mesh.alpha ? filter_occluded<true> : filter_occluded<false>);
    rtcCommitGeometry(geom);
    const uint32_t id = rtcAttachGeometry(m_impl->scene, geom);
    rtcReleaseGeometry(geom);
    ++m_mesh_count;
    return id;
}

void Accel::commit() { rtcCommitScene(m_impl->scene); }

static void to_embree(const Ray& r, RTCRayHit& rh) {
    rh.ray.org_x = r.org.x;
    rh.ray.org_y = r.org.y;
    rh.ray.org_z = r.org.z;
    rh.ray.dir_x = r.dir.x;
    rh.ray.dir_y = r.dir.y;
    rh.ray.dir_z = r.dir.z;
    rh.ray.tnear = r.t_lo;
    rh.ray.tfar = widen(r.t_hi);
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

Hit Accel::intersect(const Ray& ray) const {
    const RayFrame frame = frame_of(ray);
    Best best{ray.t_lo, ray.t_hi, {}};
    FrameContext fc{{}, &frame, &best};
    rtcInitIntersectContext(&fc.ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcIntersect1(m_impl->scene, &fc.ctx, &rh);
    return best.hit;
}

bool Accel::occluded(const Ray& ray) const {
    const RayFrame frame = frame_of(ray);
    Best best{ray.t_lo, ray.t_hi, {}};
    FrameContext fc{{}, &frame, &best};
    rtcInitIntersectContext(&fc.ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcOccluded1(m_impl->scene, &fc.ctx, &rh.ray);
    return rh.ray.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
}

void Accel::shadow(const Ray& ray, float pane_lo, float pane_hi, const uint8_t* pane_material, ShadowHits& out) const {
    out.blocked = out.more = false;
    out.count = 0;
    const RayFrame frame = frame_of(ray);
    Best best{ray.t_lo, ray.t_hi, {}};
    ShadowState st{pane_lo, pane_hi, pane_material, &out};
    FrameContext fc{{}, &frame, &best, &st};
    rtcInitIntersectContext(&fc.ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcOccluded1(m_impl->scene, &fc.ctx, &rh.ray);
    out.blocked = rh.ray.tfar < 0.0f;
}

static void set_coherence(RTCIntersectContext& ctx, Accel::Coherence c) {
    ctx.flags = c == Accel::Coherence::Coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
}

void Accel::intersect(std::span<const Ray> rays, std::span<Hit> hits, Coherence c) const {
    constexpr size_t kChunk = 256;
    RTCRayHit buf[kChunk];
    RayFrame frames[kChunk];
    Best best[kChunk];
    FrameContext fc{{}, frames, best};
    rtcInitIntersectContext(&fc.ctx);
    set_coherence(fc.ctx, c);
    for (size_t base = 0; base < rays.size(); base += kChunk) {
        const size_t n = std::min(kChunk, rays.size() - base);
        for (size_t i = 0; i < n; ++i) {
            to_embree(rays[base + i], buf[i]);
            buf[i].ray.id = static_cast<unsigned>(i);
            frames[i] = frame_of(rays[base + i]);
            best[i] = {rays[base + i].t_lo, rays[base + i].t_hi, {}};
        }
        rtcIntersect1M(m_impl->scene, &fc.ctx, buf, static_cast<unsigned>(n), sizeof(RTCRayHit));
        for (size_t i = 0; i < n; ++i) hits[base + i] = best[i].hit;
    }
}

int64_t Accel::memory_bytes() const { return m_impl->bytes.load(); }

}  // namespace vitrail::geometry
