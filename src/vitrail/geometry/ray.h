#pragma once
// Rays and hits as the acceleration structure sees them. A ray is (o, d, [t_lo, t_hi)): the
// origin and direction are never modified once a path segment starts, only the interval
// moves (docs/ddm.md "Routing and hand-over"), so every code path computes the same hits.
#include <cstdint>

#include "vitrail/core/math.h"

namespace vitrail::geometry {

inline constexpr uint32_t kInvalidId = 0xffffffffu;

struct Ray {
    Vec3f org;
    Vec3f dir;  // unit length for camera/shading rays: t is then a distance in metres
    float t_lo = 0.0f;
    float t_hi = kInfinity;
    // A camera ray or the specular chain that follows it (no diffuse vertex yet): it sees the
    // surfaces of Visibility::CameraOnly materials and not those of HiddenFromCamera ones (accel.h).
    bool from_camera = false;
};

struct Hit {
    float t = kInfinity;
    uint32_t mesh = kInvalidId;  // index of the mesh (Embree geometry id)
    uint32_t prim = kInvalidId;  // triangle index within the mesh
    float u = 0, v = 0;          // barycentrics of vertices 1 and 2
    bool valid() const { return mesh != kInvalidId; }
};

// Wächter & Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection", Ray
// Tracing Gems ch. 6, listing 6-1: moves p off the surface along n (which must point to the
// side the new ray leaves towards) by a few ULPs of its integer representation, and by a
// fixed amount near the origin where ULPs are too small.
inline Vec3f offset_ray_origin(Vec3f p, Vec3f n) {
    constexpr float kOrigin = 1.0f / 32.0f;
    constexpr float kFloatScale = 1.0f / 65536.0f;
    constexpr float kIntScale = 256.0f;
    Vec3f out;
    for (int i = 0; i < 3; ++i) {
        const int of_i = static_cast<int>(kIntScale * n[i]);
        int32_t bits;
        std::memcpy(&bits, &p[i], 4);
        bits += (p[i] < 0) ? -of_i : of_i;
        float p_i;
        std::memcpy(&p_i, &bits, 4);
        out[i] = std::fabs(p[i]) < kOrigin ? p[i] + kFloatScale * n[i] : p_i;
    }
    return out;
}

}  // namespace vitrail::geometry
