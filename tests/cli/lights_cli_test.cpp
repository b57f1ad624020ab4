// End to end: the new cameras and lights from scene JSON, --crop (the crop's pixels equal the
// full render's, with one domain, 3 sub-domains or 2 MPI ranks), the spectrophotometer CSV of a
// uniform patch (the known spectrum), and bad input (one line, exit 2, nothing left behind).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/paths.h"
#include "vitrail/core/image.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string dir() {
    static const std::string d = [] {
        const std::string p = test::temp_dir() + "/lights_cli_" + std::to_string(::getpid());
        fs::create_directories(p);
        return p;
    }();
    return d;
}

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
    const bool mpirun = std::system("command -v mpirun >/dev/null 2>&1") == 0;
    for (const std::string mode : {"", "--domains 3", "mpi"}) {
        if (mode == "mpi" && !mpirun) continue;  // the MPI column needs mpirun (installed with the build's MPI)
        const std::string crop = dir() + "/crop" + std::to_string(mode.size()) + ".exr";
        const std::string args = "render " + scene + " -q --crop 4:3:19:12 -o " + crop;
        if (mode == "mpi") {
            const std::string log = dir() + "/mpi.log";
            const int rc =
                std::system(("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                             "OMPI_MCA_rmaps_base_oversubscribe=1 timeout 120 mpirun --oversubscribe "
                             "--bind-to none -np 2 '" +
                             test::vitrail_exe() + "' " + args + " --domains 3 --threads 1 >" + log + " 2>&1")
                                .c_str());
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

TEST(LightsCli, SpectrophotometerOfUniformPatch) {
    // An orthographic view of the floor under a sun of irradiance E = 2 at 60 degrees of
    // elevation: every pixel's spectral radiance is rho E sin(60°) / pi, at every wavelength.
    // 40 samples per pixel stratify the hero wavelengths (and their rotations by a quarter of
    // the range) so that each of the 10 bins receives exactly 16 wavelengths per pixel, with
    // the flat wavelength pdf of a range beyond 360-830 nm (docs/color.md).
    const double el = 60 * M_PI / 180;
    json sun = json::array({{{"type", "sun"},
                             {"direction", {std::cos(el), 0, std::sin(el)}},
                             {"irradiance", 2},
                             {"angular_diameter_deg", 0}}});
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
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "wavelength_nm,bin_min_nm,bin_max_nm,radiance_W_m2_sr_nm");
    int rows = 0;
    const double expected = 0.5 * 2 * std::sin(el) / M_PI;
    while (std::getline(in, line)) {
        double c = 0, lo = 0, hi = 0, v = 0;
        ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &c, &lo, &hi, &v), 4) << line;
        EXPECT_NEAR(hi - lo, 70.0, 1e-3);
        EXPECT_NEAR(v, expected, 1e-5 * expected) << line;
        ++rows;
    }
    EXPECT_EQ(rows, 10);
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
