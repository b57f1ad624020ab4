// The cameras (orthographic, fisheye, lat-long, pixel-corner sampling), the lights without a
// surface (point, spot, parallel beam) and the crop, against closed forms: docs/scene-format.md.
#include <gtest/gtest.h>

#include <cmath>

#include "support/paths.h"
#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "vitrail/core/rng.h"
#include "vitrail/io/image_io.h"
#include "vitrail/render/renderer.h"

using namespace vitrail;

namespace {

ImageF render_spectral(const scene::Scene& s, int threads = 0, uint64_t* checksum = nullptr) {
    render::RenderOptions o;
    o.threads = threads;
    o.spectral_bins = 1;
    render::RenderStats st;
    auto film = render::render_image(s, o, st);
    if (checksum) *checksum = film->checksum();
    return film->spectral(s.settings.spp);
}

scene::MeshMap ground(float half = 100) {
    scene::MeshMap m;
    m["plane"] = test::quad_mesh({-half, -half, 0}, {2 * half, 0, 0}, {0, 2 * half, 0}, "ground");
    return m;
}

// A diffuse plane z = 0 of reflectance rho seen from above by `camera`, lit by `light`.
Json plane_scene(const Json& camera, const Json& light, float rho, const char* integrator = "direct") {
    Json j;
    j["camera"] = camera;
    // A range beyond 360-830 nm has the flat wavelength pdf (docs/color.md), with which each
    // sample's one-bin estimate of a flat spectrum is exact (the visible pdf only on average).
    j["render"] = {{"spp", 2},
                   {"integrator", integrator},
                   {"max_depth", 8},
                   {"seed", 7},
                   {"wavelength_range_nm", {300, 1000}}};
    j["materials"] = {{"ground", {{"type", "diffuse"}, {"reflectance", rho}}}};
    j["meshes"] = Json::array({{{"file", "plane"}}});
    j["lights"] = Json::array({light});
    return j;
}

Json down_camera(int w, int h, const char* type = "perspective") {
    Json c = {{"type", type},    {"eye", {0, 0, 4}}, {"look_at", {0, 0, 0}},
              {"up", {0, 1, 0}}, {"width", w},       {"height", h}};
    if (std::string(type) == "perspective") c["fov_deg"] = 60;
    return c;
}

// Where the ray of frame pixel (x, y)'s top-left corner meets the plane z = 0.
Vec3f corner_hit(const scene::Camera& cam, int x, int y) {
    Vec3f o, d;
    EXPECT_TRUE(cam.ray(float(x), float(y), o, d));
    return o + d * (-o.z / d.z);
}

}  // namespace

TEST(Cameras, MappingsRoundTrip) {
    // ray() then frame_position() gives the frame position back, for every kind that has an inverse.
    for (const char* type : {"perspective", "fisheye", "latlong"}) {
        scene::Camera c;
        ASSERT_TRUE(scene::camera_type_from_string(type, c.type));
        c.eye = {1, 2, 3};
        c.look_at = {2, 4, 2.5f};
        c.up = {0, 0, 1};
        c.width = 64;
        c.height = 48;
        c.fov_deg = c.type == scene::CameraType::Fisheye ? 300.0f : 70.0f;
        ASSERT_STREQ(c.prepare(), "");
        int tried = 0;
        for (int i = 0; i < 2000; ++i) {
            const float x = 64 * to_unit_float(mix64(2 * i)), y = 48 * to_unit_float(mix64(2 * i + 1));
            Vec3f o, d;
            if (!c.ray(x, y, o, d)) {
                EXPECT_EQ(c.type, scene::CameraType::Fisheye);
                continue;
            }
            ++tried;
            EXPECT_NEAR(length(d), 1.0f, 1e-5f);
            float bx = 0, by = 0;
            ASSERT_TRUE(c.frame_position(d, bx, by)) << type;
            EXPECT_NEAR(bx, x, 2e-3f) << type << " " << x << "," << y;
            EXPECT_NEAR(by, y, 2e-3f) << type << " " << x << "," << y;
        }
        EXPECT_GT(tried, 1000) << type;
    }
}

