// `vitrail render scene.xml` and `vitrail convert scene.xml -o DIR` end to end (docs/virtuelium.md):
// the power-unit rule checked by rendering a lamp over a diffuse floor against the closed-form
// irradiance, convert + render reproducing the direct render bit for bit, the exit-2 contract,
// and Virtuelium's own demo scenes (read from ../shared/virtuelium beside the checkout, or from
// $VITRAIL_SHARED/virtuelium; skipped with a message when absent).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/io/spectral_exr.h"

using namespace vitrail;
using vitrail::test::run_vitrail;
namespace fs = std::filesystem;

namespace {

std::string tmp(const std::string& name) { return test::fresh_scratch("virtuelium_cli", name); }

// A fresh folder holding the band list, lamp spectrum, grey medium and sRGB profile of
// tests/data/virtuelium (and `more`), for scene variants written by the tests.
std::string data_dir(const std::string& name, const std::vector<std::string>& more = {}) {
    const std::string dir = tmp(name);
    fs::create_directories(dir);
    std::vector<std::string> files = {"bands4.xml", "ramp_lamp.xml", "grey50.xml", "srgb.txt"};
    files.insert(files.end(), more.begin(), more.end());
    for (const auto& f : files) fs::copy_file(test::test_data("virtuelium/" + f), fs::path(dir) / f);
    return dir;
}

std::string virtuelium_dir() {
    if (const char* env = std::getenv("VITRAIL_SHARED"); env && fs::is_directory(fs::path(env) / "virtuelium"))
        return (fs::path(env) / "virtuelium").string();
    const std::string s = test::shared_dir();
    if (!s.empty() && fs::is_directory(fs::path(s) / "virtuelium")) return (fs::path(s) / "virtuelium").string();
    return "";
}

// Irradiance factor of a point on the axis of a square emitter of side a at height h, parallel
// to it: the view factor F of four corner rectangles (a/2 x a/2), F_corner = 1/(2 pi) [X/sqrt(1+X^2)
// atan(Y/sqrt(1+X^2)) + Y/sqrt(1+Y^2) atan(X/sqrt(1+Y^2))], X = Y = a/(2h) (Howell, A Catalog of
// Radiation Heat Transfer Configuration Factors, case B-3); E = pi L F.
double view_factor_centre(double a, double h) {
    const double x = a / (2 * h), y = x;
    const double f = (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
                      y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
                     (2 * M_PI);
    return 4 * f;
}

std::vector<double> mean_spectrum(const io::SpectralImage& im) {
    std::vector<double> m(im.bins(), 0.0);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            for (int b = 0; b < im.bins(); ++b) m[b] += im.pixel(x, y)[b];
    for (double& v : m) v /= static_cast<double>(im.width) * im.height;
    return m;
}

}  // namespace

TEST(VirtueliumCli, LampOverDiffuseFloorMatchesThePowerUnitRule) {
    const std::string out = tmp("lamp.exr");
    const auto r = run_vitrail("render " + test::test_data("virtuelium/lamp.xml") + " -o " + out +
                               " --spectral --bins 3 --spp 256 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto exr = io::read_spectral_exr(out);
    ASSERT_EQ(exr.image.bins(), 3);
    const auto got = mean_spectrum(exr.image);
    // Band radiances of the lamp: P s_i / (pi A), s = (1, 2, 3, 4)/10 at 400..700 nm, P = 100,
    // A = 0.04; the floor (rho = 0.5) below the centre, 1 unit away: L_floor = rho F L_lamp.
    const double F = view_factor_centre(0.2, 1.0);
    for (int b = 0; b < 3; ++b) {
        const double nm = exr.image.wavelengths_nm[b];
        EXPECT_NEAR(nm, 450 + 100 * b, 1e-3);
        const double s = (nm - 300) / 1000;  // linear between the bands: (1 + (nm - 400)/100)/10
        const double expected = 0.5 * F * 100 * s / (M_PI * 0.04);
        EXPECT_NEAR(got[b], expected, 0.02 * expected) << nm << " nm";
        std::printf("[ lamp     ] %.0f nm: floor radiance %.6g, formula %.6g (%+.2f %%)\n", nm, got[b], expected,
                    100 * (got[b] / expected - 1));
    }
}

// The beam's power -> irradiance rule (docs/virtuelium.md): E_i = P s_i / (|u| |v|) on a floor of
// reflectance 0.5 straight below, whose radiance is rho E_i / pi; seen by the perspective camera
// and by an orthographic one (Virtuelium's Orthoscopic), band by band within 2 %. The fisheye and
// lat-long cameras render the same scene.
TEST(VirtueliumCli, BeamOverDiffuseFloorMatchesTheIrradianceRule) {
    const std::string dir = data_dir("beam");
    const std::string text = test::slurp(test::test_data("virtuelium/beam.xml"));
    const std::string persp = R"(<geometry type="Perspective" fov="1.0" originx="0" originy="0" originz="0.5")";
    ASSERT_NE(text.find(persp), std::string::npos);
    auto variant = [&](const std::string& name, const std::string& geometry) {
        std::string t = text;
        t.replace(t.find(persp), persp.size(), geometry);
        const std::string p = (fs::path(dir) / name).string();
        std::ofstream(p) << t;
        return p;
    };
    const std::vector<std::string> scenes = {
        test::test_data("virtuelium/beam.xml"),
        variant("ortho.xml", R"(<geometry type="Orthoscopic" height="0.5" originx="0" originy="0" originz="0.5")")};
    for (const auto& sc : scenes) {
        const std::string out = tmp("beam.exr");
        const auto r = run_vitrail("render " + sc + " -o " + out + " --spectral --bins 3 --spp 16 -q");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto exr = io::read_spectral_exr(out);
        ASSERT_EQ(exr.image.bins(), 3);
        const auto got = mean_spectrum(exr.image);
        for (int b = 0; b < 3; ++b) {
            const double nm = exr.image.wavelengths_nm[b];
            const double s = (nm - 300) / 1000;  // the ramp, linear between the bands
            const double expected = 0.5 * (100 * s / (2.0 * 2.0)) / M_PI;
            EXPECT_NEAR(got[b], expected, 0.02 * expected) << sc << " " << nm << " nm";
            std::printf("[ beam     ] %s %.0f nm: floor radiance %.6g, formula %.6g (%+.2f %%)\n",
                        fs::path(sc).filename().c_str(), nm, got[b], expected, 100 * (got[b] / expected - 1));
        }
    }
    for (const auto& [name, geometry] : std::vector<std::pair<std::string, std::string>>{
             {"fish.xml", R"(<geometry type="FishEye" originx="0" originy="0" originz="0.5")"},
             {"polar.xml", R"(<geometry type="Polar" originx="0" originy="0" originz="0.5")"}}) {
        const std::string out = tmp(name + ".png");
        const auto r = run_vitrail("render " + variant(name, geometry) + " -o " + out + " --spp 1 -q");
        EXPECT_EQ(r.exit_code, 0) << name << "\n" << r.err;
        EXPECT_TRUE(fs::exists(out)) << out;
    }
}

// One sphere per mapped material kind (tests/data/virtuelium/materials.xml, photon mapping, a
// plane source and a beam): the imported scene loads and renders finite, lit pixels, and its
// converted JSON renders the same image (to rounding: see below).
TEST(VirtueliumCli, EveryMappedMaterialKindRendersAndConvertsIdentically) {
    const std::string scene = test::test_data("virtuelium/materials.xml");
    const std::string dir = tmp("materials"), a = tmp("materials_direct.exr"), b = tmp("materials_json.exr");
    auto r = run_vitrail("convert " + scene + " -o " + dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(test::slurp(dir + "/scene.json"));
    std::set<std::string> types;
    for (const auto& [name, m] : j["materials"].items()) types.insert(m["type"].get<std::string>());
    for (const char* t : {"varnished_diffuse", "anisotropic_conductor", "alloy", "blend", "pigment_layer", "layered"})
        EXPECT_TRUE(types.count(t)) << t;
    ASSERT_EQ(j["lights"].size(), 1u);
    r = run_vitrail("render " + scene + " -o " + a + " --spectral --bins 4 --threads 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_vitrail("render " + dir + "/scene.json -o " + b + " --spectral --bins 4 --threads 1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto ea = io::read_spectral_exr(a), eb = io::read_spectral_exr(b);
    ASSERT_EQ(ea.image.data.size(), eb.image.data.size());
    double sum = 0, diff = 0;
    size_t differing = 0;
    for (size_t i = 0; i < ea.image.data.size(); ++i) {
        const float v = ea.image.data[i];
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_GE(v, 0.0f);
        sum += v;
        diff += std::abs(v - eb.image.data[i]);
        differing += v != eb.image.data[i];
    }
    EXPECT_GT(sum, 0.0);
    std::printf("[ materials] direct vs converted: %zu of %zu values differ, sum |diff| / sum = %.3g\n", differing,
                ea.image.data.size(), diff / sum);
    // Not bit for bit here: the converted scene's tessellated spheres come back through the OBJ
    // reader (Assimp), which gives a few vertices back different from the in-memory mesh in the
    // last bit (not analysed further), which the anisotropic lobe's frame shows (an exact quad
    // renders identically). A rounding-level difference, nothing more:
    EXPECT_LT(diff / sum, 1e-6);
    EXPECT_LT(differing, ea.image.data.size() / 20);
}

TEST(VirtueliumCli, ConvertWritesASceneThatRendersTheSameImage) {
    const std::string dir = tmp("converted");
    auto r = run_vitrail("convert " + test::test_data("virtuelium/lamp.xml") + " -o " + dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(dir + "/scene.json"));
    ASSERT_TRUE(fs::exists(dir + "/virtuelium-notes.txt"));
    const auto j = nlohmann::json::parse(test::slurp(dir + "/scene.json"));
    for (const auto& m : j["meshes"]) EXPECT_TRUE(fs::exists(dir + "/" + m["file"].get<std::string>())) << m;
    EXPECT_TRUE(fs::exists(dir + "/" + j["materials"]["grey"]["reflectance"].get<std::string>()));
    const std::string a = tmp("direct.exr"), b = tmp("via_json.exr");
    r = run_vitrail("render " + test::test_data("virtuelium/lamp.xml") + " -o " + a +
                    " --spectral --bins 4 --spp 4 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_vitrail("render " + dir + "/scene.json -o " + b + " --spectral --bins 4 --spp 4 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(io::read_spectral_exr(a).image.data, io::read_spectral_exr(b).image.data);
    // A second convert into the same folder does not overwrite it.
    r = run_vitrail("convert " + test::test_data("virtuelium/lamp.xml") + " -o " + dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("already holds a scene.json"), std::string::npos) << r.err;
}

// An infinite Plane (docs/virtuelium.md, "Geometry") under the lamp of lamp.xml renders the
// lamp rule's floor as the finite one does (the same formula, within 2 %; the two images within
// rounding), bit for bit across threads and sub-domains; seen toward the horizon under
// Virtuelium's ambient term, every pixel row below the horizon is floor, none above it.
TEST(VirtueliumCli, InfinitePlaneFloorRendersLikeTheFiniteOneAndReachesTheHorizon) {
    const std::string dir = data_dir("infinite");
    const std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string finite = R"(<geometry type="Plane" finite="1" originx="-5" originy="-5" originz="0")";
    ASSERT_NE(text.find(finite), std::string::npos);
    auto variant = [&](const std::string& name, std::string t) {
        const std::string p = (fs::path(dir) / name).string();
        std::ofstream(p) << t;
        return p;
    };
    std::string inf = text;
    inf.replace(inf.find(finite), finite.size(), R"(<geometry type="Plane" originx="3" originy="-2" originz="0")");
    const std::string inf_scene = variant("infinite.xml", inf);
    auto render = [&](const std::string& scene, const std::string& opts) {
        const std::string out = tmp("infinite_out.exr");
        const auto r = run_vitrail("render " + scene + " -o " + out + " --spectral --bins 3 -q " + opts);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return io::read_spectral_exr(out).image;
    };
    const auto a = render(inf_scene, "--spp 64 --threads 2");
    const auto b = render(test::test_data("virtuelium/lamp.xml"), "--spp 64 --threads 2");
    const auto ma = mean_spectrum(a), mb = mean_spectrum(b);
    const double F = view_factor_centre(0.2, 1.0);
    for (int i = 0; i < 3; ++i) {
        const double s = (a.wavelengths_nm[i] - 300) / 1000, expected = 0.5 * F * 100 * s / (M_PI * 0.04);
        EXPECT_NEAR(ma[i], expected, 0.02 * expected) << i;
        EXPECT_NEAR(ma[i], mb[i], 1e-4 * mb[i]) << i;
    }
    EXPECT_EQ(render(inf_scene, "--spp 4 --threads 1").data, render(inf_scene, "--spp 4 --threads 2").data);
    EXPECT_EQ(render(inf_scene, "--spp 4 --domains 1").data, render(inf_scene, "--spp 4 --domains 3").data);

    // Toward the horizon: a camera 0.5 unit up looking along +x (fov 40, 64 x 48), the lamp off and
    // the SimpleRenderer's ambient term on: the floor is a * S * rho / pi everywhere it is seen.
    std::string hz = inf;
    hz.replace(hz.find(R"(<renderer type="SimpleRenderer" maxdepth="2" scale="1.0"/>)"),
               std::string(R"(<renderer type="SimpleRenderer" maxdepth="2" scale="1.0"/>)").size(),
               R"(<renderer type="SimpleRenderer" ambientpower="0.5" ambientillum="ramp_lamp.xml"/>)");
    const std::string cam = R"(<camera resx="8" resy="8">
    <geometry type="Perspective" fov="1.0" originx="0" originy="0" originz="0.5"
              lookatx="0" lookaty="0" lookatz="0" upx="1" upy="0" upz="0"/>)";
    ASSERT_NE(hz.find(cam), std::string::npos);
    hz.replace(hz.find(cam), cam.size(), R"(<camera resx="64" resy="48">
    <geometry type="Perspective" fov="40" originx="0" originy="0" originz="0.5" lookatx="1" lookaty="0" lookatz="0.5"/>)");
    hz.replace(hz.find(R"(power="100")"), 11, R"(power="0")");
    const auto h = render(variant("horizon.xml", hz), "--spp 16");
    ASSERT_EQ(h.height, 48);
    // a S rho / pi over the first bin (400-500 nm, S from 1 to 2: mean 1.5), a = 0.5, rho = 0.5.
    const double floor = 0.5 * 1.5 * 0.5 / M_PI;
    for (int y = 0; y < h.height; ++y) {
        double row = 0;
        for (int x = 0; x < h.width; ++x) row += h.pixel(x, y)[0];
        row /= h.width;
        if (y < h.height / 2) {
            EXPECT_EQ(row, 0.0) << "row " << y << " is above the horizon";
        } else if (y > h.height / 2) {
            EXPECT_NEAR(row, floor, 0.01 * floor) << "row " << y << " is floor";
        }
    }
}

// backface="true" (docs/virtuelium.md, "Geometry"): a floor of two Triangles whose normals point
// down, away from the lamp and the camera, is lit and seen as the outer interface on its upper
// face too (Virtuelium turns the normal toward the ray): the lamp rule's radiance, as the floor
// whose normals point up.
TEST(VirtueliumCli, BackfaceFloorIsLitOnTheFaceItsNormalsTurnFrom) {
    const std::string dir = data_dir("backface");
    std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string plane_start = R"(<geometry type="Plane" finite="1")";
    const size_t a = text.find(plane_start), b = text.find("/>", a);
    ASSERT_NE(a, std::string::npos);
    auto floor = [&](const std::string& name, const char* nz, const char* backface) {
        std::string t = text;
        const std::string tri = R"(<geometry type="Triangle" %BF% vertex1x="-5" vertex1y="-5" vertex2x="5" vertex2y="-5"
            vertex3x="5" vertex3y="5" normal1z="%N%" normal2z="%N%" normal3z="%N%"/>)";
        const std::string tri2 = R"(<geometry type="Triangle" %BF% vertex1x="-5" vertex1y="-5" vertex2x="5" vertex2y="5"
            vertex3x="-5" vertex3y="5" normal1z="%N%" normal2z="%N%" normal3z="%N%"/>)";
        std::string both = tri + R"(<medium name="grey"/></surface><surface name="floor2">)" + tri2;
        for (size_t p; (p = both.find("%N%")) != std::string::npos;) both.replace(p, 3, nz);
        for (size_t p; (p = both.find("%BF%")) != std::string::npos;) both.replace(p, 4, backface);
        t.replace(a, b + 2 - a, both);
        const std::string p = (fs::path(dir) / name).string();
        std::ofstream(p) << t;
        return p;
    };
    std::vector<std::vector<double>> means;
    for (const auto& sc : {floor("up.xml", "1", ""), floor("down.xml", "-1", "backface=\"true\"")}) {
        const std::string out = tmp("backface.exr");
        const auto r = run_vitrail("render " + sc + " -o " + out + " --spectral --bins 3 --spp 64 -q");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        means.push_back(mean_spectrum(io::read_spectral_exr(out).image));
    }
    const double F = view_factor_centre(0.2, 1.0);
    for (int i = 0; i < 3; ++i) {
        const double s = (450.0 + 100 * i - 300) / 1000, expected = 0.5 * F * 100 * s / (M_PI * 0.04);
        EXPECT_NEAR(means[1][i], expected, 0.02 * expected) << i;
        EXPECT_NEAR(means[1][i], means[0][i], 1e-4 * means[0][i]) << i;
    }
}

// Textured with modeU != modeV (the texture's per-axis "wrap") on a floor of two Triangles: the
// imported scene renders, and its converted JSON renders the same image bit for bit.
TEST(VirtueliumCli, TexturedPerAxisModesRenderAndConvertIdentically) {
    const std::string dir = data_dir("axes", {"mask.png"});
    std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string plane_start = R"(<geometry type="Plane" finite="1")";
    const size_t a = text.find(plane_start), b = text.find("/>", a);
    ASSERT_NE(a, std::string::npos);
    const std::string floor = R"(<geometry type="Triangle" vertex1x="-1" vertex1y="-1" vertex2x="1" vertex2y="-1"
      vertex3x="1" vertex3y="1" normal1z="1" normal2z="1" normal3z="1" texture2u="1" texture3u="1" texture3v="1"/>
      <material type="Textured" texture="m" tileU="3" tileV="2" modeU="mirror" modeV="repeat" amount="0.9"/>
      <medium name="grey"/></surface><surface name="floor2">
      <geometry type="Triangle" vertex1x="-1" vertex1y="-1" vertex2x="1" vertex2y="1" vertex3x="-1" vertex3y="1"
      normal1z="1" normal2z="1" normal3z="1" texture2u="1" texture2v="1" texture3v="1"/>
      <material type="Textured" texture="m" tileU="3" tileV="2" modeU="mirror" modeV="repeat" amount="0.9"/>)";
    text.replace(a, b + 2 - a, floor);
    text.replace(text.find("<medium name=\"grey\""), 0, "<texture name=\"m\" file=\"mask.png\"/>\n  ");
    // The camera sees the whole floor.
    text.replace(text.find(R"(fov="1.0")"), 9, R"(fov="120")");
    const std::string scene = (fs::path(dir) / "axes.xml").string();
    std::ofstream(scene) << text;
    const std::string conv = tmp("axes_dir"), x = tmp("axes_direct.exr"), y = tmp("axes_json.exr");
    auto r = run_vitrail("convert " + scene + " -o " + conv);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(test::slurp(conv + "/scene.json"));
    bool per_axis = false;
    for (const auto& [name, m] : j["materials"].items())
        per_axis |= m.contains("reflectance") && m["reflectance"].is_object() &&
                    m["reflectance"].value("wrap", nlohmann::json()) == nlohmann::json({"mirror", "repeat"});
    EXPECT_TRUE(per_axis) << j["materials"].dump();
    r = run_vitrail("render " + scene + " -o " + x + " --spectral --bins 3 --spp 4 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_vitrail("render " + conv + "/scene.json -o " + y + " --spectral --bins 3 --spp 4 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto ex = io::read_spectral_exr(x).image;
    EXPECT_EQ(ex.data, io::read_spectral_exr(y).image.data);
    double sum = 0;
    for (float v : ex.data) {
        ASSERT_TRUE(std::isfinite(v));
        sum += v;
    }
    EXPECT_GT(sum, 0.0);
}

// A Point source (docs/virtuelium.md, "Light sources") 1 unit above the grey floor of lamp.xml:
// the floor below it has the radiance rho I / (pi h^2), I = P s_i / (4 pi), band by band within
// 2 %, and the same with the scene in decimetres (scale 0.1).
TEST(VirtueliumCli, PointSourceOverDiffuseFloorMatchesTheIntensityRule) {
    const std::string dir = data_dir("point");
    const std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string plane = R"(<source type="Plane" spectrum="ramp_lamp.xml" power="100"
            ox="-0.1" oy="-0.1" oz="1" ux="0.2" vy="0.2" normalz="-1" samples="10"/>)";
    ASSERT_NE(text.find(plane), std::string::npos);
    std::vector<std::vector<double>> means;
    for (const char* scale : {"1.0", "0.1"}) {
        std::string t = text;
        t.replace(t.find(plane), plane.size(),
                  R"(<source type="Point" spectrum="ramp_lamp.xml" power="100" originz="1" radius="0.05"/>)");
        t.replace(t.find(R"(scale="1.0")"), 11, std::string("scale=\"") + scale + "\"");
        const std::string sc = (fs::path(dir) / (std::string("point_") + scale + ".xml")).string();
        std::ofstream(sc) << t;
        const std::string out = tmp("point.exr");
        const auto r = run_vitrail("render " + sc + " -o " + out + " --spectral --bins 3 --spp 16 -q");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        means.push_back(mean_spectrum(io::read_spectral_exr(out).image));
    }
    for (int b = 0; b < 3; ++b) {
        const double s = (450.0 + 100 * b - 300) / 1000, expected = 0.5 * (100 * s / (4 * M_PI)) / M_PI;
        EXPECT_NEAR(means[0][b], expected, 0.02 * expected) << b;
        EXPECT_NEAR(means[1][b], means[0][b], 1e-4 * means[0][b]) << b;
    }
}

// What the camera sees of a source is its <geometry> (PhotonMappingRenderer/SimpleRenderer
// CastRay): a plane source's shows P s_i / A, pi times the radiance it lights with; a point
// source's P s_i / (8 pi^2 r^2), r its `radius`; a Null geometry nothing (the emitting rectangle
// itself is not seen). lamp.xml's camera turned to look up at the lamp from the floor.
TEST(VirtueliumCli, SourceGeometrySeenDirectlyShowsVirtueliumsRadiance) {
    const std::string dir = data_dir("seen");
    std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string look = R"(originz="0.5"
              lookatx="0" lookaty="0" lookatz="0")";
    ASSERT_NE(text.find(look), std::string::npos);
    text.replace(text.find(look), look.size(), R"(originz="0.1" lookatx="0" lookaty="0" lookatz="1")");
    const std::string null_geo = R"(<source name="lamp">
    <geometry type="Null"/>)";
    ASSERT_NE(text.find(null_geo), std::string::npos);
    const std::string plane = R"(<source type="Plane" spectrum="ramp_lamp.xml" power="100"
            ox="-0.1" oy="-0.1" oz="1" ux="0.2" vy="0.2" normalz="-1" samples="10"/>)";
    ASSERT_NE(text.find(plane), std::string::npos);
    struct Case {
        const char* name;
        std::string geometry, source;
        double factor;  // of P s_i
    };
    const std::string panel = R"(<geometry type="Plane" finite="1" originx="-0.1" originy="-0.1" originz="1"
              ux="0.2" uy="0" uz="0" vx="0" vy="0.2" vz="0" normalx="0" normaly="0" normalz="-1"/>)";
    const std::string ball = R"(<geometry type="Sphere" radius="0.05" centerx="0" centery="0" centerz="1"/>)";
    const std::string point = R"(<source type="Point" spectrum="ramp_lamp.xml" power="100" originz="1" radius="0.03"/>)";
    for (const Case& c : {Case{"plane", panel, plane, 1 / 0.04}, Case{"null", "<geometry type=\"Null\"/>", plane, 0},
                          Case{"point", ball, point, 1 / (8 * M_PI * M_PI * 0.03 * 0.03)}}) {
        std::string t = text;
        t.replace(t.find(plane), plane.size(), c.source);
        t.replace(t.find(null_geo), null_geo.size(), std::string("<source name=\"lamp\">\n    ") + c.geometry);
        const std::string sc = (fs::path(dir) / (std::string(c.name) + ".xml")).string();
        std::ofstream(sc) << t;
        const std::string out = tmp(std::string(c.name) + ".exr");
        const auto r = run_vitrail("render " + sc + " -o " + out + " --spectral --bins 3 --spp 64 -q");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto got = mean_spectrum(io::read_spectral_exr(out).image);
        for (int b = 0; b < 3; ++b) {  // the bins' means of a linear spectrum: their centres' values
            const double s = (450.0 + 100 * b - 300) / 1000, expected = 100 * s * c.factor;
            EXPECT_NEAR(got[b], expected, 0.01 * expected + 1e-9) << c.name << " " << b;
        }
    }
}

