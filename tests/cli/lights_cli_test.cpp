// End to end: the new cameras and lights from scene JSON, --crop (the crop's pixels equal the
// full render's, with one domain, 3 sub-domains or 2 MPI ranks), a fisheye traces no ray outside
// its image circle, the spectrophotometer CSV of a uniform patch (the known spectrum), and bad
// input (one line, exit 2, nothing left behind).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/core/image.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string dir() { return test::scratch("lights_cli"); }

// A floor 4 m x 4 m (reflectance 0.5) with a block on it, written as OBJ beside the scene.
std::string scene_file(const std::string& name, const json& camera, const json& lights, const std::string& integ) {
    const std::string obj = dir() + "/room.obj";
    if (!fs::exists(obj)) {
        std::ofstream o(obj);
        o << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\n"
             "v -0.3 -0.3 0.5\nv 0.3 -0.3 0.5\nv 0.3 0.3 0.5\nv -0.3 0.3 0.5\n"
             "usemtl floor\nf 1 2 3\nf 1 3 4\nusemtl block\nf 5 6 7\nf 5 7 8\n";
    }
    json j;
    j["camera"] = camera;
    j["render"] = {{"spp", 4}, {"integrator", integ}, {"seed", 5}};
    j["materials"] = {{"floor", {{"type", "diffuse"}, {"reflectance", 0.5}}},
                      {"block", {{"type", "diffuse"}, {"reflectance", 0.8}}}};
    j["meshes"] = json::array({{{"file", "room.obj"}}});
    j["lights"] = lights;
    const std::string path = dir() + "/" + name + ".json";
    std::ofstream(path) << j.dump(2);
    return path;
}

json down_camera(const char* type) {
    json c = {{"type", type},    {"eye", {0, -0.5, 3}}, {"look_at", {0, 0, 0}},
              {"up", {0, 1, 0}}, {"width", 24},         {"height", 16}};
    if (std::string(type) == "fisheye") c["fov_deg"] = 180;
    if (std::string(type) == "orthographic") c["view_height_m"] = 3;
    return c;
}

// A point-like sun of irradiance 2 at elevation el (radians), from +x.
json sun_at(double el) {
    return json::array({{{"type", "sun"},
                         {"direction", {std::cos(el), 0, std::sin(el)}},
                         {"irradiance", 2},
                         {"angular_diameter_deg", 0}}});
}

// The spectrophotometer's CSV rows (bin_min_nm, bin_max_nm, radiance), its header checked.
std::vector<std::tuple<double, double, double>> spectro_rows(const std::string& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "wavelength_nm,bin_min_nm,bin_max_nm,radiance_W_m2_sr_nm");
    std::vector<std::tuple<double, double, double>> rows;
    while (std::getline(in, line)) {
        double c = 0, lo = 0, hi = 0, v = 0;
        EXPECT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &c, &lo, &hi, &v), 4) << line;
        rows.emplace_back(lo, hi, v);
    }
    return rows;
}

json all_lights() {
    return json::array({{{"type", "point"}, {"position", {1, 1, 1.5}}, {"intensity", 1.5}},
                        {{"type", "spot"},
                         {"position", {-1, 0, 2}},
                         {"direction", {0.4, 0, -1}},
                         {"cone_angle_deg", 35},
                         {"falloff_deg", 5},
                         {"intensity", 6}},
                        {{"type", "beam"},
                         {"corner", {-1.5, -1.5, 2.5}},
                         {"u", {1, 0, 0}},
                         {"v", {0, 1, 0}},
                         {"direction", {0, 0.2, -1}},
                         {"irradiance", 2}}});
}

ImageF read_exr(const std::string& path) { return io::read_exr(path); }

}  // namespace