TEST(Cameras, FisheyeAndLatLongGeometry) {
    scene::Camera c;
    c.type = scene::CameraType::Fisheye;
    c.fov_deg = 180;
    c.width = c.height = 100;
    c.eye = {0, 0, 0};
    c.look_at = {1, 0, 0};
    c.up = {0, 0, 1};
    ASSERT_STREQ(c.prepare(), "");
    Vec3f o, d;
    // Equidistant: half-way to the rim is 45 degrees from the axis; the rim of a 180 degree
    // fisheye is 90 degrees; the top of the circle looks up.
    ASSERT_TRUE(c.ray(50, 25, o, d));
    EXPECT_NEAR(d.x, std::cos(kPi / 4), 1e-5f);
    EXPECT_NEAR(d.z, std::sin(kPi / 4), 1e-5f);
    ASSERT_TRUE(c.ray(100, 50, o, d));  // right edge: right = forward x up = -y
    EXPECT_NEAR(d.y, -1.0f, 1e-5f);
    EXPECT_FALSE(c.ray(2, 2, o, d)) << "outside the image circle: no ray";
    // Lat-long: the centre looks forward, the top row up, the left and right edges backward.
    c.type = scene::CameraType::LatLong;
    c.width = 200;
    ASSERT_STREQ(c.prepare(), "");
    ASSERT_TRUE(c.ray(100, 50, o, d));
    EXPECT_NEAR(d.x, 1.0f, 1e-6f);
    ASSERT_TRUE(c.ray(100, 0, o, d));
    EXPECT_NEAR(d.z, 1.0f, 1e-6f);
    ASSERT_TRUE(c.ray(150, 50, o, d));  // 90 degrees to the right
    EXPECT_NEAR(d.y, -1.0f, 1e-6f);
    ASSERT_TRUE(c.ray(0, 50, o, d));
    EXPECT_NEAR(d.x, -1.0f, 1e-6f);
}

TEST(Cameras, VirtueliumsFisheyeLaw) {
    // FisheyeLaw::Virtuelium (FishEyeCameraShape): at d = 2 r / max(W, H) the ray is
    // normalize(cos(pi d), sin(pi d) x / max(W, H), sin(pi d) y / max(W, H)) in (forward, right,
    // up): the axis at the centre, 90 degrees at d = 1/2, 180 at the rim of a disc across the
    // larger side, and atan2(sin(pi d) d / 2, cos(pi d)) between (7.1 degrees at d = 1/4).
    scene::Camera c;
    c.type = scene::CameraType::Fisheye;
    c.fisheye_law = scene::FisheyeLaw::Virtuelium;
    c.fov_deg = 360;
    c.width = 200;
    c.height = 100;
    c.eye = {0, 0, 0};
    c.look_at = {1, 0, 0};
    c.up = {0, 0, 1};
    ASSERT_STREQ(c.prepare(), "");
    Vec3f o, d;
    auto angle = [&](float x, float y) {
        EXPECT_TRUE(c.ray(x, y, o, d)) << x << ", " << y;
        return std::acos(std::clamp(d.x, -1.0f, 1.0f));
    };
    EXPECT_NEAR(angle(100, 50), 0.0f, 1e-6f);
    EXPECT_NEAR(angle(150, 50), kPi / 2, 1e-5f);  // d = 2 * 50 / 200 = 1/2
    EXPECT_NEAR(d.y, -1.0f, 1e-5f);                // to the right: right = forward x up = -y
    EXPECT_NEAR(angle(125, 50), std::atan2(std::sin(kPi / 4) / 8, std::cos(kPi / 4)), 1e-5f);
    EXPECT_NEAR(angle(100, 25), std::atan2(std::sin(kPi / 4) / 8, std::cos(kPi / 4)), 1e-5f);
    EXPECT_GT(d.z, 0.0f);  // up the image is up
    EXPECT_NEAR(angle(199.9f, 50), kPi, 2e-3f);  // the rim of the larger side
    EXPECT_FALSE(c.ray(200, 0, o, d)) << "beyond d = 1: no ray";
    // frame_position inverts it.
    for (const Vec3f p : {Vec3f{100, 50, 0}, Vec3f{125, 40, 0}, Vec3f{170, 80, 0}, Vec3f{30, 20, 0}}) {
        ASSERT_TRUE(c.ray(p.x, p.y, o, d));
        float x = 0, y = 0;
        ASSERT_TRUE(c.frame_position(d, x, y));
        EXPECT_NEAR(x, p.x, 1e-2f);
        EXPECT_NEAR(y, p.y, 1e-2f);
    }
    c.fov_deg = 180;
    EXPECT_STRNE(c.prepare(), "") << "the law spans 360 degrees";
}

