#include "vitrail/scene/camera.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace vitrail::scene {

bool camera_type_from_string(const char* name, CameraType& out) {
    static constexpr struct {
        const char* name;
        CameraType type;
    } kTypes[] = {{"perspective", CameraType::Perspective},
                  {"orthographic", CameraType::Orthographic},
                  {"fisheye", CameraType::Fisheye},
                  {"latlong", CameraType::LatLong}};
    for (const auto& t : kTypes)
        if (std::strcmp(name, t.name) == 0) {
            out = t.type;
            return true;
        }
    return false;
}

const char* to_string(CameraType t) {
    switch (t) {
        case CameraType::Perspective: return "perspective";
        case CameraType::Orthographic: return "orthographic";
        case CameraType::Fisheye: return "fisheye";
        case CameraType::LatLong: return "latlong";
    }
    return "?";
}

const char* Camera::prepare() {
    const Vec3f d = look_at - eye;
    if (!(length(d) > 0.0f)) return "eye and look_at coincide";
    forward = normalize(d);
    const Vec3f r = cross(forward, up);
    if (!(length(r) > 1e-6f * length(up))) return "up is parallel to the viewing direction";
    right = normalize(r);
    up_ortho = cross(right, forward);
    if (mirror) right = -right;
    switch (type) {
        case CameraType::Perspective:
            if (!(fov_deg > 0.0f && fov_deg < 179.0f)) return "fov_deg must be in (0, 179)";
            tan_half = std::tan(degrees_to_radians(fov_deg) * 0.5f);
            break;
        case CameraType::Fisheye:
            if (!(fov_deg > 0.0f && fov_deg <= 360.0f)) return "a fisheye's fov_deg must be in (0, 360]";
            if (fisheye_law == FisheyeLaw::Virtuelium && fov_deg != 360.0f)
                return "fov_deg: Virtuelium's fisheye law spans 360 degrees (give 360 or leave it out)";
            break;
        case CameraType::Orthographic:
            if (!(view_height_m > 0.0f && std::isfinite(view_height_m))) return "view_height_m must be positive";
            break;
        case CameraType::LatLong: break;
    }
    return "";
}

const char* Camera::set_crop(int x0, int y0, int x1, int y1) {
    const int fw = full_width(), fh = full_height();
    if (!(0 <= x0 && x0 < x1 && x1 <= fw && 0 <= y0 && y0 < y1 && y1 <= fh))
        return "expected 0 <= X0 < X1 <= width and 0 <= Y0 < Y1 <= height";
    frame_width = fw;
    frame_height = fh;
    crop_x0 = x0;
    crop_y0 = y0;
    width = x1 - x0;
    height = y1 - y0;
    return "";
}

bool Camera::ray(float x, float y, Vec3f& origin, Vec3f& dir) const {
    const float w = static_cast<float>(full_width()), h = static_cast<float>(full_height());
    origin = eye;
    switch (type) {
        case CameraType::Perspective: {
            const float sx = (2.0f * x / w - 1.0f) * tan_half * (w / h);
            const float sy = (1.0f - 2.0f * y / h) * tan_half;
            dir = normalize(forward + right * sx + up_ortho * sy);
            return true;
        }
        case CameraType::Orthographic: {
            const float sx = (x / w - 0.5f) * view_height_m * (w / h);
            const float sy = (0.5f - y / h) * view_height_m;
            origin = eye + right * sx + up_ortho * sy;
            dir = forward;
            return true;
        }
        case CameraType::Fisheye: {
            if (fisheye_law == FisheyeLaw::Virtuelium) {
                const float m = std::max(w, h), dx = x - 0.5f * w, dy = 0.5f * h - y;
                const float d = 2.0f * std::sqrt(dx * dx + dy * dy) / m;
                if (d > 1.0f) return false;
                const float s = std::sin(kPi * d) / m;
                dir = normalize(forward * std::cos(kPi * d) + right * (s * dx) + up_ortho * (s * dy));
                return true;
            }
            // Equidistant: θ = (r / R) fov / 2, R the circle's radius in pixels.
            const float radius = 0.5f * std::min(w, h);
            const float dx = x - 0.5f * w, dy = 0.5f * h - y;
            const float r = std::sqrt(dx * dx + dy * dy);
            if (r > radius) return false;
            const float theta = r / radius * degrees_to_radians(fov_deg) * 0.5f;
            const float st = std::sin(theta);
            const float cx = r > 0 ? dx / r : 0.0f, cy = r > 0 ? dy / r : 0.0f;
            dir = normalize(forward * std::cos(theta) + right * (st * cx) + up_ortho * (st * cy));
            return true;
        }
        case CameraType::LatLong: {
            const float lon = 2.0f * kPi * (x / w - 0.5f), lat = kPi * (0.5f - y / h);
            const float cl = std::cos(lat);
            dir = normalize(forward * (cl * std::cos(lon)) + right * (cl * std::sin(lon)) + up_ortho * std::sin(lat));
            return true;
        }
    }
    return false;
}

bool Camera::frame_position(Vec3f dir, float& x, float& y) const {
    const float w = static_cast<float>(full_width()), h = static_cast<float>(full_height());
    dir = normalize(dir);
    const float f = dot(dir, forward), r = dot(dir, right), u = dot(dir, up_ortho);
    switch (type) {
        case CameraType::Perspective:
            if (!(f > 0)) return false;
            x = 0.5f * w * (1.0f + r / (f * tan_half * (w / h)));
            y = 0.5f * h * (1.0f - u / (f * tan_half));
            return true;
        case CameraType::Orthographic: return false;
        case CameraType::Fisheye: {
            const float theta = std::acos(std::clamp(f, -1.0f, 1.0f));
            if (fisheye_law == FisheyeLaw::Virtuelium) {
                // The angle from the axis, atan2(sin(pi d) d / 2, cos(pi d)), grows from 0 to pi
                // with d in [0, 1]: bisection for d.
                float lo = 0.0f, hi = 1.0f;
                for (int i = 0; i < 40; ++i) {
                    const float mid = 0.5f * (lo + hi);
                    (std::atan2(std::sin(kPi * mid) * mid * 0.5f, std::cos(kPi * mid)) < theta ? lo : hi) = mid;
                }
                const float radius = 0.25f * (lo + hi) * std::max(w, h);
                const float s = std::sqrt(r * r + u * u);
                x = 0.5f * w + (s > 0 ? radius * r / s : 0.0f);
                y = 0.5f * h - (s > 0 ? radius * u / s : 0.0f);
                return true;
            }
            const float half = degrees_to_radians(fov_deg) * 0.5f;
            if (theta > half) return false;
            const float radius = 0.5f * std::min(w, h) * theta / half;
            const float s = std::sqrt(r * r + u * u);
            x = 0.5f * w + (s > 0 ? radius * r / s : 0.0f);
            y = 0.5f * h - (s > 0 ? radius * u / s : 0.0f);
            return true;
        }
        case CameraType::LatLong: {
            const float lon = std::atan2(r, f), lat = std::asin(std::clamp(u, -1.0f, 1.0f));
            x = w * (lon / (2.0f * kPi) + 0.5f);
            y = h * (0.5f - lat / kPi);
            return true;
        }
    }
    return false;
}

}  // namespace vitrail::scene