TEST(LightsCli, CropEqualsTheFullRenderInEveryMode) {
    const std::string scene = scene_file("crop", down_camera("fisheye"), all_lights(), "path");
    const std::string full = dir() + "/full.exr";
    auto r = test::run_vitrail("render " + scene + " -q --threads 2 -o " + full);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF F = read_exr(full);
    for (const std::string mode : {"", "--domains 3", "mpi"}) {
        if (mode == "mpi" && !test::have_mpirun()) continue;  // the MPI column needs mpirun (the build's MPI)
        const std::string crop = dir() + "/crop" + std::to_string(mode.size()) + ".exr";
        const std::string args = "render " + scene + " -q --crop 4:3:19:12 -o " + crop;
        if (mode == "mpi") {
            const std::string log = dir() + "/mpi.log";
            const int rc =
                test::shell(test::mpirun_vitrail(2, 120) + args + " --domains 3 --threads 1 >" + log + " 2>&1");
            ASSERT_EQ(rc, 0) << test::slurp(log);
        } else {
            r = test::run_vitrail(args + " --threads 2 " + mode);
            ASSERT_EQ(r.exit_code, 0) << r.err;
        }
        const ImageF C = read_exr(crop);
        ASSERT_EQ(C.width, 15);
        ASSERT_EQ(C.height, 9);
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 15; ++x)
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(C.pixel(x, y)[c], F.pixel(x + 4, y + 3)[c]) << mode << " " << x << "," << y;
    }
}

// --crop-frame writes the crop at its place in the full frame, black elsewhere (Virtuelium's
// -a with -o): the EXR, the PNG and the luminance map.
TEST(LightsCli, CropFrameWritesTheFullFrameBlackOutsideTheCrop) {
    const std::string scene = scene_file("cropframe", down_camera("perspective"), all_lights(), "path");
    const std::string crop = dir() + "/cf_crop.exr", framed = dir() + "/cf_frame.exr", lum = dir() + "/cf_lum.exr",
                      png = dir() + "/cf_frame.png";
    auto r = test::run_vitrail("render " + scene + " -q --crop 4:3:19:12 -o " + crop);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_vitrail("render " + scene + " -q --crop 4:3:19:12 --crop-frame --luminance-map " + lum + " -o " +
                          framed);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_vitrail("render " + scene + " -q --crop 4:3:19:12 --crop-frame -o " + png);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF C = read_exr(crop), F = read_exr(framed), L = read_exr(lum), P = io::read_png(png);
    ASSERT_EQ(F.width, 24);
    ASSERT_EQ(F.height, 16);
    ASSERT_EQ(L.width, 24);
    ASSERT_EQ(P.width, 24);
    ASSERT_EQ(P.height, 16);
    int lit = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 24; ++x) {
            const bool in = x >= 4 && x < 19 && y >= 3 && y < 12;
            for (int c = 0; c < 3; ++c) {
                if (in) {
                    ASSERT_EQ(F.pixel(x, y)[c], C.pixel(x - 4, y - 3)[c]) << x << "," << y;
                } else {
                    ASSERT_EQ(F.pixel(x, y)[c], 0.0f) << x << "," << y;
                    ASSERT_EQ(P.pixel(x, y)[c], 0.0f) << x << "," << y;
                }
            }
            if (!in) ASSERT_EQ(L.pixel(x, y)[0], 0.0f);
            lit += in && L.pixel(x, y)[0] > 0;
        }
    EXPECT_GT(lit, 100);
    r = test::run_vitrail("render " + scene + " -q --crop-frame -o " + dir() + "/cf_bad.png");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--crop-frame"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir() + "/cf_bad.png"));
}

