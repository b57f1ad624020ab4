#include "vitrail/geometry/accel.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "vitrail/core/error.h"

namespace vitrail::geometry {

// One mesh as the user-geometry callbacks read it (the callbacks' user data).
struct MeshData {
    const float* positions;
    const uint32_t* indices;
    const uint32_t* global_prim;
    uint32_t prim_offset;
    const std::vector<std::unique_ptr<MeshData>>* all;  // every mesh of the Accel, by geometry id
    uint32_t global(uint32_t prim) const { return global_prim ? global_prim[prim] : prim_offset + prim; }
    void load(uint32_t prim, float (&p)[3][3]) const {
        for (int k = 0; k < 3; ++k) {
            const float* q = positions + 3 * size_t(indices[3 * size_t(prim) + k]);
            p[k][0] = q[0], p[k][1] = q[1], p[k][2] = q[2];
        }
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
    return RayFrame(o, d);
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

// Every query passes this context (Embree hands it to the callbacks): the frames of its rays,
// computed once per ray instead of once per triangle tried, indexed by RTCRay::id.
struct FrameContext {
    RTCIntersectContext ctx;  // first: Embree passes &ctx to the callbacks
    const RayFrame* frames;
};

inline const RayFrame& frame_of(const RTCIntersectContext* c, RTCRayN* ray, unsigned N, unsigned i) {
    return reinterpret_cast<const FrameContext*>(c)->frames[RTCRayN_id(ray, N, i)];
}

// A triangle's box for Embree's BVH, padded so that every point the test above accepts (a
// point of the triangle, up to a few float roundings) is well inside it: the traversal then
// reaches the triangle whenever the test would accept it, and the BVH decides only the order
// in which triangles are tried, never the answer.
void tri_bounds(const RTCBoundsFunctionArguments* args) {
    const auto* m = static_cast<const MeshData*>(args->geometryUserPtr);
    float p[3][3];
    m->load(args->primID, p);
    float lo[3], hi[3], mag = 1.0f;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::min({p[0][a], p[1][a], p[2][a]});
        hi[a] = std::max({p[0][a], p[1][a], p[2][a]});
        mag = std::max({mag, std::fabs(lo[a]), std::fabs(hi[a])});
    }
    const float pad = mag * 0x1p-13f;  // ~1000 float ulps of the largest coordinate (>= 0.12 mm)
    RTCBounds* b = args->bounds_o;
    b->lower_x = lo[0] - pad, b->lower_y = lo[1] - pad, b->lower_z = lo[2] - pad;
    b->upper_x = hi[0] + pad, b->upper_y = hi[1] + pad, b->upper_z = hi[2] + pad;
}

void tri_intersect(const RTCIntersectFunctionNArguments* args) {
    const auto* m = static_cast<const MeshData*>(args->geometryUserPtr);
    const uint32_t prim = args->primID;
    float p[3][3];
    m->load(prim, p);
    const unsigned N = args->N;
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, N);
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] == 0) continue;
        float& tfar = RTCRayN_tfar(ray, N, i);
        TriHit h;
        if (!watertight(frame_of(args->context, ray, N, i), p, RTCRayN_tnear(ray, N, i), tfar, h)) continue;
        // Of faces at the same t (coplanar, overlapping), the lowest global primitive id wins.
        const unsigned kept = RTCHitN_geomID(hit, N, i);
        if (h.t == tfar && kept != RTC_INVALID_GEOMETRY_ID &&
            m->global(prim) >= (*m->all)[kept]->global(RTCHitN_primID(hit, N, i)))
            continue;
        tfar = h.t;
        RTCHitN_u(hit, N, i) = h.u;
        RTCHitN_v(hit, N, i) = h.v;
        RTCHitN_Ng_x(hit, N, i) = 0.0f;  // unused: the caller computes normals from the mesh
        RTCHitN_Ng_y(hit, N, i) = 0.0f;
        RTCHitN_Ng_z(hit, N, i) = 0.0f;
        RTCHitN_geomID(hit, N, i) = args->geomID;
        RTCHitN_primID(hit, N, i) = prim;
        RTCHitN_instID(hit, N, i, 0) = RTC_INVALID_GEOMETRY_ID;
    }
}

// The same test: occluded(ray) is exactly intersect(ray).valid().
void tri_occluded(const RTCOccludedFunctionNArguments* args) {
    const auto* m = static_cast<const MeshData*>(args->geometryUserPtr);
    float p[3][3];
    m->load(args->primID, p);
    const unsigned N = args->N;
    RTCRayN* ray = args->ray;
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] == 0) continue;
        float& tfar = RTCRayN_tfar(ray, N, i);
        TriHit h;
        if (watertight(frame_of(args->context, ray, N, i), p, RTCRayN_tnear(ray, N, i), tfar, h))
            tfar = -std::numeric_limits<float>::infinity();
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
    RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(mesh.triangle_count));
    m_impl->meshes.push_back(std::make_unique<MeshData>(
        MeshData{mesh.positions, mesh.indices, mesh.global_prim, mesh.prim_offset, &m_impl->meshes}));
    rtcSetGeometryUserData(geom, m_impl->meshes.back().get());
    rtcSetGeometryBoundsFunction(geom, tri_bounds, nullptr);
    rtcSetGeometryIntersectFunction(geom, tri_intersect);
    rtcSetGeometryOccludedFunction(geom, tri_occluded);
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
    rh.ray.tfar = r.t_hi;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

static Hit from_embree(const RTCRayHit& rh) {
    Hit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.t = rh.ray.tfar;
    h.mesh = rh.hit.geomID;
    h.prim = rh.hit.primID;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    return h;
}

Hit Accel::intersect(const Ray& ray) const {
    const RayFrame frame = frame_of(ray);
    FrameContext fc{{}, &frame};
    rtcInitIntersectContext(&fc.ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcIntersect1(m_impl->scene, &fc.ctx, &rh);
    return from_embree(rh);
}

bool Accel::occluded(const Ray& ray) const {
    const RayFrame frame = frame_of(ray);
    FrameContext fc{{}, &frame};
    rtcInitIntersectContext(&fc.ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcOccluded1(m_impl->scene, &fc.ctx, &rh.ray);
    return rh.ray.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
}

void Accel::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
    constexpr size_t kChunk = 256;
    RTCRayHit buf[kChunk];
    RayFrame frames[kChunk];
    FrameContext fc{{}, frames};
    rtcInitIntersectContext(&fc.ctx);
    for (size_t base = 0; base < rays.size(); base += kChunk) {
        const size_t n = std::min(kChunk, rays.size() - base);
        for (size_t i = 0; i < n; ++i) {
            to_embree(rays[base + i], buf[i]);
            buf[i].ray.id = static_cast<unsigned>(i);
            frames[i] = frame_of(rays[base + i]);
        }
        rtcIntersect1M(m_impl->scene, &fc.ctx, buf, static_cast<unsigned>(n), sizeof(RTCRayHit));
        for (size_t i = 0; i < n; ++i) hits[base + i] = from_embree(buf[i]);
    }
}

int64_t Accel::memory_bytes() const { return m_impl->bytes.load(); }

}  // namespace vitrail::geometry
