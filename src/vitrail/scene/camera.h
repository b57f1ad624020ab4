#pragma once
// Cameras. World frame: metres, Z up, +Y north, +X east (docs/scene-format.md, "camera").
// Image rows go top to bottom; the camera's right vector is normalize(forward x up), so the
// image is not mirrored, unless `mirror` (right = up x forward: the image mirrored left-right,
// as Virtuelium's Polar and FishEye cameras draw it). Kinds (docs/scene-format.md gives each mapping):
//  - perspective: a pinhole, fov_deg the full vertical field of view;
//  - orthographic: parallel rays along the view direction through a window view_height_m high
//    (its width from the aspect ratio), centred on the eye;
//  - fisheye: equidistant (the angle from the axis grows linearly with the distance from the
//    image centre), fov_deg the full angle across the image circle, whose diameter is the
//    smaller image side; no ray outside the circle (a black pixel). With fisheye_law
//    Virtuelium (its FishEyeCameraShape, docs/virtuelium.md "Cameras"): at d = 2 r / max(W, H)
//    (r the pixel's distance from the centre) the ray is normalize(cos(pi d) forward +
//    sin(pi d) (x right + y up) / max(W, H)), (x, y) the offset from the centre: 360 degrees
//    across the larger side, 90 at d = 1/2, not equidistant between;
//  - latlong: a 360° x 180° latitude-longitude panorama; the image centre looks along the view
//    direction, longitude grows to the right, latitude upward (about the up vector).
// Pixel sampling: "jitter" (a uniform position in the pixel per sample) or "corner" (every
// sample through the pixel's top-left corner, Virtuelium's single ray per pixel).
// A crop renders the sub-rectangle [crop_x0, crop_x0 + width) x [crop_y0, crop_y0 + height) of a
// frame_width x frame_height frame: rays and random streams are the full frame's, so its pixels
// equal the full render's bit for bit.
#include <cstdint>

#include "vitrail/core/math.h"

namespace vitrail::scene {

enum class CameraType : uint8_t { Perspective, Orthographic, Fisheye, LatLong };
enum class PixelSampling : uint8_t { Jitter, Corner };
enum class FisheyeLaw : uint8_t { Equidistant, Virtuelium };

// "perspective" -> Perspective ...; false if unknown.
bool camera_type_from_string(const char* name, CameraType& out);
const char* to_string(CameraType t);

struct Camera {
    CameraType type = CameraType::Perspective;
    PixelSampling pixel_sampling = PixelSampling::Jitter;
    bool mirror = false;  // the image mirrored left-right (right = up x forward)
    FisheyeLaw fisheye_law = FisheyeLaw::Equidistant;
    Vec3f eye{0, 0, 0};
    Vec3f look_at{0, 1, 0};
    Vec3f up{0, 0, 1};
    float fov_deg = 60.0f;        // perspective: full vertical field of view; fisheye: across the circle
    float view_height_m = 1.0f;   // orthographic: height of the window, metres
    int width = 960;              // the rendered image (the crop's size when cropped)
    int height = 540;
    int frame_width = 0, frame_height = 0;  // the full frame (0: width x height, no crop)
    int crop_x0 = 0, crop_y0 = 0;

    // Precomputed by prepare().
    Vec3f forward, right, up_ortho;
    float tan_half = 0.0f;

    // Validates (eye != look_at, up not parallel to the view direction, the field of view of
    // the kind). Returns "" when valid, else what is wrong.
    const char* prepare();

    int full_width() const { return frame_width > 0 ? frame_width : width; }
    int full_height() const { return frame_height > 0 ? frame_height : height; }
    bool cropped() const { return frame_width > 0; }
    // Restricts the render to [x0, x1) x [y0, y1) of the full frame; "" or what is wrong.
    const char* set_crop(int x0, int y0, int x1, int y1);
    // Index of image pixel (x, y) in the full frame (random streams), and back to the image.
    uint32_t frame_pixel(uint32_t x, uint32_t y) const {
        return (y + static_cast<uint32_t>(crop_y0)) * static_cast<uint32_t>(full_width()) + x +
               static_cast<uint32_t>(crop_x0);
    }
    uint32_t image_pixel(uint32_t frame_index) const {
        if (!cropped()) return frame_index;
        const uint32_t fw = static_cast<uint32_t>(frame_width);
        return (frame_index / fw - static_cast<uint32_t>(crop_y0)) * static_cast<uint32_t>(width) +
               frame_index % fw - static_cast<uint32_t>(crop_x0);
    }

    // The primary ray through frame position (x, y) in pixels (continuous; (0,0) is the frame's
    // top-left corner). False: no ray there (outside a fisheye's circle).
    bool ray(float x, float y, Vec3f& origin, Vec3f& dir) const;
    // The frame position a direction from the eye is seen at (perspective, fisheye, latlong):
    // the inverse of ray(); false when the camera does not see it.
    bool frame_position(Vec3f dir, float& x, float& y) const;

    // Direction through frame position (x, y) (the ray's, or the view direction where there is none).
    Vec3f direction(float x, float y) const {
        Vec3f o, d;
        return ray(x, y, o, d) ? d : forward;
    }
};

}  // namespace vitrail::scene