TEST(Cameras, MirrorFlipsLeftAndRight) {
    // "mirror": the ray at (x, y) is the unmirrored camera's at (W - x, y), for every kind, and
    // frame_position() inverts it.
    for (const char* type : {"perspective", "orthographic", "fisheye", "latlong"}) {
        scene::Camera a, b;
        ASSERT_TRUE(scene::camera_type_from_string(type, a.type));
        a.eye = {1, 2, 3};
        a.look_at = {2, 4, 2.5f};
        a.width = 64;
        a.height = 48;
        a.fov_deg = a.type == scene::CameraType::Fisheye ? 300.0f : 70.0f;
        b = a;
        b.mirror = true;
        ASSERT_STREQ(a.prepare(), "");
        ASSERT_STREQ(b.prepare(), "");
        for (int i = 0; i < 200; ++i) {
            const float x = 64 * to_unit_float(mix64(2 * i)), y = 48 * to_unit_float(mix64(2 * i + 1));
            Vec3f oa, da, ob, db;
            const bool ha = a.ray(64 - x, y, oa, da), hb = b.ray(x, y, ob, db);
            ASSERT_EQ(ha, hb) << type;
            if (!ha) continue;
            for (int k = 0; k < 3; ++k) {
                EXPECT_NEAR(db[k], da[k], 1e-5f) << type;
                EXPECT_NEAR(ob[k], oa[k], 1e-5f) << type;
            }
            float bx = 0, by = 0;
            if (b.frame_position(db, bx, by)) {
                EXPECT_NEAR(bx, x, 2e-3f) << type;
                EXPECT_NEAR(by, y, 2e-3f) << type;
            }
        }
    }
    // Virtuelium's Polar (PolarCameraShape::getRay): pixel (i, j) looks along (cos phi sin theta,
    // sin phi sin theta, cos theta), phi = 2 pi (i/W - 1/2), theta = pi j/H: the mirrored latlong
    // along +x with z up, through the pixel's corner.
    scene::Camera p;
    p.type = scene::CameraType::LatLong;
    p.look_at = {1, 0, 0};
    p.width = 36;
    p.height = 18;
    p.mirror = true;
    ASSERT_STREQ(p.prepare(), "");
    for (int j = 0; j < 18; ++j)
        for (int i = 0; i < 36; ++i) {
            const double phi = 2 * M_PI * (i / 36.0 - 0.5), theta = M_PI * j / 18.0;
            Vec3f o, d;
            ASSERT_TRUE(p.ray(float(i), float(j), o, d));
            EXPECT_NEAR(d.x, std::cos(phi) * std::sin(theta), 1e-5) << i << "," << j;
            EXPECT_NEAR(d.y, std::sin(phi) * std::sin(theta), 1e-5) << i << "," << j;
            EXPECT_NEAR(d.z, std::cos(theta), 1e-5) << i << "," << j;
        }
}

TEST(Cameras, OrthographicViewOfLitPlaneIsUniform) {
    // A tilted orthographic camera over a plane under a sun: every pixel L = rho E cos(theta) / pi.
    Json cam = {{"type", "orthographic"}, {"eye", {1, -2, 3}}, {"look_at", {0, 0, 0}}, {"up", {0, 0, 1}},
                {"view_height_m", 2.5},   {"width", 12},       {"height", 9}};
    const float el = degrees_to_radians(50.0f);
    Json sun = {{"type", "sun"},
                {"direction", {std::cos(el), 0.0f, std::sin(el)}},
                {"irradiance", 3.0},
                {"angular_diameter_deg", 0}};
    const auto s = test::scene_from(plane_scene(cam, sun, 0.4f), ground());
    EXPECT_EQ(s.camera.type, scene::CameraType::Orthographic);
    const ImageF L = render_spectral(s);
    const double expected = 0.4 * 3.0 * std::sin(el) / kPiD;
    for (float v : L.data) EXPECT_NEAR(v, expected, 1e-5 * expected);
    // Parallel rays: the window's corners land view_height_m apart on the image's vertical.
    Vec3f o0, d0, o1, d1;
    ASSERT_TRUE(s.camera.ray(0, 0, o0, d0));
    ASSERT_TRUE(s.camera.ray(0, 9, o1, d1));
    EXPECT_NEAR(length(o1 - o0), 2.5f, 1e-5f);
    EXPECT_TRUE(d0.x == d1.x && d0.y == d1.y && d0.z == d1.z) << "one direction for every pixel";
}

