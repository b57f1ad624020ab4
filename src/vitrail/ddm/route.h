#pragma once
// Routing by ray parameter through the directory's kd tree (docs/ddm.md): for a ray (o, d)
// and a parameter t, the sub-domain whose half-open interval [t_enter, t_exit) contains t, and
// t_exit. It never locates a rounded point o + t d: at each split plane it compares t with the
// plane's parameter (plane - o_a) / d_a, so on a plane the ray belongs to the side d points
// into, and a ray parallel to a plane stays on a fixed side (o_a < plane: left, else right).
// t_exit > t always, so a segment visits each sub-domain at most once: no ping-pong.
#include <cstdint>

#include "vitrail/core/math.h"
#include "vitrail/ddm/partition.h"

namespace vitrail::ddm {

struct RouteResult {
    int sd = -1;          // -1: the ray has left (or misses) the scene box
    float t_exit = 0.0f;  // end of the sub-domain's interval along the ray
};

RouteResult route(const Directory& d, Vec3f org, Vec3f dir, float t);

// The query's far end in a sub-domain: t_exit plus a margin so that Embree's own (scaled)
// interval test cannot drop a hit whose computed t is below t_exit; hits with t >= t_exit are
// then rejected by the caller (they belong to the next sub-domain).
inline float query_far(float t_exit, float t_hi) {
    const float f = t_exit * (1.0f + 0x1p-16f) + 1e-6f;
    return f < t_hi ? f : t_hi;
}

}  // namespace vitrail::ddm