// A fisheye's pixels outside its image circle have no camera ray (scene::Camera::ray): they are
// not traced (render::RecordKernels::camera_sample, in one domain and in the sub-domains' engine,
// ddm/engine_trace.cpp), where they were traced with zero weight before. The image is the same
// bit for bit with 1 and 2 threads and 3 sub-domains, and so are the camera rays: those of the
// samples inside the circle, between spp times the pixels wholly inside it and spp times those
// that reach into it.
TEST(LightsCli, FisheyeTracesNoRayOutsideItsCircle) {
    const int W = 48, H = 32, spp = 4;
    json cam = down_camera("fisheye");
    cam["width"] = W;
    cam["height"] = H;
    const std::string scene = scene_file("fisheye_circle", cam, all_lights(), "path");
    std::string image;
    uint64_t one_domain_rays = 0;
    for (const std::string mode :
         {"--threads 1", "--threads 2", "--domains 1 --threads 2", "--domains 3 --threads 2"}) {
        const std::string out = dir() + "/fish" + std::to_string(mode.size()) + ".exr", stats = out + ".json";
        const auto r = test::run_vitrail("render " + scene + " -q --spp " + std::to_string(spp) + " " + mode +
                                         " --stats " + stats + " -o " + out);
        ASSERT_EQ(r.exit_code, 0) << mode << "\n" << r.err;
        const std::string bytes = test::slurp(out);
        ASSERT_FALSE(bytes.empty()) << mode;
        if (image.empty()) image = bytes;
        EXPECT_TRUE(bytes == image) << mode << ": not the --threads 1 image";
        const auto rays = json::parse(test::slurp(stats)).at("camera_rays").get<uint64_t>();
        if (one_domain_rays == 0) one_domain_rays = rays;
        EXPECT_EQ(rays, one_domain_rays) << mode;
    }
    // Pixel (x, y) is the square [x, x+1] x [y, y+1]; the circle has its centre at the frame's and
    // the radius min(W, H) / 2 (scene/camera.cpp).
    const double cx = 0.5 * W, cy = 0.5 * H, R = 0.5 * std::min(W, H);
    uint64_t inside = 0, reaching = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double far_x = std::max(std::abs(x - cx), std::abs(x + 1 - cx)),
                         far_y = std::max(std::abs(y - cy), std::abs(y + 1 - cy));
            const double near_x = std::clamp(cx, double(x), double(x + 1)) - cx,
                         near_y = std::clamp(cy, double(y), double(y + 1)) - cy;
            inside += far_x * far_x + far_y * far_y <= R * R;
            reaching += near_x * near_x + near_y * near_y <= R * R;
        }
    EXPECT_GE(one_domain_rays, inside * spp);
    EXPECT_LE(one_domain_rays, reaching * spp);
    EXPECT_LT(reaching * spp, uint64_t(W) * H * spp);  // the corners are outside the circle
}

TEST(LightsCli, SpectrophotometerOfUniformPatch) {
    // An orthographic view of the floor under a sun of irradiance E = 2 at 60 degrees of
    // elevation: every pixel's spectral radiance is rho E sin(60°) / pi, at every wavelength.
    // 40 samples per pixel stratify the hero wavelengths (and their rotations by a quarter of
    // the range) so that each of the 10 bins receives exactly 16 wavelengths per pixel, with
    // the flat wavelength pdf of a range beyond 360-830 nm (docs/color.md).
    const double el = 60 * M_PI / 180;
    const json sun = sun_at(el);
    json cam = down_camera("orthographic");
    cam["eye"] = {1.2, 1.2, 3};
    cam["look_at"] = {1.2, 1.2, 0};
    cam["view_height_m"] = 1;
    const std::string scene = scene_file("spectro", cam, sun, "direct");
    const std::string csv = dir() + "/spectro.csv";
    auto r = test::run_vitrail("render " + scene + " -q --spp 40 --wavelengths 300,1000 -o " + dir() +
                               "/spectro.png --crop 2:2:22:14"
                               " --spectrophotometer 4:3:20:13 --spectro-out " +
                               csv + " --spectro-bins 10");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const double expected = 0.5 * 2 * std::sin(el) / M_PI;
    const auto rows = spectro_rows(csv);
    EXPECT_EQ(rows.size(), 10u);
    for (const auto& [lo, hi, v] : rows) {
        EXPECT_NEAR(hi - lo, 70.0, 1e-3);
        EXPECT_NEAR(v, expected, 1e-5 * expected) << lo;
    }
}

TEST(LightsCli, SpectrophotometerAveragesOnlyThePixelsWithARay) {
    // A narrow fisheye (40 degrees across its circle) looking down at the floor under the sun,
    // its rays through the pixels' corners: every pixel whose corner is inside the circle sees
    // the floor, of radiance rho E sin(60°) / pi; the frame's corners have no ray. The whole frame's mean is that radiance (Virtuelium's
    // spectrophotometer), not diluted by the empty corners (about 21 % of the frame).
    const double el = 60 * M_PI / 180;
    const json sun = sun_at(el);
    json cam = down_camera("fisheye");
    cam["eye"] = {1.1, 1.1, 2};  // the circle sees the floor from 0.37 to 1.83 m: not the block
    cam["look_at"] = {1.1, 1.1, 0};
    cam["fov_deg"] = 40;
    cam["pixel_sampling"] = "corner";  // Virtuelium's rays: each pixel has a ray or none
    const std::string scene = scene_file("spectro_fish", cam, sun, "direct");
    const std::string csv = dir() + "/spectro_fish.csv";
    auto r = test::run_vitrail("render " + scene + " -q --spp 40 --wavelengths 300,1000 -o " + dir() +
                               "/spectro_fish.png --spectrophotometer 0:0:24:16 --spectro-out " + csv +
                               " --spectro-bins 10");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const double expected = 0.5 * 2 * std::sin(el) / M_PI;
    const auto rows = spectro_rows(csv);
    EXPECT_EQ(rows.size(), 10u);
    for (const auto& [lo, hi, v] : rows) EXPECT_NEAR(v, expected, 1e-5 * expected) << lo;
    // A rectangle in a corner, outside the circle, has nothing to average.
    fs::remove(csv);
    r = test::run_vitrail("render " + scene + " -q --spp 1 -o " + dir() +
                          "/spectro_fish2.png --spectrophotometer 0:0:2:2 --spectro-out " + csv);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("no pixel of it has a camera ray"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(csv));
    EXPECT_FALSE(fs::exists(dir() + "/spectro_fish2.png"));
}