TEST(Cameras, LatLongViewOfUniformSkyIsUniform) {
    // No surface in view (a 1 mm quad 100 m away): a lat-long panorama of a sky of constant
    // radiance L is L in every pixel, poles included; and so is a 360 degree fisheye's circle.
    for (const char* type : {"latlong", "fisheye"}) {
        Json j;
        j["camera"] = {{"type", type},    {"eye", {0, 0, 0}}, {"look_at", {0, 1, 0}},
                       {"up", {0, 0, 1}}, {"width", 24},      {"height", 12}};
        if (std::string(type) == "fisheye") j["camera"]["fov_deg"] = 360;
        j["camera"]["pixel_sampling"] = "corner";  // a pixel is inside the circle or not
        j["render"] = {{"spp", 4}, {"integrator", "path"}, {"wavelength_range_nm", {300, 1000}}};  // flat pdf: exact
        j["materials"] = {{"ground", {{"type", "diffuse"}, {"reflectance", 0.5}}}};
        j["meshes"] = Json::array({{{"file", "plane"}}});
        j["lights"] = Json::array({{{"type", "environment"}, {"radiance", 0.75}}});
        scene::MeshMap m;
        m["plane"] = test::quad_mesh({100, 100, 100}, {1e-3f, 0, 0}, {0, 1e-3f, 0}, "ground");
        const auto s = test::scene_from(j, m);
        const ImageF L = render_spectral(s);
        int inside = 0;
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 24; ++x) {
                const float v = L.pixel(x, y)[0];
                if (std::string(type) == "fisheye" && v == 0) continue;  // corners outside the circle
                ++inside;
                EXPECT_NEAR(v, 0.75f, 1e-5f) << type << " " << x << "," << y;
            }
        EXPECT_GE(inside, std::string(type) == "latlong" ? 288 : 100) << type;
    }
}

TEST(Lights, PointLightOverDiffusePlane) {
    // Every sample through its pixel's corner: pixel (x, y) sees exactly the point the corner ray
    // hits, where L = rho / pi I cos(theta) / r^2. Path tracing gives the same image as direct.
    const float rho = 0.6f, I = 5.0f;
    Json cam = down_camera(10, 8);
    cam["pixel_sampling"] = "corner";
    const Vec3f lp{0.7f, -0.4f, 1.5f};
    Json light = {{"type", "point"}, {"position", {lp.x, lp.y, lp.z}}, {"intensity", I}};
    const auto sd = test::scene_from(plane_scene(cam, light, rho, "direct"), ground());
    const auto sp = test::scene_from(plane_scene(cam, light, rho, "path"), ground());
    uint64_t cd = 0, cp = 0;
    const ImageF Ld = render_spectral(sd, 0, &cd), Lp = render_spectral(sp, 0, &cp);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 10; ++x) {
            const Vec3f q = corner_hit(sd.camera, x, y), d = lp - q;
            const double r2 = dot(d, d), cos_t = d.z / std::sqrt(r2);
            const double expected = rho / kPiD * I * cos_t / r2;
            EXPECT_NEAR(Ld.pixel(x, y)[0], expected, 2e-5 * expected) << x << "," << y;
        }
    EXPECT_EQ(cd, cp) << "path == direct where only direct light exists";
    // The same light given by its power: I = P / (4 pi).
    Json by_power = light;
    by_power.erase("intensity");
    by_power["power"] = 4 * kPiD * I;
    const ImageF Lw = render_spectral(test::scene_from(plane_scene(cam, by_power, rho, "direct"), ground()));
    for (size_t i = 0; i < Lw.data.size(); ++i) EXPECT_NEAR(Lw.data[i], Ld.data[i], 1e-6 * Ld.data[i]);
}

