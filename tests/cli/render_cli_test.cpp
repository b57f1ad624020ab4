// End-to-end tests of `vitrail render`, `info`, `generate` and the bad-input contract
// (one line naming the file or field, exit code 2, no output file left behind).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
using vitrail::test::run_vitrail;
using vitrail::test::slurp;
namespace fs = std::filesystem;

namespace {

std::string tmp(const std::string& name) { return test::fresh_scratch("render_cli", name); }

void expect_bad_input(const std::string& args, const std::string& needle, const std::string& output = "") {
    const auto r = run_vitrail(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    if (!output.empty()) {
        EXPECT_FALSE(fs::exists(output)) << output << " left behind";
    }
}

}  // namespace

TEST(Cli, VersionAndHelp) {
    auto r = run_vitrail("--version");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("vitrail 0."), std::string::npos) << r.out;
    for (const char* cmd : {"render", "info", "generate", "sun", "fresnel", "color", "partition"}) {
        r = run_vitrail(std::string(cmd) + " --help");
        EXPECT_EQ(r.exit_code, 0) << cmd;
        EXPECT_NE(r.out.find("--help"), std::string::npos) << cmd;
    }
    r = run_vitrail("render --help");
    for (const char* opt : {"--spp", "--width", "--height", "--threads", "--seed", "--integrator", "--camera-eye",
                            "--camera-look-at", "--camera-up", "--fov", "--quiet", "--stats"})
        EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

TEST(Cli, RendersTheBuiltInNaveToPngAndExr) {
    const std::string png = tmp("nave_small.png"), exr = tmp("nave_small.exr"), stats = tmp("stats.json");
    auto r = run_vitrail("render --width 64 --height 36 --spp 2 --quiet -o " + png + " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << "--quiet: " << r.err;
    const ImageF img = io::read_png(png);
    EXPECT_EQ(img.width, 64);
    EXPECT_EQ(img.height, 36);
    double mean = 0;
    for (float v : img.data) mean += v / img.data.size();
    EXPECT_GT(mean, 0.02) << "the image is black";
    const auto j = nlohmann::json::parse(slurp(stats));
    for (const char* key : {"wall_s", "rays", "mrays_per_s", "peak_rss_mib", "phases_s"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_GT(j["rays"].get<double>(), 64 * 36 * 2);
    EXPECT_GT(j["phases_s"]["trace"].get<double>(), 0);

    r = run_vitrail("render --width 40 --height 20 --spp 2 --quiet -o " + exr);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF e = io::read_exr(exr);
    EXPECT_EQ(e.width, 40);
    EXPECT_EQ(e.height, 20);
    double sum = 0;
    for (float v : e.data) {
        ASSERT_TRUE(std::isfinite(v));
        sum += v;
    }
    EXPECT_GT(sum, 0);
}

TEST(Cli, ProgressBarOnStderr) {
    const auto r = run_vitrail("render --width 32 --height 18 --spp 1 -o " + tmp("p.png"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("100.0%"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Mrays/s"), std::string::npos);
    EXPECT_NE(r.err.find("ETA"), std::string::npos);
}

TEST(Cli, SameSeedSameImageWhateverTheThreadCount) {
    const std::string a = tmp("t1.exr"), b = tmp("t2.exr"), c = tmp("t3.exr");
    const std::string common = "render --width 48 --height 24 --spp 2 --quiet --seed 5 --integrator path ";
    ASSERT_EQ(run_vitrail(common + "--threads 1 -o " + a).exit_code, 0);
    ASSERT_EQ(run_vitrail(common + "--threads 2 -o " + b).exit_code, 0);
    ASSERT_EQ(run_vitrail("render --width 48 --height 24 --spp 2 --quiet --seed 6 -o " + c).exit_code, 0);
    EXPECT_EQ(slurp(a), slurp(b));
    EXPECT_NE(slurp(a), slurp(c));
}

TEST(Cli, GenerateInfoAndRenderTheGeneratedScene) {
    const std::string dir = tmp("gen_nave");
    auto r = run_vitrail("generate nave --bays 2 -o " + dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(dir + "/nave.json"));
    ASSERT_TRUE(fs::exists(dir + "/nave.obj"));
    r = run_vitrail("info --json " + dir + "/nave.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["triangles"].get<int>(), 1000);
    EXPECT_GE(j["lights"].size(), 1u);
    EXPECT_GT(j["memory_bytes"]["total"].get<double>(), 0);
    r = run_vitrail("info " + dir + "/nave.json");
    EXPECT_NE(r.out.find("triangles"), std::string::npos);
    const std::string png = tmp("gen.png");
    r = run_vitrail(dir + "/nave.json" == ""
                        ? ""
                        : "render " + dir + "/nave.json --width 32 --height 18 --spp 1 --quiet -o " + png);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(png));
}

TEST(Cli, RendersABareModelWithDefaults) {
    const std::string png = tmp("bare.png");
    const auto r = run_vitrail("render " + test::test_data("models/cube.obj") +
                               " --width 48 --height 32 --spp 4 --quiet -o " + png);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF img = io::read_png(png);
    double mean = 0;
    for (float v : img.data) mean += v / img.data.size();
    EXPECT_GT(mean, 0.05) << "a bare model must give a sensible (lit) picture";
}

TEST(Cli, CameraOverrides) {
    const std::string a = tmp("cam_a.exr"), b = tmp("cam_b.exr");
    ASSERT_EQ(run_vitrail("render --width 24 --height 16 --spp 1 --quiet -o " + a).exit_code, 0);
    const auto r = run_vitrail(
        "render --width 24 --height 16 --spp 1 --quiet --camera-eye 2,-3,1.6 "
        "--camera-look-at 10,0,8 --camera-up 0,0,1 --fov 40 -o " +
        b);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(slurp(a), slurp(b));
}

TEST(Cli, BadInputIsOneLineAndExitCode2) {
    const std::string out = tmp("never.png");
    const std::string bad_json = test::write_temp("bad.json", "{\n  \"camera\": {\n    \"eye\": [0, 0, 1],,\n  }\n}\n");
    expect_bad_input("render " + bad_json + " -o " + out, "bad.json:3:", out);
    const std::string unknown =
        test::write_temp("unknown.json", R"({"camera": {"eye": [0,0,1], "look_at": [1,0,1]}, "meshs": []})");
    expect_bad_input("render " + unknown + " -o " + out, "did you mean 'meshes'", out);
    expect_bad_input("render missing_scene.json -o " + out, "missing_scene.json", out);
    expect_bad_input("render --width 0 -o " + out, "--width", out);
    expect_bad_input("render --width 100000 -o " + out, "--width", out);
    expect_bad_input("render --spp 0 -o " + out, "--spp", out);
    expect_bad_input("render --camera-eye 1,2 -o " + out, "--camera-eye", out);
    expect_bad_input("render --integrator magic -o " + out, "unknown integrator 'magic'", out);
    expect_bad_input("render -o " + tmp("no_such_dir") + "/x.png", "does not exist");
    expect_bad_input("render -o " + tmp("x.jpg"), "unsupported image type");
    expect_bad_input("render --frobnicate", "frobnicate");
    const std::string neg_csv = test::write_temp("neg.csv", "wavelength_nm,value\n400,0.5\n500,-0.1\n");
    const std::string neg_scene = test::write_temp(
        "neg_scene.json", nlohmann::json{{"camera", {{"eye", {0, 0, 1}}, {"look_at", {1, 0, 1}}}},
                                         {"materials", {{"m", {{"type", "diffuse"}, {"reflectance", neg_csv}}}}},
                                         {"meshes", {{{"file", test::test_data("models/tri.ply")}, {"material", "m"}}}}}
                              .dump());
    expect_bad_input("render " + neg_scene + " -o " + out, "neg.csv:3: negative", out);
    const std::string empty_mesh = test::write_temp("empty_mesh.obj", "v 0 0 0\nv 1 0 0\n");
    expect_bad_input("render " + empty_mesh + " -o " + out, "contains no faces", out);
}

TEST(Cli, SunTimeAndImageSequence) {
    const std::string dir = tmp("seq");
    fs::create_directories(dir);
    auto r = run_vitrail("render --width 24 --height 14 --spp 1 --quiet -o " + dir +
                         "/f.png --time-range 1250-06-21T08:00:00+00:09 1250-06-21T12:00:00+00:09 2h");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"/f_0000.png", "/f_0001.png", "/f_0002.png"}) EXPECT_TRUE(fs::exists(dir + f)) << f;
    EXPECT_FALSE(fs::exists(dir + "/f_0003.png"));
    // Noon and night differ; at night (sun below the horizon) the nave is dark but valid.
    const std::string noon = tmp("noon.exr"), night = tmp("night.exr");
    ASSERT_EQ(run_vitrail("render --width 24 --height 14 --spp 2 --quiet --time 1250-06-21T12:00:00+00:09 -o " + noon)
                  .exit_code,
              0);
    ASSERT_EQ(run_vitrail("render --width 24 --height 14 --spp 2 --quiet --time 1250-06-21T23:30:00+00:09 -o " + night)
                  .exit_code,
              0);
    double sum_noon = 0, sum_night = 0;
    for (float v : io::read_exr(noon).data) sum_noon += v;
    for (float v : io::read_exr(night).data) sum_night += v;
    EXPECT_GT(sum_noon, 100 * std::max(sum_night, 1e-9));
    expect_bad_input("render --time 1250-06-21T12:00:00 -o " + tmp("x.png"), "--time");
    const std::string fixed_sun = test::write_temp(
        "fixed_sun.json", nlohmann::json{{"camera", {{"eye", {0, -5, 1}}, {"look_at", {1, 1, 0}}}},
                                         {"meshes", {{{"file", test::test_data("models/tri.ply")}}}},
                                         {"lights", {{{"type", "sun"}, {"direction", {0, 0, 1}}, {"irradiance", 1.0}}}}}
                              .dump());
    expect_bad_input("render " + fixed_sun + " -q --time 2020-01-01T12:00:00Z -o " + tmp("x.png"), "no \"sun\" entry");
    ASSERT_EQ(run_vitrail("render " + test::test_data("models/tri.ply") +
                          " -q --width 16 --height 8 --spp 1 --time 2020-01-01T12:00:00Z -o " + tmp("bare_t.png"))
                  .exit_code,
              0)
        << "a bare model has a default sun entry";
    expect_bad_input("render --time-range 1250-06-21T12:00:00+00:09 1250-06-21T13:00:00+00:09 soon -o " + tmp("x.png"),
                     "STEP");
}

TEST(Cli, ColourSpaceByNameOrProfileFile) {
    // The linear EXR in another space is that space's matrix times sRGB's inverse times the
    // sRGB EXR (no white balance: both D65); a profile file holding sRGB's matrix gives sRGB's.
    const std::string base = "render --width 12 --height 8 --spp 2 --quiet -o ";
    const std::string srgb = tmp("cs_srgb.exr"), adobe = tmp("cs_adobe.exr"), file = tmp("cs_file.exr");
    ASSERT_EQ(run_vitrail(base + srgb).exit_code, 0);
    ASSERT_EQ(run_vitrail(base + adobe + " --colorspace adobe-rgb").exit_code, 0);
    const std::string profile = tmp("srgb_profile.txt");
    {
        std::ofstream f(profile);
        f << "# sRGB, XYZ -> RGB\n";
        const auto& m = color::RgbColorSpace::srgb().xyz_to_rgb();
        for (int i = 0; i < 3; ++i) f << fmt::format("{:.12g} {:.12g} {:.12g}\n", m[i][0], m[i][1], m[i][2]);
    }
    const auto r = run_vitrail(base + file + " --colorspace " + profile);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Channels come back in the file's (alphabetical) order: B, G, R.
    std::vector<std::string> names;
    const ImageF a = io::read_exr(srgb, &names), b = io::read_exr(adobe), c = io::read_exr(file);
    ASSERT_EQ(names, (std::vector<std::string>{"B", "G", "R"}));
    ASSERT_EQ(a.data.size(), b.data.size());
    ASSERT_EQ(a.data.size(), c.data.size());
    const color::Mat3d to_adobe =
        color::RgbColorSpace::adobe_rgb().xyz_to_rgb() * color::RgbColorSpace::srgb().rgb_to_xyz();
    double max_rel = 0, max_rel_file = 0, max_v = 0;
    for (size_t i = 0; i < a.data.size(); i += 3) {
        const color::Vec3d v{a.data[i + 2], a.data[i + 1], a.data[i]};  // R, G, B
        const color::Vec3d w = to_adobe * v;
        for (int k = 0; k < 3; ++k) {
            max_v = std::max(max_v, std::fabs(w[k]));
            max_rel = std::max(max_rel, std::fabs(b.data[i + 2 - k] - w[k]));
            max_rel_file = std::max(max_rel_file, double(std::fabs(c.data[i + k] - a.data[i + k])));
        }
    }
    ASSERT_GT(max_v, 0.0);
    EXPECT_LT(max_rel / max_v, 1e-5);
    EXPECT_LT(max_rel_file / max_v, 1e-5);
    // Each file says which space it is in (its `chromaticities`): sRGB's, Adobe RGB's green.
    const auto tag_a = io::read_exr_color_tags(srgb), tag_b = io::read_exr_color_tags(adobe);
    ASSERT_TRUE(tag_a.chromaticities && tag_b.chromaticities);
    EXPECT_NEAR((*tag_a.chromaticities)[1].x, 0.30, 1e-6);
    EXPECT_NEAR((*tag_b.chromaticities)[1].x, 0.21, 1e-6);
    EXPECT_NEAR((*tag_b.chromaticities)[3].y, 0.3290, 1e-4);
}

TEST(Cli, ColourOutputs) {
    const std::string png = tmp("c.png"), lum = tmp("lum.exr"), fc = tmp("fc.png"), spec = tmp("spec.exr");
    auto r = run_vitrail(
        "render --width 32 --height 18 --spp 2 --quiet --white-balance auto --tonemap reinhard "
        "--colorspace display-p3 --observer 10 -o " +
        png + " --luminance-map " + lum + " --falsecolor " + fc);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(png));
    EXPECT_TRUE(fs::exists(fc));
    // The Display P3 picture is tagged with P3's primaries, not as sRGB; the false-colour scale,
    // an sRGB chart whatever --colorspace says, keeps the sRGB chunk.
    const io::ColorTags p3 = io::read_png_color_tags(png), chart = io::read_png_color_tags(fc);
    EXPECT_FALSE(p3.srgb);
    ASSERT_TRUE(p3.chromaticities.has_value());
    EXPECT_NEAR((*p3.chromaticities)[0].x, 0.680, 1e-5);
    EXPECT_TRUE(chart.srgb);
    std::vector<std::string> names;
    const ImageF y = io::read_exr(lum, &names);
    ASSERT_EQ(names, std::vector<std::string>{"Y"});
    double max_y = 0;
    for (float v : y.data) max_y = std::max<double>(max_y, v);
    EXPECT_GT(max_y, 100.0) << "sunlit stone is hundreds to thousands of cd/m^2";
    EXPECT_LT(max_y, 1e8);
    r = run_vitrail("render --width 16 --height 8 --spp 2 --quiet --spectral --bins 8 -o " + spec);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> all;
    io::read_exr(spec, &all);
    int spectral_channels = 0;
    for (const auto& n : all) spectral_channels += n.rfind("S0.", 0) == 0;
    EXPECT_EQ(spectral_channels, 8);
    // The scene's exposure_ev is used unless --exposure is given.
    const std::string dir = tmp("exp_nave");
    ASSERT_EQ(run_vitrail("generate nave --bays 2 -o " + dir).exit_code, 0);
    auto j = nlohmann::json::parse(slurp(dir + "/nave.json"));
    j["render"]["exposure_ev"] = 16;
    std::ofstream(dir + "/dark.json") << j.dump();
    const std::string auto_png = tmp("exp_auto.png"), dark_png = tmp("exp_dark.png"), over_png = tmp("exp_over.png");
    const std::string small = " --width 24 --height 14 --spp 2 --quiet ";
    ASSERT_EQ(run_vitrail("render " + dir + "/nave.json" + small + "-o " + auto_png).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/dark.json" + small + "-o " + dark_png).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/dark.json" + small + "--exposure auto -o " + over_png).exit_code, 0);
    auto mean_of = [](const std::string& p) {
        double m = 0;
        const ImageF im = io::read_png(p);
        for (float v : im.data) m += v / im.data.size();
        return m;
    };
    EXPECT_LT(mean_of(dark_png), 0.5 * mean_of(auto_png));
    EXPECT_EQ(slurp(over_png), slurp(auto_png));
    expect_bad_input("render --tonemap sepia -o " + tmp("x.png"), "--tonemap");
    expect_bad_input("render --colorspace cmyk -o " + tmp("x.png"), "--colorspace");
    // A profile file (nine numbers, XYZ -> linear RGB): a malformed one is one line naming it.
    const std::string bad_profile = tmp("bad_profile.txt");
    std::ofstream(bad_profile) << "1 0 0\n0 1 0\n";
    expect_bad_input("render --colorspace " + bad_profile + " -o " + tmp("x.png"), "bad_profile.txt");
    expect_bad_input("render --white-balance purple -o " + tmp("x.png"), "--white-balance");
    expect_bad_input("render --white-balance 1,0,1 -o " + tmp("x.png"), "a white X,Y,Z needs Y > 0");
    expect_bad_input("render --spectral -o " + tmp("x.png"), "--spectral");
    expect_bad_input("render --observer 5 -o " + tmp("x.png"), "--observer");
}

TEST(Cli, DenoiseFiltersThePictureNotTheMeasuredValues) {
    // --denoise (render/denoise.h): on by default for a PNG, off for an EXR; the luminance map
    // is never filtered; a bad value or a spectral image is one line, exit 2.
    const std::string small = "render --width 32 --height 18 --spp 4 --quiet --exposure 10 ";
    std::map<std::string, std::string> f;
    for (const char* n : {"dn_default.png", "dn_off.png", "dn_on.png", "dn_lum_on.exr", "dn_lum_off.exr",
                          "dn_default.exr", "dn_off.exr", "dn_on.exr", "x.png", "x.exr"})
        f[n] = tmp(n);  // tmp() empties the path: each once
    ASSERT_EQ(run_vitrail(small + "-o " + f["dn_default.png"] + " --luminance-map " + f["dn_lum_on.exr"]).exit_code, 0);
    ASSERT_EQ(run_vitrail(small + "--denoise off -o " + f["dn_off.png"] + " --luminance-map " + f["dn_lum_off.exr"])
                  .exit_code,
              0);
    ASSERT_EQ(run_vitrail(small + "--denoise on -o " + f["dn_on.png"]).exit_code, 0);
    EXPECT_NE(slurp(f["dn_default.png"]), slurp(f["dn_off.png"]));
    EXPECT_EQ(slurp(f["dn_default.png"]), slurp(f["dn_on.png"]));
    EXPECT_EQ(slurp(f["dn_lum_on.exr"]), slurp(f["dn_lum_off.exr"]));
    ASSERT_EQ(run_vitrail(small + "-o " + f["dn_default.exr"]).exit_code, 0);
    ASSERT_EQ(run_vitrail(small + "--denoise off -o " + f["dn_off.exr"]).exit_code, 0);
    ASSERT_EQ(run_vitrail(small + "--denoise on -o " + f["dn_on.exr"]).exit_code, 0);
    EXPECT_FALSE(slurp(f["dn_off.exr"]).empty());
    EXPECT_EQ(slurp(f["dn_default.exr"]), slurp(f["dn_off.exr"]));
    EXPECT_NE(slurp(f["dn_on.exr"]), slurp(f["dn_off.exr"]));
    expect_bad_input(small + "--denoise maybe -o " + f["x.png"], "--denoise");
    expect_bad_input(small + "--denoise on --spectral -o " + f["x.exr"], "--denoise");
}

TEST(Cli, PixelSamplingOptionOverridesTheCameras) {
    // --pixel-sampling corner is the camera's "pixel_sampling": "corner" (Virtuelium's one ray
    // through each pixel's corner), and jitter undoes it; another value is one line, exit 2.
    const std::string dir = tmp("corner_nave");
    ASSERT_EQ(run_vitrail("generate nave --bays 2 -o " + dir).exit_code, 0);
    auto j = nlohmann::json::parse(slurp(dir + "/nave.json"));
    j["camera"]["pixel_sampling"] = "corner";
    std::ofstream(dir + "/corner.json") << j.dump();
    const std::string small = " --width 24 --height 14 --spp 2 --quiet --exposure 10 -o ";
    const std::string a = tmp("ps_a.exr"), b = tmp("ps_b.exr"), c = tmp("ps_c.exr"), d = tmp("ps_d.exr");
    ASSERT_EQ(run_vitrail("render " + dir + "/corner.json" + small + a).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/nave.json --pixel-sampling corner" + small + b).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/corner.json --pixel-sampling jitter" + small + c).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/nave.json" + small + d).exit_code, 0);
    EXPECT_EQ(slurp(a), slurp(b));
    EXPECT_EQ(slurp(c), slurp(d));
    EXPECT_NE(slurp(a), slurp(d));
    expect_bad_input("render --pixel-sampling centre -o " + tmp("x.png"), "--pixel-sampling");
}

TEST(Cli, TheScenesDevelopmentKeysAreTheOptionsDefaults) {
    // "render": {"tonemap", "colorspace", "adaptation", "white_balance"} (docs/scene-format.md)
    // develop the image as the options of those names do, and each option overrides its key.
    const std::string dir = tmp("develop_nave");
    ASSERT_EQ(run_vitrail("generate nave --bays 2 -o " + dir).exit_code, 0);
    auto j = nlohmann::json::parse(slurp(dir + "/nave.json"));
    j["render"]["tonemap"] = "reinhard";
    j["render"]["colorspace"] = "adobe_profile.txt";  // beside the scene, not in the working folder
    j["render"]["adaptation"] = "cat02";
    j["render"]["white_balance"] = "F2";
    std::ofstream(dir + "/keys.json") << j.dump();
    const std::string profile = dir + "/adobe_profile.txt";
    std::ofstream(profile) << " 2.0413690 -0.5649464 -0.3446944\n-0.9692660  1.8760108  0.0415560\n"
                              " 0.0134474 -0.1183897  1.0154096\n";
    const std::string small = " --width 24 --height 14 --spp 2 --quiet --exposure 10 ";
    const std::string by_keys = tmp("dev_keys.png"), by_options = tmp("dev_options.png"), plain = tmp("dev_plain.png"),
                      overridden = tmp("dev_over.png");
    ASSERT_EQ(run_vitrail("render " + dir + "/keys.json" + small + "-o " + by_keys).exit_code, 0);
    const std::string options = "--tonemap reinhard --colorspace " + profile + " --adaptation cat02 --white-balance F2 ";
    ASSERT_EQ(run_vitrail("render " + dir + "/nave.json" + small + options + "-o " + by_options).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/nave.json" + small + "-o " + plain).exit_code, 0);
    ASSERT_EQ(run_vitrail("render " + dir + "/keys.json" + small +
                          "--tonemap aces --colorspace srgb --adaptation bradford --white-balance none -o " + overridden)
                  .exit_code,
              0);
    EXPECT_EQ(slurp(by_keys), slurp(by_options));
    EXPECT_NE(slurp(by_keys), slurp(plain));
    EXPECT_EQ(slurp(overridden), slurp(plain));
    // A bad value is one line naming the scene's key.
    for (const auto& [key, value, needle] : std::vector<std::tuple<std::string, std::string, std::string>>{
             {"tonemap", "sepia", "tonemap"},
             {"colorspace", "cmyk", "colorspace"},
             {"adaptation", "lms", "adaptation"},
             {"white_balance", "F13", "white_balance"}}) {
        auto b = nlohmann::json::parse(slurp(dir + "/nave.json"));
        b["render"][key] = value;
        const std::string bad = dir + "/bad_" + key + ".json";
        std::ofstream(bad) << b.dump();
        expect_bad_input("render " + bad + small + "-o " + tmp("x.png"), needle);
    }
}