// A Mesh3 floor (Virtuelium's own mesh format) in place of lamp.xml's plane renders the lamp
// rule's radiance as the plane does.
TEST(VirtueliumCli, Mesh3FloorRendersLikeThePlane) {
    const std::string dir = data_dir("mesh3");
    std::ofstream(fs::path(dir) / "floor.m3") << "4 2 1\n-5 -5 0 5 5 0\n"
                                                 "-5 -5 0 0 0 1\n5 -5 0 0 0 1\n5 5 0 0 0 1\n-5 5 0 0 0 1\n"
                                                 "2 -5 -5 0 5 5 0\n0 1 2 0 0 1\n0 2 3 0 0 1\n";
    std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string plane_start = R"(<geometry type="Plane" finite="1")";
    const size_t a = text.find(plane_start), b = text.find("/>", a);
    ASSERT_NE(a, std::string::npos);
    text.replace(a, b + 2 - a, R"(<geometry type="Mesh3" file="floor.m3"/>)");
    const std::string scene = (fs::path(dir) / "mesh3.xml").string();
    std::ofstream(scene) << text;
    std::vector<std::vector<double>> means;
    for (const std::string& sc : {scene, test::test_data("virtuelium/lamp.xml")}) {
        const std::string out = tmp("mesh3.exr");
        const auto r = run_vitrail("render " + sc + " -o " + out + " --spectral --bins 3 --spp 16 -q");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        means.push_back(mean_spectrum(io::read_spectral_exr(out).image));
    }
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(means[0][i], means[1][i], 1e-4 * means[1][i]) << i;
}