TEST(Lights, LambertianPointIsCosineAboutItsNormalAndDarkBehind) {
    // A lambertian_point 1.5 m above the plane, its normal tilted 50 degrees from straight down:
    // L = rho / pi I max(0, cos a) cos(theta) / r^2, a the angle from the normal; the points the
    // normal turns away from are dark. Given by power, I = P / pi.
    const float rho = 0.6f, I = 2.0f;
    Json cam = down_camera(16, 12);
    cam["pixel_sampling"] = "corner";
    const Vec3f lp{0.2f, -0.1f, 1.5f};
    const Vec3f n = normalize(Vec3f{std::sin(degrees_to_radians(50.0f)), 0, -std::cos(degrees_to_radians(50.0f))});
    Json light = {{"type", "lambertian_point"}, {"position", {lp.x, lp.y, lp.z}}, {"normal", {n.x, n.y, n.z}},
                  {"intensity", I}};
    const auto s = test::scene_from(plane_scene(cam, light, rho, "direct"), ground());
    const ImageF L = render_spectral(s);
    int dark = 0, lit = 0;
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 16; ++x) {
            const Vec3f q = corner_hit(s.camera, x, y), d = lp - q;
            const double r2 = dot(d, d), r = std::sqrt(r2), cos_t = d.z / r, cos_a = -dot(d, n) / r;
            const double expected = cos_a > 0 ? rho / kPiD * I * cos_a * cos_t / r2 : 0.0;
            EXPECT_NEAR(L.pixel(x, y)[0], expected, 2e-5 * (rho / kPiD * I / (lp.z * lp.z))) << x << "," << y;
            (expected > 0 ? lit : dark) += 1;
        }
    EXPECT_GT(dark, 10);
    EXPECT_GT(lit, 10);
    Json by_power = light;
    by_power.erase("intensity");
    by_power["power"] = kPiD * I;
    const ImageF Lw = render_spectral(test::scene_from(plane_scene(cam, by_power, rho, "direct"), ground()));
    for (size_t i = 0; i < Lw.data.size(); ++i) EXPECT_NEAR(Lw.data[i], L.data[i], 1e-6 * L.data[i] + 1e-12);
}

TEST(Lights, SpotIsZeroOutsideItsCone) {
    // A spot 2 m above the plane pointing down, cone 25 degrees with a 10 degree soft edge:
    // full intensity within 15 degrees of the axis, the smoothstep between, 0 beyond 25.
    const float rho = 0.5f, I = 3.0f, h = 2.0f;
    Json cam = down_camera(16, 16);
    cam["pixel_sampling"] = "corner";
    Json light = {{"type", "spot"},       {"position", {0, 0, h}}, {"direction", {0, 0, -1}},
                  {"cone_angle_deg", 25}, {"falloff_deg", 10},     {"intensity", I}};
    const auto s = test::scene_from(plane_scene(cam, light, rho), ground());
    const ImageF L = render_spectral(s);
    int zero = 0, full = 0, soft = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const Vec3f q = corner_hit(s.camera, x, y);
            const Vec3f d = Vec3f{0, 0, h} - q;
            const float r2 = dot(d, d), cos_t = d.z / std::sqrt(r2);
            const float angle = std::acos(cos_t) * 180 / kPi;
            const float v = L.pixel(x, y)[0];
            if (angle > 25.01f) {
                EXPECT_EQ(v, 0.0f) << "outside the cone at " << angle << " degrees";
                ++zero;
            } else if (angle < 14.99f) {
                const double expected = rho / kPiD * I * cos_t / r2;
                EXPECT_NEAR(v, expected, 2e-5 * expected);
                ++full;
            } else {
                const float t = (cos_t - std::cos(degrees_to_radians(25.0f))) /
                                (std::cos(degrees_to_radians(15.0f)) - std::cos(degrees_to_radians(25.0f)));
                const double expected = rho / kPiD * I * cos_t / r2 * t * t * (3 - 2 * t);
                EXPECT_NEAR(v, expected, 1e-4 * (rho / kPiD * I / (h * h)));
                ++soft;
            }
        }
    EXPECT_GT(zero, 50);
    EXPECT_GT(full, 4);
    EXPECT_GT(soft, 4);
}