TEST(LightsCli, BadInputIsOneLineExit2) {
    json bad_cam = down_camera("perspective");
    bad_cam["type"] = "pinhole";
    json bad_spot = all_lights();
    bad_spot[1]["cone_angle_deg"] = 190;
    json bad_fish = down_camera("fisheye");
    bad_fish["fov_deg"] = 400;
    json flat_beam = all_lights();
    flat_beam[2]["direction"] = {1, 0, 0};
    const std::string good = scene_file("good", down_camera("latlong"), all_lights(), "path");
    struct Case {
        std::string args, needle;
    };
    const std::vector<Case> cases = {
        {scene_file("badcam", bad_cam, all_lights(), "path"), "pinhole"},
        {scene_file("badspot", down_camera("latlong"), bad_spot, "path"), "cone_angle_deg"},
        {scene_file("badfish", bad_fish, all_lights(), "path"), "fov_deg"},
        {scene_file("flatbeam", down_camera("latlong"), flat_beam, "path"), "plane of its rectangle"},
        {good + " --crop 0:0:25:16", "--crop"},
        {good + " --crop 5:5:5:9", "--crop"},
        {good + " --crop 1:2:3", "--crop"},
        {good + " --crop 4:4:10:10 --spectrophotometer 0:0:8:8 --spectro-out " + dir() + "/x.csv",
         "--spectrophotometer"},
        {good + " --spectrophotometer 0:0:8:8", "--spectro-out"},
        {good + " --spectrophotometer 0:0:8:8 --spectro-out " + dir() + "/x.txt", "--spectro-out"},
    };
    for (const auto& c : cases) {
        const std::string out = dir() + "/bad.png";
        fs::remove(out);
        const auto r = test::run_vitrail("render " + c.args + " -q -o " + out);
        EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.args;
        EXPECT_FALSE(fs::exists(dir() + "/x.csv"));
    }
}

TEST(LightsCli, InfoNamesTheCameraKindAndTheLocalLights) {
    const std::string fish = scene_file("info_fish", down_camera("fisheye"), all_lights(), "path");
    auto r = test::run_vitrail("info --json " + fish);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["camera"]["type"], "fisheye");
    EXPECT_DOUBLE_EQ(j["camera"]["fov_deg"].get<double>(), 180.0);
    std::vector<std::string> kinds;
    for (const auto& l : j["lights"]) kinds.push_back(l["type"]);
    EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "point"), 1);
    EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "spot"), 1);
    EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "beam"), 1);
    for (const auto& l : j["lights"]) {
        if (l["type"] == "spot") {
            EXPECT_NEAR(l["direction"][0].get<double>(), 0.4 / std::sqrt(1.16), 1e-6);
        }
        // The beam's rectangle is 1 m^2, crossed at cos = 1/sqrt(1.04).
        if (l["type"] == "beam") {
            EXPECT_NEAR(l["cross_section_m2"].get<double>(), 1 / std::sqrt(1.04), 1e-5);
        }
    }
    r = test::run_vitrail("info " + fish);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("camera      fisheye, 24 x 16, fov 180.0 deg"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 point, 1 spot, 1 beam"), std::string::npos) << r.out;
    const std::string ortho = scene_file("info_ortho", down_camera("orthographic"), all_lights(), "path");
    r = test::run_vitrail("info --json " + ortho);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["camera"]["type"], "orthographic");
    EXPECT_DOUBLE_EQ(json::parse(r.out)["camera"]["view_height_m"].get<double>(), 3.0);
}