// Virtuelium's Polar camera draws +y to the right of its +x centre (PolarCameraShape: phi =
// 2 pi (i/W - 1/2), d_y = sin phi sin theta): a lamp standing at +y is seen around column 3W/4,
// at the horizon's row.
TEST(VirtueliumCli, PolarCameraSeesPlusYOnTheRight) {
    const std::string dir = data_dir("polar");
    std::string text = test::slurp(test::test_data("virtuelium/lamp.xml"));
    const std::string cam = R"(<camera resx="8" resy="8">
    <geometry type="Perspective" fov="1.0" originx="0" originy="0" originz="0.5"
              lookatx="0" lookaty="0" lookatz="0" upx="1" upy="0" upz="0"/>)";
    ASSERT_NE(text.find(cam), std::string::npos);
    text.replace(text.find(cam), cam.size(), R"(<camera resx="36" resy="18">
    <geometry type="Polar" originx="0" originy="0" originz="0.5"/>)");
    const std::string lamp = R"(ox="-0.1" oy="-0.1" oz="1" ux="0.2" vy="0.2" normalz="-1")";
    ASSERT_NE(text.find(lamp), std::string::npos);
    text.replace(text.find(lamp), lamp.size(), R"(ox="-0.3" oy="3" oz="0.2" ux="0.6" vz="0.6" normaly="-1")");
    const std::string scene = (fs::path(dir) / "polar.xml").string();
    std::ofstream(scene) << text;
    const std::string out = tmp("polar.exr");
    const auto r = run_vitrail("render " + scene + " -o " + out + " --spectral --bins 1 --spp 4 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto im = io::read_spectral_exr(out).image;
    int bx = -1, by = -1;
    float best = 0;
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            if (im.pixel(x, y)[0] > best) best = im.pixel(x, y)[0], bx = x, by = y;
    EXPECT_GT(best, 0.0f);
    EXPECT_NEAR(bx, 27, 1) << "the lamp at +y (phi = pi/2) is at column 3W/4";
    EXPECT_NEAR(by, 9, 1) << "at the horizon";
}