TEST(Lights, ParallelBeamLightsOnlyItsRectangle) {
    // A beam of irradiance E through the rectangle [-1, 0.5] x [-0.5, 1] at z = 3, travelling
    // down at 30 degrees from the vertical in the x-z plane: on the plane z = 0, L = rho E
    // cos(theta) / pi inside the rectangle's shadow (shifted by -3 tan 30 deg in x), 0 outside.
    const float rho = 0.7f, E = 2.0f, th = degrees_to_radians(30.0f);
    Json cam = down_camera(20, 20, "orthographic");
    cam["view_height_m"] = 4.0;
    cam["pixel_sampling"] = "corner";
    Json light = {{"type", "beam"},
                  {"corner", {-1, -0.5, 3}},
                  {"u", {1.5, 0, 0}},
                  {"v", {0, 1.5, 0}},
                  {"direction", {-std::sin(th), 0.0f, -std::cos(th)}},
                  {"irradiance", E}};
    const auto s = test::scene_from(plane_scene(cam, light, rho), ground());
    const ImageF L = render_spectral(s);
    const float shift = 3 * std::tan(th);
    int in = 0, out = 0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x) {
            const Vec3f q = corner_hit(s.camera, x, y);
            const float bx = q.x + shift, by = q.y;  // back along the beam to z = 3
            const float v = L.pixel(x, y)[0];
            const bool inside = bx > -1 && bx < 0.5f && by > -0.5f && by < 1.0f;
            const bool edge = std::fabs(bx + 1) < 1e-3f || std::fabs(bx - 0.5f) < 1e-3f ||
                              std::fabs(by + 0.5f) < 1e-3f || std::fabs(by - 1) < 1e-3f;
            if (edge) continue;
            if (inside) {
                EXPECT_NEAR(v, rho * E * std::cos(th) / kPi, 1e-5) << x << "," << y;
                ++in;
            } else {
                EXPECT_EQ(v, 0.0f) << x << "," << y;
                ++out;
            }
        }
    EXPECT_GT(in, 20);
    EXPECT_GT(out, 100);
    // Upstream of the rectangle nothing is lit: the same beam starting below the plane.
    Json under = light;
    under["corner"] = {-1, -0.5, -1};
    const ImageF U = render_spectral(test::scene_from(plane_scene(cam, under, rho), ground()));
    for (float v : U.data) EXPECT_EQ(v, 0.0f);
}

TEST(Cameras, CropPixelsEqualTheFullRender) {
    // A fisheye view of a plane under a spot and a point light, path traced: the crop's pixels
    // are the full render's bit for bit (fixed-point film, the full frame's random streams).
    Json cam = down_camera(24, 18, "fisheye");
    cam["fov_deg"] = 200;
    Json j = plane_scene(cam, {{"type", "point"}, {"position", {0.3, 0.2, 1}}, {"intensity", 2.0}}, 0.5f, "path");
    j["lights"].push_back({{"type", "spot"},
                           {"position", {-1, 0, 2}},
                           {"direction", {0.3, 0, -1}},
                           {"cone_angle_deg", 40},
                           {"intensity", 4.0}});
    j["materials"]["ground"]["reflectance"] = 0.5;
    scene::MeshMap m = ground(3);
    m["plane"] = test::merge(m["plane"], test::box_mesh({-0.5f, -0.5f, 0}, {0, 0, 0.6f}, false, "ground"));
    const auto full = test::scene_from(j, m);
    auto crop = test::scene_from(j, m);
    ASSERT_STREQ(crop.camera.set_crop(5, 3, 17, 11), "");
    EXPECT_EQ(crop.camera.width, 12);
    EXPECT_EQ(crop.camera.height, 8);
    const ImageF F = render_spectral(full), C = render_spectral(crop);
    ASSERT_EQ(C.width, 12);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 12; ++x) EXPECT_EQ(C.pixel(x, y)[0], F.pixel(x + 5, y + 3)[0]) << x << "," << y;
    EXPECT_STRNE(crop.camera.set_crop(0, 0, 25, 8), "") << "outside the frame";
    EXPECT_STRNE(crop.camera.set_crop(3, 3, 3, 5), "") << "empty";
}

namespace {

// A lat-long image environment (gray texels g(x, y)) written as EXR.
std::string write_env_exr(const std::string& name, int w, int h, float (*g)(int, int)) {
    ImageF im(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) im.pixel(x, y)[c] = g(x, y);
    const std::string path = test::temp_dir() + "/" + name;
    io::write_exr(path, im);
    return path;
}

Json env_scene(const Json& camera, const Json& env, const char* integrator, int spp) {
    Json j;
    j["camera"] = camera;
    j["render"] = {{"spp", spp}, {"integrator", integrator}, {"max_depth", 4}, {"seed", 9}};
    j["materials"] = {{"ground", {{"type", "diffuse"}, {"reflectance", 0.5}}}};
    j["meshes"] = Json::array({{{"file", "plane"}}});
    j["lights"] = Json::array({env});
    return j;
}

}  // namespace

