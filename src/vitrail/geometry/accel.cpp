#include "vitrail/geometry/accel.h"

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdio>
#include <limits>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "vitrail/core/error.h"

namespace vitrail::geometry {

struct Accel::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::atomic<int64_t> bytes{0};
    struct Ids {
        const uint32_t* global_prim;
        uint32_t prim_offset;
        uint32_t global(uint32_t prim) const { return global_prim ? global_prim[prim] : prim_offset + prim; }
    };
    std::vector<std::unique_ptr<Ids>> ids;  // per geometry (the filter's user data)
};

namespace {

// An intersection context that remembers, per ray of a call, the t of the hit kept so far
// (Embree sets tfar to the candidate's t before calling the filter).
struct TieContext {
    RTCIntersectContext ctx;  // first: Embree passes &ctx to the filter
    const Accel::Impl* impl;
    float* kept_t;            // indexed by RTCRay::id
};

void closest_tie_filter(const RTCFilterFunctionNArguments* args) {
    const auto* tc = reinterpret_cast<const TieContext*>(args->context);
    const auto* ids = static_cast<const Accel::Impl::Ids*>(args->geometryUserPtr);
    RTCHitN* kept = RTCRayHitN_HitN(reinterpret_cast<RTCRayHitN*>(args->ray), args->N);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        const float t = RTCRayN_tfar(args->ray, args->N, i);
        float& best = tc->kept_t[RTCRayN_id(args->ray, args->N, i)];
        if (t > best) {
            args->valid[i] = 0;
            continue;
        }
        if (t == best) {
            const uint32_t kg = RTCHitN_geomID(kept, args->N, i);
            if (kg != RTC_INVALID_GEOMETRY_ID) {
                const uint32_t kept_id = tc->impl->ids[kg]->global(RTCHitN_primID(kept, args->N, i));
                if (ids->global(RTCHitN_primID(args->hit, args->N, i)) >= kept_id) {
                    args->valid[i] = 0;
                    continue;
                }
            }
        }
        best = t;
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
    RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions, 0,
                               3 * sizeof(float), mesh.vertex_count);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices, 0,
                               3 * sizeof(uint32_t), mesh.triangle_count);
    m_impl->ids.push_back(std::make_unique<Impl::Ids>(Impl::Ids{mesh.global_prim, mesh.prim_offset}));
    rtcSetGeometryUserData(geom, m_impl->ids.back().get());
    rtcSetGeometryIntersectFilterFunction(geom, closest_tie_filter);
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
    float kept = std::numeric_limits<float>::infinity();
    TieContext tc{{}, m_impl.get(), &kept};
    rtcInitIntersectContext(&tc.ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcIntersect1(m_impl->scene, &tc.ctx, &rh);
    return from_embree(rh);
}

bool Accel::occluded(const Ray& ray) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    to_embree(ray, rh);
    rtcOccluded1(m_impl->scene, &ctx, &rh.ray);
    return rh.ray.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
}

void Accel::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
    constexpr size_t kChunk = 256;
    RTCRayHit buf[kChunk];
    float kept[kChunk];
    TieContext tc{{}, m_impl.get(), kept};
    rtcInitIntersectContext(&tc.ctx);
    for (size_t base = 0; base < rays.size(); base += kChunk) {
        const size_t n = std::min(kChunk, rays.size() - base);
        for (size_t i = 0; i < n; ++i) {
            to_embree(rays[base + i], buf[i]);
            buf[i].ray.id = static_cast<unsigned>(i);
            kept[i] = std::numeric_limits<float>::infinity();
        }
        rtcIntersect1M(m_impl->scene, &tc.ctx, buf, static_cast<unsigned>(n), sizeof(RTCRayHit));
        for (size_t i = 0; i < n; ++i) hits[base + i] = from_embree(buf[i]);
    }
}

int64_t Accel::memory_bytes() const { return m_impl->bytes.load(); }

}  // namespace vitrail::geometry