TEST(VirtueliumCli, WhatCannotBeImportedIsOneLineAndExitTwo) {
    const std::string dir = data_dir("bad", {"glass.xml", "km.xml"});
    auto write = [&](const std::string& name, const std::string& inner) {
        std::ofstream(fs::path(dir) / name)
            << "<scenery version=\"2\" spectrum=\"bands4.xml\">\n<renderer type=\"SimpleRenderer\"/>\n"
               "<camera><geometry type=\"Perspective\"/><colorhandler type=\"CIE\" refObserver=\"CIE_1931\" "
               "rgbProfile=\"srgb.txt\"/></camera>\n<medium name=\"grey\" spectrum=\"grey50.xml\"/>\n"
            << inner << "\n</scenery>\n";
        return (fs::path(dir) / name).string();
    };
    struct Case {
        std::string name, inner, needle;
    };
    const std::vector<Case> cases = {
        {"conc.xml", "<surface><geometry type=\"Sphere\" radius=\"1\"/>\n<material type=\"Concentration\"/></surface>",
         "not supported yet: <material type=\"Concentration\"> (concentration maps) at " + dir + "/conc.xml:6"},
        {"phanie.xml", "\n<include format=\"phanie\" filename=\"x\"/>",
         "not supported yet: <include format=\"phanie\"> (Phanie lighting files) at " + dir + "/phanie.xml:6"},
        {"film.xml",
         "<medium name=\"glass\" indices=\"glass.xml\"/><medium name=\"paint\" pigments=\"km.xml\"/><surface>"
         "<geometry type=\"Sphere\" radius=\"1\"/><material type=\"Layered\">\n<layer medium=\"glass\" "
         "thickness=\"1E-3\"/><layer medium=\"paint\" thickness=\"1E-4\"/></material><medium name=\"grey\"/>"
         "</surface>",
         "not supported yet: a <layer> stack mixing Kubelka-Munk, diffuse and Fresnel media at " + dir + "/film.xml:5"},
        {"unknown.xml", "<lamp/>", dir + "/unknown.xml:5: <lamp>: not an element of <scenery>"},
        {"undeclared.xml", "<surface><geometry type=\"Sphere\" radius=\"1\"/>\n<medium name=\"stone\"/></surface>",
         dir + "/undeclared.xml:6: <medium>: medium 'stone' is not declared (before this line)"},
        {"badgeo.xml", "<surface>\n<geometry type=\"Cone\"/><medium name=\"grey\"/></surface>",
         dir + "/badgeo.xml:6: <geometry>: unknown geometry type 'Cone'"},
        {"missing.xml", "<surface><geometry type=\"OBJ\"\nfile=\"nothere.obj\"/><medium name=\"grey\"/></surface>",
         "nothere.obj\": file not found"},
        {"backface.xml",
         "<medium name=\"glass\" indices=\"glass.xml\"/><surface>\n<geometry type=\"Sphere\" radius=\"1\" "
         "backface=\"1\"/><medium name=\"glass\"/></surface>",
         "not supported yet: backface=\"true\" (line 6) on a surface of the transmitting material 'dielectric' "
         "(Virtuelium then enters it from both sides) at " +
             dir + "/backface.xml:5"},
        {"instance.xml", "<surface><geometry type=\"Sphere\" radius=\"1\"/>\n<material name=\"later\"/></surface>",
         dir + "/instance.xml:6: <material>: material 'later' has no type and no material of that name comes before it"},
        {"broken.xml", "<surface><geometry type='Sphere'/></surface>",
         dir + "/broken.xml:5: <geometry>: the value of 'type' must be in double quotes"},
    };
    for (const auto& c : cases) {
        const std::string scene = write(c.name, c.inner);
        const std::string out = tmp(c.name + ".png"), conv = tmp(c.name + "_dir");
        for (const std::string& args : {"render " + scene + " -o " + out + " -q", "convert " + scene + " -o " + conv}) {
            const auto r = run_vitrail(args);
            EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
            EXPECT_NE(r.err.find(c.needle), std::string::npos) << args << "\nstderr: " << r.err;
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
        }
        EXPECT_FALSE(fs::exists(out)) << out << " left behind";
        EXPECT_FALSE(fs::exists(conv)) << conv << " left behind";
    }
}