TEST(Lights, WhiteImageEnvironmentEqualsUniformSky) {
    // A constant-white lat-long image seen by a lat-long camera (no surface in view) is the
    // uniform sky of the spectrum [1, 1, 1] upsampled (rgb_illuminant), times the scale.
    const std::string white = write_env_exr("env_white.exr", 16, 8, [](int, int) { return 1.0f; });
    Json cam = {{"type", "latlong"}, {"eye", {0, 0, 0}}, {"look_at", {1, 0, 0}},
                {"up", {0, 0, 1}},   {"width", 16},      {"height", 8}};
    scene::MeshMap far;
    far["plane"] = test::quad_mesh({100, 100, 100}, {1e-3f, 0, 0}, {0, 1e-3f, 0}, "ground");
    const Json img = {{"type", "environment"}, {"image", white}, {"scale", 2.0}};
    const Json uni = {{"type", "environment"}, {"radiance", {{"spectrum", {1, 1, 1}}, {"scale", 2.0}}}};
    const ImageF A = render_spectral(test::scene_from(env_scene(cam, img, "path", 4), far));
    const ImageF B = render_spectral(test::scene_from(env_scene(cam, uni, "path", 4), far));
    for (size_t i = 0; i < A.data.size(); ++i) EXPECT_NEAR(A.data[i], B.data[i], 2e-3 * B.data[i]);
    // Furnace: a diffuse plane under either sky (next-event estimation by texel vs uniform).
    Json down = {{"type", "orthographic"}, {"eye", {0, 0, 1}}, {"look_at", {0, 0, 0}},
                 {"up", {0, 1, 0}},        {"width", 8},       {"height", 8}};
    const ImageF P = render_spectral(test::scene_from(env_scene(down, img, "path", 64), ground()));
    const ImageF Q = render_spectral(test::scene_from(env_scene(down, uni, "path", 64), ground()));
    EXPECT_NEAR(test::channel_mean(P, 0), test::channel_mean(Q, 0), 0.02 * test::channel_mean(Q, 0));
}

TEST(Lights, SphereMapEnvironmentLooksUpTheMirrorBallTexel) {
    // "mapping": "sphere_map" (Virtuelium's Spherical environment): direction d reads the texel
    // u = d_x/(2m) + 1/2, v = d_y/(2m) + 1/2 (rows from the top), m = |d + (0, 0, 1)|. A map of
    // four quadrants, 0.5 + [u >= 1/2] + 2 [v >= 1/2], seen by a lat-long camera: each pixel whose
    // direction is clear of the quadrants' edges (|d_x|, |d_y| > 0.3, beyond the bilinear
    // filter's reach) shows its quadrant's value, against a white lat-long image.
    constexpr int S = 32, W = 32, H = 16;
    const std::string quad = write_env_exr("env_quadrants.exr", S, S, [](int x, int y) {
        return 0.5f + (x >= S / 2 ? 1.0f : 0.0f) + (y >= S / 2 ? 2.0f : 0.0f);
    });
    const std::string white = write_env_exr("env_white3.exr", 16, 8, [](int, int) { return 1.0f; });
    Json cam = {{"type", "latlong"}, {"eye", {0, 0, 0}}, {"look_at", {1, 0, 0}},
                {"up", {0, 0, 1}},   {"width", W},       {"height", H}};
    scene::MeshMap far;
    far["plane"] = test::quad_mesh({100, 100, 100}, {1e-3f, 0, 0}, {0, 1e-3f, 0}, "ground");
    const Json ball = {{"type", "environment"}, {"image", quad}, {"mapping", "sphere_map"}};
    const ImageF A = render_spectral(test::scene_from(env_scene(cam, ball, "path", 1), far));
    const ImageF B =
        render_spectral(test::scene_from(env_scene(cam, {{"type", "environment"}, {"image", white}}, "path", 1), far));
    int checked = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const double phi = 2 * kPiD * (0.5 - (i + 0.5) / W), theta = kPiD * (j + 0.5) / H;
            const double dx = std::sin(theta) * std::cos(phi), dy = std::sin(theta) * std::sin(phi);
            if (std::fabs(dx) < 0.3 || std::fabs(dy) < 0.3) continue;
            const double expected = 0.5 + (dx > 0 ? 1 : 0) + (dy > 0 ? 2 : 0);
            EXPECT_NEAR(A.pixel(i, j)[0] / B.pixel(i, j)[0], expected, 0.02 * expected) << i << ", " << j;
            ++checked;
        }
    EXPECT_GT(checked, 100);
    // A bad mapping or encoding is the key's error.
    Json bad = ball;
    bad["mapping"] = "cube";
    EXPECT_THROW(test::scene_from(env_scene(cam, bad, "path", 1), far), vitrail::InputError);
}

