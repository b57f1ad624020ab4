#include "vitrail/optics/lambertian.h"

namespace vitrail::optics {

Vec2f sample_concentric_disk(Vec2f u) {
    const float ox = 2.0f * u.x - 1.0f, oy = 2.0f * u.y - 1.0f;
    if (ox == 0.0f && oy == 0.0f) return {0.0f, 0.0f};
    float r, theta;
    if (std::fabs(ox) > std::fabs(oy)) {
        r = ox;
        theta = (kPi / 4.0f) * (oy / ox);
    } else {
        r = oy;
        theta = kPi / 2.0f - (kPi / 4.0f) * (ox / oy);
    }
    return {r * std::cos(theta), r * std::sin(theta)};
}

Vec3f sample_cosine_hemisphere(Vec2f u) {
    const Vec2f d = sample_concentric_disk(u);
    const float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
    return {d.x, d.y, z};
}

BsdfSample LambertianBsdf::sample(Vec3f wo, float, Vec2f u2, const SampledWavelengths&) const {
    BsdfSample s;
    if (wo.z <= 0.0f) return s;  // below the horizon: black (one-sided, see the header)
    s.wi = sample_cosine_hemisphere(u2);
    s.pdf = s.wi.z * kInvPi;
    s.f = m_rho * kInvPi;
    s.flags = kBsdfReflection | kBsdfDiffuse;
    return s;
}

std::string LambertianBsdf::to_string() const { return fmt::format("LambertianBsdf[max {:g}]", m_rho.max_value()); }

}  // namespace vitrail::optics