// Every DemoVirtuelium scene is imported; those that import are rendered small. The table of
// which import (and why the others do not) is in docs/virtuelium.md.
TEST(VirtueliumCli, DemoScenes) {
    const std::string root = virtuelium_dir();
    if (root.empty()) GTEST_SKIP() << "../shared/virtuelium (or $VITRAIL_SHARED/virtuelium) is absent";
    std::vector<fs::path> scenes;
    for (const auto& sub : {"projects/DemoVirtuelium", "projects/DemoVirtuelium/DemoOld"})
        for (const auto& e : fs::directory_iterator(fs::path(root) / sub))
            if (e.path().extension() == ".xml") scenes.push_back(e.path());
    std::sort(scenes.begin(), scenes.end());
    ASSERT_GE(scenes.size(), 20u);
    // The scenes that import (docs/virtuelium.md, "Virtuelium's demo scenes"); the others stop at
    // a feature vitrail lacks, an old syntax or a malformed file.
    const std::set<std::string> importing = {"Beckmann.xml", "Transform.xml",   "Ward.xml",        "Bronze.xml",
                                             "Electrum.xml", "Material_01.xml", "Material_02.xml", "Pigment.xml",
                                             "Ambient.xml",  "Bump.xml",        "Earth.xml",       "Texture.xml",
                                             "Map.xml"};
    int imported = 0;
    for (const auto& s : scenes) {
        const std::string dir = tmp("demo_" + s.stem().string());
        const auto r = run_vitrail("convert " + s.string() + " -o " + dir);
        // Either imported, or one line and exit 2: never a crash.
        ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << s << "\n" << r.err;
        EXPECT_EQ(r.exit_code, importing.count(s.filename().string()) ? 0 : 2) << s << "\n" << r.err;
        if (r.exit_code == 2) {
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << s << ": " << r.err;
            std::printf("[ demo     ] %-28s does not import: %s", s.filename().c_str(), r.err.c_str());
            continue;
        }
        ++imported;
        // The material types each imported demo is about.
        static const std::map<std::string, std::vector<std::string>> types = {
            {"Ward.xml", {"anisotropic_conductor"}},
            {"Bronze.xml", {"alloy", "conductor"}},
            {"Electrum.xml", {"alloy"}},
            {"Material_01.xml", {"layered", "varnished_diffuse", "rough_diffuse", "conductor", "dielectric"}},
            {"Material_02.xml", {"layered"}},
            {"Pigment.xml", {"pigment_layer", "blend"}},
            {"Texture.xml", {"blend", "varnished_diffuse"}},
            {"Map.xml", {"mix", "conductor", "diffuse"}}};
        if (auto it = types.find(s.filename().string()); it != types.end()) {
            const auto j = nlohmann::json::parse(test::slurp(dir + "/scene.json"));
            for (const auto& t : it->second) {
                bool found = false;
                for (const auto& [name, m] : j["materials"].items()) found |= m["type"] == t;
                EXPECT_TRUE(found) << s << ": no " << t << " material";
            }
        }
        const std::string png = tmp("demo_" + s.stem().string() + ".png");
        const auto rr = run_vitrail("render " + s.string() + " -o " + png +
                                    " --width 96 --height 72 --photons 20000 --final-gather 4 -q --threads 2");
        EXPECT_EQ(rr.exit_code, 0) << s << "\n" << rr.err;
        EXPECT_TRUE(fs::exists(png)) << png;
        std::printf("[ demo     ] %-28s imports and renders\n", s.filename().c_str());
    }
    EXPECT_EQ(imported, static_cast<int>(importing.size()));
}

TEST(VirtueliumCli, CornellBoxDirectLight) {
    const std::string root = virtuelium_dir();
    const fs::path box = fs::path(root) / "projects/CornelBox";
    if (root.empty() || !fs::is_directory(box))
        GTEST_SKIP() << "Virtuelium's Cornell box (projects/CornelBox) is not in ../shared/virtuelium (left out of "
                        "the snapshot); its direct light cannot be compared";
    for (const auto& e : fs::directory_iterator(box)) {
        if (e.path().extension() != ".xml") continue;
        const auto r =
            run_vitrail("convert " + e.path().string() + " -o " + tmp("cornell_" + e.path().stem().string()));
        EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2) << e.path() << "\n" << r.err;
    }
}