TEST(Lights, ImageEnvironmentIrradianceMatchesTheTexels) {
    // A gray image, bright toward the zenith and with a hot texel: a diffuse plane's radiance
    // under it over the one under a white image is Σ g Δφ (sin²θ1 - sin²θ0) / 2 / π over the
    // upper hemisphere's texels (rgb_unbounded is linear in a gray level).
    constexpr int W = 16, H = 8;
    auto g = [](int x, int y) { return (x == 5 && y == 1) ? 40.0f : (y < 4 ? 2.0f - 0.4f * y : 0.3f); };
    const std::string path = write_env_exr("env_gray.exr", W, H, g);
    const std::string white = write_env_exr("env_white2.exr", W, H, [](int, int) { return 1.0f; });
    double expected = 0;
    for (int y = 0; y < H / 2; ++y) {
        const double t0 = kPiD * y / H, t1 = kPiD * (y + 1) / H;
        for (int x = 0; x < W; ++x)
            expected += g(x, y) * (2 * kPiD / W) * (std::pow(std::sin(t1), 2) - std::pow(std::sin(t0), 2)) / 2;
    }
    expected /= kPiD;
    Json down = {{"type", "orthographic"}, {"eye", {0, 0, 1}}, {"look_at", {0, 0, 0}},
                 {"up", {0, 1, 0}},        {"width", 8},       {"height", 8}};
    const ImageF P = render_spectral(
        test::scene_from(env_scene(down, {{"type", "environment"}, {"image", path}}, "path", 256), ground()));
    const ImageF Q = render_spectral(
        test::scene_from(env_scene(down, {{"type", "environment"}, {"image", white}}, "direct", 16), ground()));
    EXPECT_NEAR(test::channel_mean(P, 0) / test::channel_mean(Q, 0), expected, 0.03 * expected);
}

TEST(Lights, PhotonAndSppmAgreeWithPathForPointSpotLambertianPointAndBeam) {
    // A closed diffuse room lit by a point light, a spot, a Lambertian point and a beam: the
    // photon maps (whose indirect light comes from the photon emitter) agree with path tracing
    // within noise.
    Json j;
    j["camera"] = {
        {"eye", {0.5, 0.1, 0.5}}, {"look_at", {0.5, 1, 0.3}}, {"fov_deg", 80}, {"width", 12}, {"height", 12}};
    j["render"] = {{"spp", 64}, {"integrator", "path"}, {"max_depth", 8}, {"seed", 5}};
    j["materials"] = {{"wall", {{"type", "diffuse"}, {"reflectance", 0.6}}}};
    j["meshes"] = Json::array({{{"file", "room"}}});
    j["lights"] = Json::array({{{"type", "point"}, {"position", {0.3, 0.6, 0.8}}, {"intensity", 0.5}},
                               {{"type", "spot"},
                                {"position", {0.7, 0.7, 0.9}},
                                {"direction", {0, 0.3, -1}},
                                {"cone_angle_deg", 40},
                                {"falloff_deg", 10},
                                {"intensity", 1.0}},
                               {{"type", "lambertian_point"},
                                {"position", {0.5, 0.95, 0.5}},
                                {"normal", {0.2, -1, -0.3}},
                                {"power", 1.5}},
                               {{"type", "beam"},
                                {"corner", {0.2, 0.3, 0.99}},
                                {"u", {0.3, 0, 0}},
                                {"v", {0, 0.3, 0}},
                                {"direction", {0.3, 0.4, -1}},
                                {"irradiance", 4.0}}});
    scene::MeshMap m;
    m["room"] = test::box_mesh({0, 0, 0}, {1, 1, 1}, true, "wall");
    const double path = test::channel_mean(render_spectral(test::scene_from(j, m)), 0);
    for (const char* integ : {"photon", "sppm"}) {
        j["render"]["integrator"] = integ;
        j["render"]["spp"] = 8;
        auto s = test::scene_from(j, m);
        s.settings.photon.photons = 200000;
        s.settings.photon.passes = 4;
        s.settings.photon.final_gather_rays = 16;
        const double v = test::channel_mean(render_spectral(s), 0);
        EXPECT_NEAR(v, path, 0.05 * path) << integ;
    }
}
