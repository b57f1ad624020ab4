// The Virtuelium importer (io/virtuelium/, docs/virtuelium.md): the XML subset, the resampling
// rule, the unit rules and the mapping of every element, on small scenes written for these tests
// (tests/data/virtuelium/) or inline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "support/paths.h"
#include "vitrail/color/adaptation.h"
#include "vitrail/core/error.h"
#include "vitrail/io/image_io.h"
#include "vitrail/io/virtuelium/importer.h"
#include "vitrail/io/virtuelium/spectral_table.h"
#include "vitrail/io/virtuelium/xml.h"

using namespace vitrail;
using namespace vitrail::io::virtuelium;
namespace fs = std::filesystem;

namespace {

// Writes a scene next to the test data (so its relative paths resolve by the file's folder).
std::string scene_file(const std::string& name, const std::string& body) {
    // One folder per test: ctest runs the tests of this file in parallel processes.
    const fs::path dir =
        fs::path(test::temp_dir()) / "virtuelium" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir);
    for (const char* f : {"bands4.xml", "ramp_lamp.xml", "grey50.xml", "srgb.txt", "tri.obj", "gold_k.xml",
                          "gold_kappa.xml", "glass.xml", "km.xml", "coat15.xml", "air125.xml"})
        fs::copy_file(test::test_data(std::string("virtuelium/") + f), dir / f, fs::copy_options::overwrite_existing);
    const fs::path p = dir / name;
    std::ofstream(p) << body;
    return p.string();
}

const char* kCamera = R"(
  <camera resx="16" resy="12">
    <geometry type="Perspective" fov="30" originx="3" originy="0" originz="1" lookatx="0" lookaty="0" lookatz="0"
              upx="0" upy="0" upz="1"/>
    <colorhandler type="CIE" refObserver="CIE_1964" rgbProfile="srgb.txt"/>
  </camera>)";

const char* kLamp = R"(
  <source name="lamp"><geometry type="Null"/>
    <source type="Plane" spectrum="ramp_lamp.xml" power="100" ox="-0.1" oy="-0.1" oz="2" ux="0.2" vy="0.2" normalz="-1"/>
  </source>)";

std::string scene(const std::string& inner, const std::string& renderer = R"(<renderer type="SimpleRenderer"/>)") {
    return std::string(R"(<scenery version="2" spectrum="bands4.xml">)") + renderer + kCamera + inner + kLamp +
           "\n</scenery>\n";
}

std::string error_of(const std::string& path) {
    try {
        import_scene(path);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

const TextFile& file_named(const ImportedScene& s, const std::string& name) {
    for (const auto& f : s.files)
        if (f.name == name) return f;
    throw std::runtime_error("no file " + name);
}

}  // namespace

// --- the XML subset ----------------------------------------------------------------------------

TEST(VirtueliumXml, ElementsAttributesAndSkippedParts) {
    const auto root = parse_xml(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE x>\n<!-- a <comment> -->\n<a k=\"1\" K=\"2\">text<b/>\n<c "
        "q=\"&amp;\"></c></a>",
        "t.xml");
    EXPECT_EQ(root.name, "a");
    EXPECT_EQ(root.line, 4);
    ASSERT_EQ(root.children.size(), 2u);
    EXPECT_EQ(root.children[1].line, 5);
    EXPECT_EQ(*root.find("k"), "1");
    EXPECT_EQ(*root.find("K"), "2");  // case-sensitive
    EXPECT_EQ(root.find("missing"), nullptr);
    EXPECT_EQ(*root.children[1].find("q"), "&amp;");  // entities are not decoded
    EXPECT_EQ(root.children[0].unread().size(), 0u);
}

TEST(VirtueliumXml, AttributesWithoutSpaceBetweenThemAreRead) {
    // Ambient.xml of the demos has type="Layered"roughness="0.0".
    const auto e = parse_xml("<m type=\"Layered\"roughness=\"0.0\"/>", "t.xml");
    EXPECT_EQ(*e.find("roughness"), "0.0");
}

TEST(VirtueliumXml, ErrorsNameTheFileAndLine) {
    auto msg = [](const std::string& text) {
        try {
            parse_xml(text, "s.xml");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(msg("<a>\n<b>\n</a>"), "s.xml:3: </a> closes <b> opened at line 2");
    EXPECT_EQ(msg("<a>\n<b x='1'/></a>"), "s.xml:2: <b>: the value of 'x' must be in double quotes");
    EXPECT_EQ(msg("<a>\n\n<b_c/></a>"), "s.xml:3: expected an attribute name in <b> (letters and digits), found '_'");
    EXPECT_EQ(msg("<a x=\"1\" x=\"2\"/>"), "s.xml:1: <a>: attribute 'x' given twice");
    EXPECT_EQ(msg("<a>\n<!-- open"), "s.xml:2: unterminated comment");
    EXPECT_EQ(msg("<a>\n<b/>"), "s.xml:1: <a> is never closed");
    EXPECT_EQ(msg("<a/><b/>"), "s.xml:1: content after the root element");
    EXPECT_EQ(msg(""), "s.xml:1: no root element");
    EXPECT_EQ(msg(std::string(300, '<')), "s.xml:1: expected an element name (letters and digits), found '<'");
    std::string deep;
    for (int i = 0; i < 300; ++i) deep += "<a>";
    EXPECT_EQ(msg(deep), "s.xml:1: elements nested more than 256 deep");
}

// --- resampling (format notes section 8) ---------------------------------------------------------

TEST(VirtueliumResample, HandComputedCaseWithTheLastIntervalQuirk) {
    // Entries at 400, 500, 600 nm with values 10, 20, 60; bands 350 ... 650.
    const std::vector<double> wl{400, 500, 600}, v{10, 20, 60};
    const std::vector<double> bands{350, 400, 450, 500, 525, 550, 600, 650};
    const auto r = resample_virtuelium(wl, v, bands);
    EXPECT_DOUBLE_EQ(r[0], 10);  // below the table: the first value
    EXPECT_DOUBLE_EQ(r[1], 10);  // on the first entry
    EXPECT_DOUBLE_EQ(r[2], 15);  // interpolated between 400 and 500
    EXPECT_DOUBLE_EQ(r[3], 20);  // on an entry
    EXPECT_DOUBLE_EQ(r[4], 60);  // the quirk: between the last two entries, the last value (not 30)
    EXPECT_DOUBLE_EQ(r[5], 60);  // (not 40)
    EXPECT_DOUBLE_EQ(r[6], 60);
    EXPECT_DOUBLE_EQ(r[7], 60);  // above the table: the last value
    // A single-entry table is constant.
    EXPECT_DOUBLE_EQ(resample_virtuelium({500}, {7}, {400, 600})[1], 7);
}

TEST(VirtueliumResample, BandListAndTablesAreChecked) {
    EXPECT_EQ(read_band_list(test::test_data("virtuelium/bands4.xml")), (std::vector<double>{400, 500, 600, 700}));
    const std::string bad = scene_file(
        "unsorted.xml", "<wavelengths>\n<entry wavelength=\"500\"/>\n<entry wavelength=\"400\"/>\n</wavelengths>");
    try {
        read_band_list(bad);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("unsorted.xml:3: wavelength 400 nm does not follow 500 nm"),
                  std::string::npos)
            << e.what();
    }
    const std::string root =
        scene_file("notbands.xml", "<illuminant><entry wavelength=\"500\"/><entry wavelength=\"600\"/></illuminant>");
    EXPECT_THROW(read_band_list(root), InputError);
    const std::string nan = scene_file("nan.xml", "<x>\n<entry wavelength=\"500\" value=\"abc\"/></x>");
    try {
        table_field(read_spectral_table(nan), "value", true);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("nan.xml:2: <entry> attribute 'value': 'abc' is not a finite number"),
                  std::string::npos)
            << e.what();
    }
}

// --- units ---------------------------------------------------------------------------------------

TEST(VirtueliumUnits, PlaneSourceRadianceIsPowerTimesNormalisedSpectrumOverPiA) {
    const auto r = plane_source_radiance(100, 0.04, {0.1, 0.2, 0.3, 0.4});
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], 100 * 0.1 * (i + 1) / (M_PI * 0.04), 1e-9);
}

TEST(VirtueliumImport, LampSceneMapsToAnEmitterOfTheFormulaRadiance) {
    const auto s = import_scene(test::test_data("virtuelium/lamp.xml"));
    const auto& j = s.scene;
    EXPECT_EQ(j["render"]["integrator"], "direct");
    EXPECT_EQ(j["render"]["spp"], 1);
    EXPECT_EQ(j["render"]["wavelength_range_nm"], nlohmann::json({400.0, 700.0}));
    EXPECT_EQ(j["render"]["observer"], 2);
    // The emitter: P s_i / (pi A) with s = (1, 2, 3, 4) / 10, P = 100, A = 0.04.
    const std::string csv = j["materials"]["plane_source_19"]["emission"];
    const std::string text = file_named(s, csv).text;
    EXPECT_EQ(text, fmt::format("wavelength_nm,value\n400,{:.9g}\n500,{:.9g}\n600,{:.9g}\n700,{:.9g}\n",
                                100 * 0.1 / (M_PI * 0.04), 100 * 0.2 / (M_PI * 0.04), 100 * 0.3 / (M_PI * 0.04),
                                100 * 0.4 / (M_PI * 0.04)));
    EXPECT_EQ(j["materials"]["grey"],
              nlohmann::json({{"type", "diffuse"}, {"reflectance", "spectra/grey_reflectance.csv"}}));
    // The emitting quad faces down (its winding gives -z).
    bool found = false;
    for (const auto& [name, mesh] : s.meshes) {
        if (mesh.name != "plane_source") continue;
        found = true;
        const auto& p = mesh.positions;
        const auto& f = mesh.indices;
        const Vec3f n = cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
        EXPECT_LT(n.z, 0);
    }
    EXPECT_TRUE(found);
}

TEST(VirtueliumImport, ScaleConvertsSceneUnitsToMetres) {
    const auto s =
        import_scene(scene_file("scale.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface name="ball"><geometry type="Sphere" radius="0.5" centerx="0" centery="0" centerz="1"/><medium name="grey"/></surface>)",
                                                   R"(<renderer type="SimpleRenderer" scale="0.1" maxdepth="3"/>)")));
    EXPECT_EQ(s.scene["camera"]["eye"], nlohmann::json({3 * 0.1f, 0.0f, 1 * 0.1f}));
    EXPECT_EQ(s.scene["camera"]["fov_deg"], 30.0);
    EXPECT_EQ(s.scene["camera"]["width"], 16);
    EXPECT_EQ(s.scene["render"]["max_depth"], 3);
    for (const auto& [name, mesh] : s.meshes) {
        if (mesh.name != "ball") continue;
        const Bounds3f b = mesh.bounds();
        EXPECT_NEAR(b.hi.z, 0.15f, 1e-6f);
        EXPECT_NEAR(b.lo.z, 0.05f, 1e-6f);
    }
}

TEST(VirtueliumImport, PhotonMappingSettings) {
    const auto s = import_scene(scene_file("pm.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>)",
                                                           R"(<renderer type="PhotonMapping" scale="2" maxdepth="4"
      nbglobalphotons="20000" globalphotonradius="0.3" nbglobalsamples="50" nbcausticphotons="100"
      causticphotonradius="0.5" nbcausticsamples="20" nbsamples="12" estimationdistance="0.4"/>)")));
    const auto& r = s.scene["render"];
    EXPECT_EQ(r["integrator"], "photon");
    EXPECT_EQ(r["photon"]["photons"], 20000);
    EXPECT_EQ(r["photon"]["knn"], 50);
    EXPECT_DOUBLE_EQ(r["photon"]["gather_radius_m"].get<double>(), 0.6);
    EXPECT_DOUBLE_EQ(r["photon"]["caustic_radius_m"].get<double>(), 1.0);
    EXPECT_EQ(r["photon"]["final_gather_rays"], 12);
}

TEST(VirtueliumImport, SimpleRendererAmbientTerm) {
    // ambientpower a and ambientillum S: the ambient irradiance a S(lambda_i), S not normalised.
    const std::string inner = R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>)";
    const auto s = import_scene(scene_file(
        "ambient.xml", scene(inner, R"(<renderer type="SimpleRenderer" ambientpower="0.5" ambientillum="ramp_lamp.xml"/>)")));
    const auto& r = s.scene["render"];
    EXPECT_EQ(r["integrator"], "direct");
    EXPECT_EQ(file_named(s, r["ambient"]["irradiance"]).text, "wavelength_nm,value\n400,0.5\n500,1\n600,1.5\n700,2\n");
    // No ambientpower, or 0: no ambient term.
    for (const char* rend : {R"(<renderer type="SimpleRenderer"/>)",
                             R"(<renderer type="SimpleRenderer" ambientpower="0" ambientillum="ramp_lamp.xml"/>)"})
        EXPECT_FALSE(import_scene(scene_file("noambient.xml", scene(inner, rend))).scene["render"].contains("ambient")) << rend;
    // A power without its illuminant, a negative power, a missing file: one error naming them.
    EXPECT_NE(error_of(scene_file("a1.xml", scene(inner, R"(<renderer type="SimpleRenderer" ambientpower="0.1"/>)")))
                  .find("ambientillum"),
              std::string::npos);
    EXPECT_NE(error_of(scene_file("a2.xml", scene(inner, R"(<renderer type="SimpleRenderer" ambientpower="-1" ambientillum="ramp_lamp.xml"/>)")))
                  .find("ambientpower"),
              std::string::npos);
    EXPECT_NE(error_of(scene_file("a3.xml", scene(inner, R"(<renderer type="SimpleRenderer" ambientpower="1" ambientillum="nothere.xml"/>)")))
                  .find("nothere.xml"),
              std::string::npos);
}

namespace {
const geometry::TriangleMesh& mesh_named(const ImportedScene& s, const std::string& name);
}  // namespace

TEST(VirtueliumImport, NormalMapBecomesTheMeshKey) {
    // global="false": tangent space; global (the default): the geometry's own space.
    const std::string dir = fs::path(scene_file("unused.xml", "<x/>")).parent_path().string();
    ImageF img(2, 2, 3);
    std::fill(img.data.begin(), img.data.end(), 0.5f);
    io::write_png8(dir + "/bumps.png", img);
    const auto s = import_scene(scene_file("nm.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface name="a"><geometry type="Translate" x="1"><geometry type="NormalMap" map="bumps.png" global="false">
    <geometry type="Sphere" radius="0.5"/></geometry></geometry><medium name="grey"/></surface>
  <surface name="b"><geometry type="NormalMap" map="bumps.png"><geometry type="Sphere" radius="0.5"/></geometry>
    <medium name="grey"/></surface>
  <surface name="c"><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>
  <surface name="d"><geometry type="Translate" x="3"><geometry name="bumpy" type="NormalMap" map="bumps.png" global="false">
    <geometry type="Sphere" radius="0.5"/></geometry></geometry><medium name="grey"/></surface>
  <surface name="e"><geometry name="bumpy"/><medium name="grey"/></surface>)")));
    const auto& m = s.scene["meshes"];
    ASSERT_EQ(m.size(), 6u);  // and the lamp
    const std::string png = (fs::path(dir) / "bumps.png").lexically_normal().string();
    EXPECT_EQ(m[0]["normal_map"], nlohmann::json({{"file", png}, {"space", "tangent"}}));
    EXPECT_EQ(m[1]["normal_map"], nlohmann::json({{"file", png}, {"space", "object"}}));
    EXPECT_FALSE(m[2].contains("normal_map"));
    // An instance of a named NormalMap geometry keeps its map (and not the Translate around the
    // original).
    EXPECT_EQ(m[3]["normal_map"], m[4]["normal_map"]);
    EXPECT_NEAR(mesh_named(s, "e").bounds().center().x, 0, 1e-6);
    // A global map under a rotation (its normals would need turning too), a missing map file.
    EXPECT_NE(error_of(scene_file("nm2.xml", scene(R"(
  <surface><geometry type="Rotate" angle="30"><geometry type="NormalMap" map="bumps.png"><geometry type="Sphere" radius="0.5"/>
  </geometry></geometry></surface>)"))).find("a global NormalMap"),
              std::string::npos);
    EXPECT_NE(error_of(scene_file("nm3.xml", scene(R"(
  <surface><geometry type="NormalMap" map="none.png"><geometry type="Sphere" radius="0.5"/></geometry></surface>)")))
                  .find("none.png"),
              std::string::npos);
}

TEST(VirtueliumImport, IndicesKappaTimesNElseK) {
    const auto s = import_scene(scene_file("metals.xml", scene(R"(
  <medium name="a" indices="gold_kappa.xml" opaque="1"/>
  <medium name="b" indices="gold_k.xml" opaque="true"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="a"/></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="2"/><material type="Layered" roughness="0.25"/><medium name="b"/></surface>)")));
    // kappa: k = n kappa, resampled: at 500 nm n = 1.5 (the quirk: last interval), kappa = 20.
    const auto& ma = s.scene["materials"]["a_metal_over_default"];
    EXPECT_EQ(ma["type"], "conductor");
    EXPECT_EQ(file_named(s, ma["material"]).text, "wavelength_nm,n,k\n400,1.5,1.8\n500,0.2,4\n600,0.2,4\n700,0.2,4\n");
    // k given directly; roughness 0.25 (Beckmann m) -> vitrail roughness sqrt(m) = 0.5.
    const auto& mb = s.scene["materials"]["b_metal_over_default_r0_5"];
    EXPECT_EQ(mb["roughness"], 0.5);
    EXPECT_EQ(file_named(s, mb["material"]).text, "wavelength_nm,n,k\n400,1.5,1.8\n500,0.2,4\n600,0.2,4\n700,0.2,4\n");
}

TEST(VirtueliumImport, DielectricDispersionAndRelativeIndex) {
    const auto s = import_scene(scene_file("glass_scene.xml", scene(R"(
  <medium name="default" indices="glass.xml"/>
  <medium name="g" indices="glass.xml" dispersion="1"/>
  <medium name="h" indices="glass.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="g"/></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="2"/><medium name="default"/><medium name="h"/></surface>)")));
    const auto& m = s.scene["materials"];
    // Outside "default" redefined as the same glass: the relative index is 1 where it disperses.
    EXPECT_EQ(file_named(s, m["g_over_default"]["material"]).text,
              "wavelength_nm,n,k\n400,1,0\n500,1,0\n600,1,0\n700,1,0\n");
    // Without dispersion, n of the band with the largest |n| (1.53 at 400 nm), relative to the outside
    // (1.53, then 1.50 by the last-interval quirk).
    EXPECT_EQ(file_named(s, m["h_over_default"]["material"]).text,
              "wavelength_nm,n,k\n400,1,0\n500,1.02,0\n600,1.02,0\n700,1.02,0\n");
    EXPECT_EQ(m["h_over_default"]["type"], "dielectric");
    // photondispersion alone (PrismDemo's prism): one n per band too, as vitrail's photons
    // disperse as its camera paths do: 1.53 at 400 nm, 1.50 after (the quirk), in n = 1.
    const auto t = import_scene(scene_file("prism.xml", scene(R"(
  <medium name="p" indices="glass.xml" photondispersion="1"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="p"/></surface>)")));
    EXPECT_EQ(file_named(t, t.scene["materials"]["p_over_default"]["material"]).text,
              "wavelength_nm,n,k\n400,1.53,0\n500,1.5,0\n600,1.5,0\n700,1.5,0\n");
}

namespace {
const geometry::TriangleMesh& mesh_named(const ImportedScene& s, const std::string& name) {
    for (const auto& [file, m] : s.meshes)
        if (m.name == name) return m;
    throw std::runtime_error("no mesh " + name);
}
Vec3f winding_normal(const geometry::TriangleMesh& m, size_t t) {
    const auto& p = m.positions;
    const uint32_t* f = &m.indices[3 * t];
    return cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
}
}  // namespace

TEST(VirtueliumImport, GeometryElements) {
    const auto s = import_scene(scene_file("geo.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface name="tri"><geometry type="Triangle" vertex1x="0" vertex2x="1" vertex3y="1"
      normal1z="-1" normal2z="-1" normal3z="-1" texture2u="1" texture3v="1"/><medium name="grey"/></surface>
  <surface name="obj"><geometry type="OBJ" file="tri.obj"/><medium name="grey"/></surface>
  <surface name="moved"><geometry type="Translate" x="1" y="2" z="3"><geometry type="Rotate" axis="z" angle="90">
      <geometry type="Scale" x="2" y="1" z="1"><geometry name="tpl" type="OBJ" file="tri.obj"/></geometry>
    </geometry></geometry><medium name="grey"/></surface>
  <surface name="again"><geometry name="tpl"/><medium name="grey"/></surface>
  <surface name="quad"><geometry type="Plane" finite="true" originz="1" ux="2" vy="3" normalz="-1"/><medium name="grey"/></surface>
  <surface name="nothing"><geometry type="Null"/><medium name="grey"/></surface>)")));
    // Triangle: its normals face -z, so it is wound to -z.
    const auto& tri = mesh_named(s, "tri");
    EXPECT_LT(winding_normal(tri, 0).z, 0);
    EXPECT_EQ(tri.uvs[1].x, 1.0f);
    // OBJ: the second face was wound against its normal (+z): both now face +z.
    const auto& obj = mesh_named(s, "obj");
    ASSERT_EQ(obj.triangle_count(), 2u);
    EXPECT_GT(winding_normal(obj, 0).z, 0);
    EXPECT_GT(winding_normal(obj, 1).z, 0);
    // Scale x2, then rotate 90 degrees about z ((x, y) -> (-y, x)), then translate (1, 2, 3):
    // vertex (1, 0, 0) -> (2, 0, 0) -> (0, 2, 0) -> (1, 4, 3).
    const auto& moved = mesh_named(s, "moved");
    EXPECT_NEAR(moved.positions[1].x, 1, 1e-6);
    EXPECT_NEAR(moved.positions[1].y, 4, 1e-6);
    EXPECT_NEAR(moved.positions[1].z, 3, 1e-6);
    // The named geometry is reused: the instance is the OBJ as read.
    const auto& again = mesh_named(s, "again");
    EXPECT_EQ(again.positions[1].x, 1.0f);
    EXPECT_EQ(again.positions[1].y, 0.0f);
    const auto& quad = mesh_named(s, "quad");
    EXPECT_EQ(quad.triangle_count(), 2u);
    EXPECT_LT(winding_normal(quad, 0).z, 0);
    EXPECT_EQ(quad.bounds().hi.x, 2.0f);
    EXPECT_EQ(quad.bounds().hi.y, 3.0f);
    EXPECT_THROW(mesh_named(s, "nothing"), std::runtime_error);  // a Null geometry adds nothing
    bool noted = false;
    for (const auto& n : s.notes) noted |= n.find("has no geometry") != std::string::npos;
    EXPECT_TRUE(noted);
}

TEST(VirtueliumImport, SphereIsTessellatedWithExactNormals) {
    const auto s = import_scene(scene_file("sphere.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface name="ball"><geometry type="Sphere" radius="2" centerx="1"/>
    <material type="Layered" roughness="0.2"/><medium name="grey"/></surface>)")));
    const auto& m = mesh_named(s, "ball");
    for (size_t i = 0; i < m.positions.size(); ++i) {
        EXPECT_NEAR(length(m.positions[i] - Vec3f{1, 0, 0}), 2, 1e-5);
        EXPECT_NEAR(dot(m.normals[i], (m.positions[i] - Vec3f{1, 0, 0}) * 0.5f), 1, 1e-5);
    }
    for (size_t t = 0; t < m.triangle_count(); ++t) {  // wound outward
        const Vec3f c =
            (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]]) *
            (1.0f / 3);
        EXPECT_GT(dot(winding_normal(m, t), c - Vec3f{1, 0, 0}), 0);
    }
    // Layered roughness 0.2 over a diffuse medium: Oren-Nayar with sigma = 0.2 rad.
    const auto& mat = s.scene["materials"]["grey_rough"];
    EXPECT_EQ(mat["type"], "rough_diffuse");
    EXPECT_NEAR(mat["sigma_deg"].get<double>(), 0.2 * 180 / M_PI, 1e-9);
}

TEST(VirtueliumImport, PointSourceIsAPointLightOfThePointsIntensity) {
    // Virtuelium's Point lights with P s_i / (4 pi) from its origin (radius only sizes a visible
    // sphere): vitrail's point light, intensity x scale^2 so that I / (d scale)^2 is Virtuelium's.
    for (const double scale : {1.0, 0.1}) {
        const auto s = import_scene(scene_file("point.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>
  <source name="bulb"><geometry type="Null"/>
    <source type="Point" spectrum="ramp_lamp.xml" power="40" originx="1" originz="3" radius="0.1"/></source>)",
                                                                  fmt::format(R"(<renderer type="SimpleRenderer" scale="{}"/>)", scale))));
        const auto& lights = s.scene["lights"];
        ASSERT_EQ(lights.size(), 1u);
        EXPECT_EQ(lights[0]["type"], "point");
        EXPECT_NEAR(lights[0]["position"][0].get<double>(), 1 * scale, 1e-6);
        EXPECT_NEAR(lights[0]["position"][2].get<double>(), 3 * scale, 1e-6);
        double i400 = 0, i700 = 0;
        const auto& text = file_named(s, lights[0]["intensity"]).text;
        ASSERT_EQ(std::sscanf(text.c_str(), "wavelength_nm,value\n400,%lf\n500,%*f\n600,%*f\n700,%lf", &i400, &i700), 2)
            << text;
        EXPECT_NEAR(i400, 40 * 0.1 / (4 * M_PI) * scale * scale, 1e-8 * i400);  // 9 digits written
        EXPECT_NEAR(i700, 40 * 0.4 / (4 * M_PI) * scale * scale, 1e-8 * i700);
        for (const auto& [file, mesh] : s.meshes) EXPECT_EQ(mesh.name.find("point"), std::string::npos) << mesh.name;
    }
    const std::string bad = error_of(scene_file("point_bad.xml", scene(R"(<source><geometry type="Null"/>
  <source type="Point" spectrum="ramp_lamp.xml" power="40" radius="-1"/></source>)")));
    EXPECT_NE(bad.find("point_bad.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find(": <source>: radius must be > 0"), std::string::npos) << bad;
}

TEST(VirtueliumImport, SourceGeometryIsSeenOnlyByTheCamera) {
    // A source's <geometry> is what the camera sees of it (docs/virtuelium.md, "Lights"): a
    // camera_only surface of radiance P s_i / A over a Plane source (whose rectangle the camera
    // does not see), P s_i / (8 pi^2 r^2) over a Point, black over a Surface source.
    const auto s = import_scene(scene_file("shapes.xml", scene(R"(
  <source name="panel"><geometry type="Sphere" radius="0.1" centerz="2"/>
    <source type="Plane" spectrum="ramp_lamp.xml" power="100" ox="-0.1" oy="-0.1" oz="2" ux="0.2" vy="0.2" normalz="-1"/></source>
  <source name="bulb"><geometry type="Sphere" radius="0.05" centerx="1" centerz="3"/>
    <source type="Point" spectrum="ramp_lamp.xml" power="40" originx="1" originz="3" radius="0.1"/></source>
  <source name="spot"><geometry type="Sphere" radius="0.05" centerx="-1" centerz="3"/>
    <source type="Surface" spectrum="ramp_lamp.xml" power="40" ox="-1" oz="3" normalz="-1"/></source>)")));
    // material -> meshes, by the source's line (the material's name ends with it)
    const auto by_line = [](const std::string& a, const std::string& b) {
        return std::stoi(a.substr(a.rfind('_') + 1)) < std::stoi(b.substr(b.rfind('_') + 1));
    };
    std::map<std::string, int, decltype(by_line)> shapes(by_line);
    for (const auto& m : s.scene["meshes"]) {
        const std::string mat = m["material"];
        const auto& entry = s.scene["materials"][mat];
        if (s.meshes.at(m["file"]).name == "source_shape") {
            ++shapes[mat];
            EXPECT_EQ(entry["visibility"], "camera_only") << mat;
            EXPECT_EQ(entry["reflectance"], 0) << mat;
        } else if (s.meshes.at(m["file"]).name == "plane_source") {
            EXPECT_EQ(entry["visibility"], "hidden_from_camera") << mat;  // the emitting rectangle
        }
    }
    ASSERT_EQ(shapes.size(), 3u);
    std::vector<double> first;  // the 400 nm radiance of each shape, in source order
    for (const auto& [mat, n] : shapes) {
        EXPECT_EQ(n, 1);
        const auto& entry = s.scene["materials"][mat];
        double v400 = 0;
        if (entry.contains("emission")) {
            EXPECT_EQ(entry["two_sided"], true);
            ASSERT_EQ(std::sscanf(file_named(s, entry["emission"]).text.c_str(), "wavelength_nm,value\n400,%lf", &v400),
                      1);
        }
        first.push_back(v400);
    }
    EXPECT_NEAR(first[0], 100 * 0.1 / 0.04, 1e-6 * first[0]);
    EXPECT_NEAR(first[1], 40 * 0.1 / (8 * M_PI * M_PI * 0.01), 1e-6 * first[1]);
    EXPECT_EQ(first[2], 0.0);  // a Surface source's geometry is black
    bool noted = false;
    for (const auto& n : s.notes) noted |= n.find("blocks the other sources' shadow rays") != std::string::npos;
    EXPECT_TRUE(noted);
}

TEST(VirtueliumImport, SurfaceSourceIsALambertianPointEmittingItsPowerIntoItsHalfSpace) {
    // A Surface source: vitrail's lambertian_point facing the normal, intensity along it
    // P s_i / pi (x scale^2, as a Point's): the Plane rule as its area vanishes.
    for (const double scale : {1.0, 0.1}) {
        const auto s = import_scene(scene_file("surface.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>
  <source name="panel"><geometry type="Null"/>
    <source type="Surface" spectrum="ramp_lamp.xml" power="40" ox="1" oz="3" normalz="-2"/></source>)",
                                                                    fmt::format(R"(<renderer type="SimpleRenderer" scale="{}"/>)", scale))));
        const auto& lights = s.scene["lights"];
        ASSERT_EQ(lights.size(), 1u);
        EXPECT_EQ(lights[0]["type"], "lambertian_point");
        EXPECT_NEAR(lights[0]["position"][0].get<double>(), 1 * scale, 1e-6);
        EXPECT_NEAR(lights[0]["position"][2].get<double>(), 3 * scale, 1e-6);
        EXPECT_NEAR(lights[0]["normal"][2].get<double>(), -1.0, 1e-6);
        double i400 = 0, i700 = 0;
        const auto& text = file_named(s, lights[0]["intensity"]).text;
        ASSERT_EQ(std::sscanf(text.c_str(), "wavelength_nm,value\n400,%lf\n500,%*f\n600,%*f\n700,%lf", &i400, &i700), 2)
            << text;
        EXPECT_NEAR(i400, 40 * 0.1 / M_PI * scale * scale, 1e-8 * i400);
        EXPECT_NEAR(i700, 40 * 0.4 / M_PI * scale * scale, 1e-8 * i700);
    }
    const std::string bad = error_of(scene_file("surface_bad.xml", scene(R"(<source><geometry type="Null"/>
  <source type="Surface" spectrum="ramp_lamp.xml" power="40"/></source>)")));
    EXPECT_NE(bad.find("surface_bad.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find("the normal is zero"), std::string::npos) << bad;
}

TEST(VirtueliumImport, AnRgbProfileOtherThanSrgbBecomesTheOutputColourSpace) {
    // Adobe RGB's matrix (Lindbloom's, as Virtuelium ships it): the scene's "colorspace", the
    // file as resolved (beside the scene, absolute); sRGB's stays the default (no key).
    const std::string scene_path = scene_file("adobe.xml", R"(<scenery version="2" spectrum="bands4.xml">
  <renderer type="SimpleRenderer"/>
  <camera><geometry type="Perspective"/><colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="adobe.txt"/></camera>
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="1"/><medium name="grey"/></surface>)" + std::string(kLamp) + "</scenery>");
    const fs::path adobe = fs::path(scene_path).parent_path() / "adobe.txt";
    std::ofstream(adobe) << "# From http://www.brucelindbloom.com\n 2.0413690 -0.5649464 -0.3446944\n"
                            "-0.9692660  1.8760108  0.0415560\n 0.0134474 -0.1183897  1.0154096\n";
    const auto s = import_scene(scene_path);
    const auto& r = s.scene["render"];
    EXPECT_EQ(r["tonemap"], "none");
    EXPECT_EQ(fs::path(r["colorspace"].get<std::string>()), fs::absolute(adobe).lexically_normal());
    EXPECT_EQ(r["white_balance"], "none");
    EXPECT_TRUE(s.render_options.empty());
    // A malformed profile: one line naming the scene's line and the profile.
    std::ofstream(adobe) << "1 0 0\n0 1 0\n";
    const std::string bad = error_of(scene_path);
    EXPECT_NE(bad.find("adobe.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find("adobe.txt"), std::string::npos) << bad;
    EXPECT_NE(bad.find("has 6"), std::string::npos) << bad;
}

TEST(VirtueliumImport, MetalBAndColourHandlerOptions) {
    const std::string body =
        std::string(R"(<scenery version="2" spectrum="bands4.xml"><renderer type="SimpleRenderer" ignoredattr="1"/>
  <camera><geometry type="Perspective"/>
    <colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt" refIllum="A" refIllumOut="D65" method="Bradford"/></camera>
  <medium name="gold" indices="gold_kappa.xml" opaque="1"/>
  <surface><geometry type="Sphere" radius="1"/><material type="MetalB" roughness="0.04"><metal name="gold"/></material></surface>)") +
        kLamp + "</scenery>";
    const auto s = import_scene(scene_file("metalb.xml", body));
    const auto& m = s.scene["materials"]["gold_metal_over_default_r0_2"];
    EXPECT_EQ(m["type"], "conductor");
    EXPECT_DOUBLE_EQ(m["roughness"].get<double>(), 0.2);
    EXPECT_EQ(s.scene["render"]["tonemap"], "none");
    EXPECT_EQ(s.scene["render"]["white_balance"], "A");
    EXPECT_EQ(s.scene["render"]["adaptation"], "bradford");
    EXPECT_FALSE(s.scene["render"].contains("colorspace"));  // sRGB, the default
    // Defaults of the camera: 100 x 100, fov 45, looking along +x from the origin.
    EXPECT_EQ(s.scene["camera"]["width"], 100);
    EXPECT_EQ(s.scene["camera"]["fov_deg"], 45.0);
    EXPECT_EQ(s.scene["camera"]["look_at"], nlohmann::json({1.0f, 0.0f, 0.0f}));
    bool noted = false;
    for (const auto& n : s.notes)
        noted |= n.find("ignored attributes") != std::string::npos && n.find("ignoredattr") != std::string::npos;
    EXPECT_TRUE(noted);
}

TEST(VirtueliumImport, ColourHandlerWhitesAsXyzAndTheScaleMethod) {
    // A source white as XYZ, a destination white as XYZ equal to the profile's (D65 for the sRGB
    // profile), XYZ scaling: --white-balance X,Y,Z --adaptation xyz-scaling.
    const auto handler = [](const std::string& attrs) {
        return std::string(R"(<scenery version="2" spectrum="bands4.xml"><renderer type="SimpleRenderer"/>
  <camera><geometry type="Perspective"/><colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt" )") +
               attrs + R"(/></camera>
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="1"/><medium name="grey"/></surface>)" + std::string(kLamp) +
               "</scenery>";
    };
    const auto s = import_scene(scene_file(
        "xyz.xml", handler(R"(illumX="1.0985" illumY="1" illumZ="0.35585" illumOutX="0.95047" illumOutY="1" )"
                           R"(illumOutZ="1.08883" method="Scale")")));
    EXPECT_EQ(s.scene["render"]["white_balance"], "1.0985,1,0.35585");
    EXPECT_EQ(s.scene["render"]["adaptation"], "xyz-scaling");
    // D65 named as the destination is the profile's white too (as before).
    const auto named = import_scene(scene_file("named.xml", handler(R"(refIllum="E" refIllumOut="D65")")));
    EXPECT_EQ(named.scene["render"]["white_balance"], "E");
    EXPECT_EQ(named.scene["render"]["adaptation"], "cat02");
    // A fluorescent illuminant by name: its tabulated white (CIE 15, F2 x 0.37208, y 0.37529).
    const auto f2 = import_scene(scene_file("f2.xml", handler(R"(refIllum="F2" refIllumOut="D65")")));
    EXPECT_EQ(f2.scene["render"]["white_balance"], "F2");
    const auto w = color::white_balance_source("F2");
    ASSERT_TRUE(w.has_value());
    EXPECT_NEAR((*w)[0], 0.37208 / 0.37529, 1e-12);
    EXPECT_NEAR((*w)[2], (1 - 0.37208 - 0.37529) / 0.37529, 1e-12);
    // Whites from illuminant files (root <illuminant>, field value): the source's XYZ, and a
    // destination file compared with the profile's white. An equal-energy file is E's white
    // (X = Y = Z to the CMF tables' sums); a flat destination is not D65 and is refused.
    const fs::path dir = fs::path(scene_file("flat_probe.xml", "")).parent_path();
    std::ofstream(dir / "flat_illum.xml") << "<illuminant><entry wavelength=\"360\" value=\"2\"/>"
                                             "<entry wavelength=\"830\" value=\"2\"/></illuminant>";
    const auto file = import_scene(scene_file("illum_file.xml", handler(R"(illum="flat_illum.xml" refIllumOut="D65")")));
    double xyz[3];
    ASSERT_EQ(std::sscanf(file.scene["render"]["white_balance"].get<std::string>().c_str(), "%lf,%lf,%lf", &xyz[0],
                          &xyz[1], &xyz[2]),
              3);
    EXPECT_NEAR(xyz[0], 1.0, 2e-3);
    EXPECT_DOUBLE_EQ(xyz[1], 1.0);
    EXPECT_NEAR(xyz[2], 1.0, 2e-3);
    const std::string flat_out =
        error_of(scene_file("illum_out.xml", handler(R"(refIllum="A" illumOut="flat_illum.xml")")));
    EXPECT_NE(flat_out.find("a destination white (x, y) = (0.333"), std::string::npos) << flat_out;
    // An unknown name is refused at the handler's line, not at render time.
    const std::string unknown = error_of(scene_file("unknown.xml", handler(R"(refIllum="F13" refIllumOut="D65")")));
    EXPECT_NE(unknown.find("unknown.xml:2"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("F13"), std::string::npos) << unknown;
    // A destination white that is not the profile's (Virtuelium's notes forbid it) is refused,
    // naming both whites and the line; so is an incomplete triple.
    const std::string a = error_of(scene_file("dst_a.xml", handler(R"(refIllum="D65" refIllumOut="A")")));
    EXPECT_NE(a.find("not supported yet: a destination white (x, y) = (0.4476, 0.4074)"), std::string::npos) << a;
    EXPECT_NE(a.find("(0.3127, 0.3290)"), std::string::npos) << a;
    EXPECT_NE(a.find("dst_a.xml:2"), std::string::npos) << a;
    const std::string partial = error_of(scene_file("partial.xml", handler(R"(illumX="1" illumY="1")")));
    EXPECT_NE(partial.find("illumX, illumY and illumZ go together: illumZ is missing"), std::string::npos) << partial;
    const std::string zero = error_of(scene_file("zero.xml", handler(R"(illumX="1" illumY="0" illumZ="1")")));
    EXPECT_NE(zero.find("illumY: a white needs Y > 0"), std::string::npos) << zero;
}

TEST(VirtueliumImport, PigmentMediumWithoutThicknessIsWhatVirtueliumRenders) {
    // A Kubelka-Munk medium as a surface's inside without a <layer thickness>: Virtuelium's
    // diffuse stack gives R = 0, T = 1 (thickness 0, its T never updated), or black when opaque.
    const auto s = import_scene(scene_file("km0.xml", scene(R"(<medium name="p" pigments="km.xml"/>
  <medium name="q" pigments="km.xml" opaque="1"/>
  <surface><geometry type="Sphere" radius="1"/><medium name="p"/></surface>
  <surface><geometry type="Sphere" radius="1" centerz="3"/><medium name="q"/></surface>)")));
    const auto& m = s.scene["materials"];
    EXPECT_EQ(m["p_no_thickness"], nlohmann::json({{"type", "diffuse_transmission"}, {"reflectance", 0}, {"transmittance", 1}}));
    EXPECT_EQ(m["q_no_thickness"], nlohmann::json({{"type", "diffuse"}, {"reflectance", 0}}));
    int noted = 0;
    for (const auto& n : s.notes) noted += n.find("without a thickness") != std::string::npos;
    EXPECT_EQ(noted, 2);
}

TEST(VirtueliumImport, WhatVitrailDoesNotHaveYetIsNamed) {
    struct Case {
        std::string inner, needle;
    };
    const std::vector<Case> cases = {
        {R"(<medium name="t" transmittance="grey50.xml" indices="glass.xml"/><surface><geometry type="Sphere" radius="1"/><medium name="t"/></surface>)",
         "not supported yet: a diffusely transmitting medium ('t') with indices or pigments"},
        {R"(<surface><geometry type="Sphere" radius="1"/><material type="Concentration"/></surface>)",
         "<material type=\"Concentration\"> (concentration maps)"},
        {R"(<surface><geometry type="Sphere" radius="1"/><material type="Depolarized"/></surface>)",
         "<material type=\"Depolarized\">"},
        {R"(<medium name="g" indices="glass.xml"/><surface><geometry type="Sphere" radius="1" backface="1"/><medium name="g"/></surface>)",
         "not supported yet: backface=\"true\""},
        {R"(<include format="phanie" filename="x"/>)", "not supported yet: <include format=\"phanie\">"},
    };
    io::write_png8((fs::path(scene_file("nyi.xml", "")).parent_path() / "tex.png").string(), ImageF(2, 2, 3));
    for (const auto& c : cases) {
        const std::string msg = error_of(scene_file("nyi.xml", scene(c.inner)));
        EXPECT_NE(msg.find(c.needle), std::string::npos) << c.inner << "\n" << msg;
        EXPECT_NE(msg.find("nyi.xml:"), std::string::npos) << msg;
    }
    EXPECT_NE(error_of(scene_file("v1.xml", "<scenery version=\"1\"/>")).find("only version 2"), std::string::npos);
}

TEST(VirtueliumImport, EnvironmentsBecomeEnvironmentLights) {
    // <environment type="Spectral" spectrum envpower>: a uniform radiance envpower x S at the bands
    // (ramp_lamp.xml: 1, 2, 3, 4); type="Spherical" name envpower: the named texture (declared
    // after the renderer here) as a mirror-ball sphere map, read as linear, scaled by envpower.
    auto with = [](const std::string& env, const std::string& extra = "") {
        return std::string(R"(<scenery version="2" spectrum="bands4.xml"><renderer type="SimpleRenderer">)") + env +
               "</renderer>" + extra +
               R"(<camera><geometry type="Perspective"/><colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt"/></camera>
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="1"/><medium name="grey"/></surface></scenery>)";
    };
    const auto spectral =
        import_scene(scene_file("env_spectral.xml", with(R"(<environment type="Spectral" spectrum="ramp_lamp.xml" envpower="0.5"/>)")));
    ASSERT_EQ(spectral.scene["lights"].size(), 1u);
    const auto& l = spectral.scene["lights"][0];
    EXPECT_EQ(l["type"], "environment");
    const std::string csv = file_named(spectral, l["radiance"].get<std::string>()).text;
    for (const char* row : {"400,0.5", "500,1", "600,1.5", "700,2"}) EXPECT_NE(csv.find(row), std::string::npos) << csv;
    const std::string dir = fs::path(scene_file("env_probe.xml", "")).parent_path().string();
    io::write_png8(dir + "/ball.png", ImageF(4, 4, 3));
    const auto ball = import_scene(scene_file("env_ball.xml", with(R"(<environment type="Spherical" name="sky" envpower="2"/>)",
                                                                   R"(<texture name="sky" file="ball.png"/>)")));
    const auto& e = ball.scene["lights"][0];
    EXPECT_EQ(e["mapping"], "sphere_map");
    EXPECT_EQ(e["encoding"], "linear");
    EXPECT_DOUBLE_EQ(e["scale"].get<double>(), 2.0);
    EXPECT_EQ(fs::path(e["image"].get<std::string>()), fs::absolute(fs::path(dir) / "ball.png").lexically_normal());
    // Virtuelium's environment lights a surface only through final-gathering rays: under the
    // SimpleRenderer (and PhotonMapping without nbsamples) a backdrop, camera_only.
    EXPECT_EQ(l["visibility"], "camera_only");
    EXPECT_EQ(e["visibility"], "camera_only");
    auto photon = [&](const char* nbsamples) {
        std::string t = with(R"(<environment type="Spectral" spectrum="ramp_lamp.xml" envpower="0.5"/>)");
        t.replace(t.find(R"(<renderer type="SimpleRenderer">)"), 32,
                  std::string(R"(<renderer type="PhotonMapping" nbsamples=")") + nbsamples + "\">");
        return import_scene(scene_file(std::string("env_pm") + nbsamples + ".xml", t)).scene["lights"][0];
    };
    EXPECT_FALSE(photon("8").contains("visibility"));  // it lights through the gathering rays
    EXPECT_EQ(photon("0")["visibility"], "camera_only");
    // Without power the default 0.01; errors name the file and the line.
    const std::string no_tex = error_of(scene_file("env_notex.xml", with(R"(<environment type="Spherical" name="nope"/>)")));
    EXPECT_NE(no_tex.find("env_notex.xml:1"), std::string::npos) << no_tex;
    EXPECT_NE(no_tex.find("no <texture> of that name"), std::string::npos) << no_tex;
    const std::string kind = error_of(scene_file("env_kind.xml", with(R"(<environment type="Cubic"/>)")));
    EXPECT_NE(kind.find("expected Spherical or Spectral"), std::string::npos) << kind;
    const std::string nospec = error_of(scene_file("env_nospec.xml", with(R"(<environment type="Spectral"/>)")));
    EXPECT_NE(nospec.find("needs spectrum="), std::string::npos) << nospec;
}

TEST(VirtueliumImport, PathsTryTheWorkingDirectoryThenTheFileAndItsParents) {
    // The scene sits in a sub-folder and names its data relative to the folder above (as the
    // shipped projects name data/... relative to the Virtuelium root), with a backslash.
    const std::string top = scene_file("unused.xml", "<x/>");
    const fs::path sub = fs::path(top).parent_path() / "projects" / "demo";
    fs::create_directories(sub);
    const std::string body =
        std::string(R"(<scenery version="2" spectrum="bands4.xml"><renderer type="SimpleRenderer"/>)") + kCamera +
        R"(<medium name="grey" spectrum="grey50.xml"/><surface><geometry type="OBJ" file="projects\..\tri.obj"/><medium name="grey"/></surface>)" +
        kLamp + "</scenery>";
    std::ofstream(sub / "nested.xml") << body;
    const auto s = import_scene((sub / "nested.xml").string());
    EXPECT_EQ(s.meshes.size(), 2u);
}

// --- materials, cameras and beams mapped onto vitrail's (docs/virtuelium.md, feature table) ----
namespace {

// The one material of the scene of that type (the tests' scenes have one each).
const nlohmann::json& material_of_type(const ImportedScene& s, const std::string& type) {
    const nlohmann::json* found = nullptr;
    for (const auto& [name, m] : s.scene["materials"].items())
        if (m["type"] == type) {
            if (found) throw std::runtime_error("two materials of type " + type);
            found = &m;
        }
    if (!found) throw std::runtime_error("no material of type " + type);
    return *found;
}

std::string one_surface(const std::string& media, const std::string& surface_children,
                        const std::string& renderer = R"(<renderer type="SimpleRenderer"/>)") {
    return scene(media + R"(<surface><geometry type="Sphere" radius="0.5"/>)" + surface_children + "</surface>",
                 renderer);
}

const char* kMedia = R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <medium name="gold" indices="gold_kappa.xml" opaque="1"/>
  <medium name="goldk" indices="gold_k.xml" opaque="1"/>
  <medium name="coat" indices="coat15.xml"/>
  <medium name="glass" indices="glass.xml"/>
  <medium name="km" pigments="km.xml"/>)";

// gold_kappa.xml at the bands: n = 1.5, 0.2, 0.2, 0.2 (the last-interval quirk), k = n kappa.
const char* kGoldNk = "wavelength_nm,n,k\n400,1.5,1.8\n500,0.2,4\n600,0.2,4\n700,0.2,4\n";

}  // namespace

TEST(VirtueliumImport, VarnishedDiffuseMediumAndFresnelLayerOverADiffuseMedium) {
    // spectrum + indices in one medium: Lambert (grey 0.5) under a clear coat of n 1.5.
    const auto s = import_scene(
        scene_file("varnish.xml", one_surface(R"(<medium name="v" spectrum="grey50.xml" indices="coat15.xml"/>)",
                                              R"(<material type="Layered" roughness="0.04"/><medium name="v"/>)")));
    const auto& m = material_of_type(s, "varnished_diffuse");
    EXPECT_DOUBLE_EQ(m["ior"].get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(m["roughness"].get<double>(), 0.2);  // sqrt of the Beckmann slope 0.04
    EXPECT_EQ(file_named(s, m["reflectance"]).text, "wavelength_nm,value\n400,0.5\n500,0.5\n600,0.5\n700,0.5\n");
    // The coat's index is relative to the outside medium (here n = 1.25): 1.5 / 1.25 = 1.2; a
    // Fresnel <layer> over a diffuse medium is the same coat (smooth: no roughness key).
    const auto t = import_scene(scene_file(
        "varnish_layer.xml",
        one_surface(
            std::string(kMedia) + R"(<medium name="default" indices="air125.xml"/>)",
            R"(<material type="Layered"><layer medium="coat" thickness="1e-5"/></material><medium name="grey"/>)")));
    const auto& v = material_of_type(t, "varnished_diffuse");
    EXPECT_NEAR(v["ior"].get<double>(), 1.2, 1e-12);
    EXPECT_FALSE(v.contains("roughness"));
}

// An opaque <layer> hides what lies below it (Map.xml: a 5 mm gold layer, or a grey one, over a
// diffuse ball): the stack ends there, its medium is the inside; what lies above it stays.
TEST(VirtueliumImport, AnOpaqueLayerEndsTheStack) {
    const auto metal = import_scene(scene_file(
        "gold_layer.xml",
        one_surface(kMedia, R"(<material type="Layered"><layer medium="goldk" thickness="5e-3"/></material>)"
                            R"(<medium name="km"/>)")));
    const auto& c = material_of_type(metal, "conductor");
    EXPECT_TRUE(c.contains("material"));
    for (const auto& [name, m] : metal.scene["materials"].items())
        EXPECT_NE(m["type"], "pigment_layer") << name << ": the medium below the gold is hidden";
    const auto grey = import_scene(scene_file(
        "grey_layer.xml",
        one_surface(kMedia, R"(<material type="Layered"><layer medium="coat" thickness="1e-5"/>)"
                            R"(<layer medium="grey" thickness="5e-3"/><layer medium="glass" thickness="1e-3"/>)"
                            R"(</material><medium name="gold"/>)")));
    // The coat over the grey layer: a varnished diffuse of grey 0.5 (the glass and the gold below
    // are hidden).
    const auto& v = material_of_type(grey, "varnished_diffuse");
    EXPECT_DOUBLE_EQ(v["ior"].get<double>(), 1.5);
    EXPECT_EQ(file_named(grey, v["reflectance"]).text, "wavelength_nm,value\n400,0.5\n500,0.5\n600,0.5\n700,0.5\n");
    for (const auto& [name, m] : grey.scene["materials"].items()) EXPECT_NE(m["type"], "conductor") << name;
    EXPECT_FALSE(grey.notes.empty());
}

TEST(VirtueliumImport, DiffuseTransmittanceIsADiffuseTransmissionSheet) {
    // A medium that reflects 0.5 and "transmits" 0.2: Virtuelium divides the transmittance by
    // 1 - reflectance, tau = 0.2 / 0.5 = 0.4.
    const std::string media = R"(<medium name="s" spectrum="grey50.xml" transmittance="t20.xml"/>)";
    auto with_t20 = [](const std::string& path) {
        std::ofstream(fs::path(path).parent_path() / "t20.xml")
            << R"(<material><entry wavelength="350" value="0.2"/><entry wavelength="800" value="0.2"/></material>)";
        return path;
    };
    const char* kSheetCsvR = "wavelength_nm,value\n400,0.5\n500,0.5\n600,0.5\n700,0.5\n";
    const char* kSheetCsvT = "wavelength_nm,value\n400,0.4\n500,0.4\n600,0.4\n700,0.4\n";
    // As one <layer> between default media (DemoOld/DiffuseLayerDemo.xml's separator): both faces alike.
    const std::string layer_xml =
        scene_file("sheet_layer.xml",
                   one_surface(media, R"(<material type="Layered"><layer medium="s" thickness="1e-3"/></material>)"));
    const auto a = import_scene(with_t20(layer_xml));
    const auto& m = material_of_type(a, "diffuse_transmission");
    EXPECT_EQ(file_named(a, m["reflectance"]).text, kSheetCsvR);
    EXPECT_EQ(file_named(a, m["transmittance"]).text, kSheetCsvT);
    for (const auto& n : a.notes) EXPECT_EQ(n.find("inner face"), std::string::npos) << n;
    // As a surface's inside medium: the same sheet; Virtuelium's inner face differs (noted).
    const auto b = import_scene(with_t20(scene_file("sheet_inside.xml", one_surface(media, R"(<medium name="s"/>)"))));
    EXPECT_EQ(file_named(b, material_of_type(b, "diffuse_transmission")["transmittance"]).text, kSheetCsvT);
    EXPECT_TRUE(std::any_of(b.notes.begin(), b.notes.end(),
                            [](const std::string& n) { return n.find("inner face") != std::string::npos; }));
    // Transmittance alone: rho 0.
    const auto c = import_scene(with_t20(scene_file(
        "sheet_t.xml", one_surface(R"(<medium name="s" transmittance="t20.xml"/>)", R"(<medium name="s"/>)"))));
    EXPECT_EQ(file_named(c, material_of_type(c, "diffuse_transmission")["reflectance"]).text,
              "wavelength_nm,value\n400,0\n500,0\n600,0\n700,0\n");
    // opaque="1": Virtuelium clears T, a diffuse reflector; rough: Oren-Nayar reflection only (noted).
    const auto d = import_scene(with_t20(
        scene_file("sheet_opaque.xml",
                   one_surface(R"(<medium name="s" spectrum="grey50.xml" transmittance="t20.xml" opaque="1"/>)",
                               R"(<medium name="s"/>)"))));
    EXPECT_EQ(file_named(d, d.scene["materials"]["s"]["reflectance"]).text, kSheetCsvR);
    EXPECT_EQ(d.scene["materials"]["s"]["type"], "diffuse");
    const auto e = import_scene(with_t20(scene_file(
        "sheet_rough.xml",
        one_surface(media,
                    R"(<material type="Layered" roughness="0.3"><layer medium="s" thickness="1e-3"/></material>)"))));
    EXPECT_NEAR(material_of_type(e, "rough_diffuse")["sigma_deg"].get<double>(), 0.3 * 180 / kPiD, 1e-9);
    // rho + tau > 1 after Virtuelium's division: 0.5 + 0.5 / 0.5 = 1.5, one line naming the file and line.
    const std::string bad = error_of(scene_file(
        "sheet_bad.xml", one_surface(R"(<medium name="s" spectrum="grey50.xml" transmittance="grey50.xml"/>)",
                                     R"(<medium name="s"/>)")));
    EXPECT_NE(bad.find("sheet_bad.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find("reflectance 0.5 + transmittance 1 at 400 nm exceeds 1"), std::string::npos) << bad;
    // Not mapped: a transmitting layer over another medium.
    EXPECT_NE(
        error_of(
            with_t20(scene_file(
                "sheet_over.xml",
                one_surface(
                    media + R"(<medium name="g" spectrum="grey50.xml"/>)",
                    R"(<material type="Layered"><layer medium="s" thickness="1e-3"/></material><medium name="g"/>)"))))
            .find("not supported yet: a diffusely transmitting <layer>"),
        std::string::npos);
}

TEST(VirtueliumImport, TexturedIsALinearTextureOrAnAlphaBlendWithTiledUvs) {
    // alpha off over a diffuse medium: the texture alone, its 8-bit values linear, times amount;
    // tileU 2 in mirror mode: the sphere's u doubled, v unchanged (tileV 1), wrap mirror.
    auto with_png = [](const std::string& path) {
        ImageF img(4, 2, 3);
        for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<float>(i % 3) / 2.0f;
        io::write_png8((fs::path(path).parent_path() / "tex.png").string(), img);
        return path;
    };
    const std::string tex = R"(<texture name="t" file="tex.png"/>)";
    const auto a = import_scene(with_png(scene_file(
        "tex_off.xml",
        one_surface(
            tex + kMedia,
            R"(<material type="Textured" texture="t" amount="0.8" tileU="2" tileV="1" modeU="mirror" modeV="mirror" alpha="off"/><medium name="grey"/>)"))));
    const nlohmann::json* m = nullptr;
    for (const auto& [name, v] : a.scene["materials"].items())
        if (name.rfind("textured_", 0) == 0) m = &v;
    ASSERT_NE(m, nullptr) << a.scene.dump();
    EXPECT_EQ((*m)["type"], "diffuse");
    const auto& r = (*m)["reflectance"];
    EXPECT_EQ(r["encoding"], "linear");
    EXPECT_EQ(r["wrap"], "mirror");
    EXPECT_DOUBLE_EQ(r["scale"].get<double>(), 0.8);
    EXPECT_TRUE(fs::path(r["texture"].get<std::string>()).is_absolute());
    EXPECT_TRUE(std::any_of(a.notes.begin(), a.notes.end(),
                            [](const std::string& n) { return n.find("Jakob & Hanika") != std::string::npos; }));
    // The sphere's uvs: u doubled, v kept (1 - tileV (1 - v) with tileV 1).
    const auto& sphere = a.meshes.begin()->second;
    float max_u = 0;
    for (const Vec2f& uv : sphere.uvs) max_u = std::max(max_u, uv.x);
    EXPECT_FLOAT_EQ(max_u, 2.0f);
    // alpha on over the varnish: a blend of the child (1 - a) and the texture (a = its red channel).
    const auto b = import_scene(with_png(scene_file(
        "tex_on.xml",
        one_surface(
            tex + R"(<medium name="v" spectrum="grey50.xml" indices="coat15.xml"/>)",
            R"(<material type="Textured" texture="t" modeU="repeat" modeV="repeat" alpha="on"/><medium name="v"/>)"))));
    const auto& blend = material_of_type(b, "blend");
    EXPECT_EQ(blend["a"]["type"], "varnished_diffuse");
    EXPECT_EQ(blend["b"]["type"], "diffuse");
    EXPECT_EQ(blend["weight"]["channel"], "r");
    EXPECT_EQ(blend["weight"]["wrap"], "repeat");
    EXPECT_TRUE(std::any_of(b.notes.begin(), b.notes.end(),
                            [](const std::string& n) { return n.find("only the child's diffuse part") != std::string::npos; }));
    // Mode off with tiling above 1: u' = tileU u as it is, clamped to the edge texel beyond 1
    // (Virtuelium's Image::getPixel); alpha off over a metal: the texture alone, noted.
    const auto c = import_scene(with_png(scene_file(
        "tex_clamp.xml",
        one_surface(tex + R"(<medium name="c" indices="gold_kappa.xml" opaque="1"/>)",
                    R"(<material type="Textured" texture="t" tileU="2" tileV="2" modeU="repeat"/><medium name="c"/>)"))));
    const nlohmann::json* cm = nullptr;
    for (const auto& [name, v] : c.scene["materials"].items())
        if (name.rfind("textured_", 0) == 0) cm = &v;
    ASSERT_NE(cm, nullptr) << c.scene.dump();
    EXPECT_EQ((*cm)["type"], "diffuse");
    EXPECT_EQ((*cm)["reflectance"]["wrap"], nlohmann::json::array({"repeat", "clamp"}));
    EXPECT_TRUE(std::any_of(c.notes.begin(), c.notes.end(),
                            [](const std::string& n) { return n.find("alpha=\"off\" over a 'conductor'") != std::string::npos; }));
    // Errors: an undeclared texture, a <texture> without its file, a missing image: file:line.
    EXPECT_NE(
        error_of(scene_file("tex_undeclared.xml",
                            one_surface(kMedia, R"(<material type="Textured" texture="nope"/><medium name="grey"/>)")))
            .find("texture 'nope' is not declared"),
        std::string::npos);
    EXPECT_NE(error_of(scene_file("tex_nofile.xml", scene(R"(<texture name="t"/>)"))).find("tex_nofile.xml:"),
              std::string::npos);
    EXPECT_NE(error_of(scene_file("tex_missing.xml", scene(R"(<texture name="t" file="none.png"/>)")))
                  .find("none.png\": file not found"),
              std::string::npos);
}

TEST(VirtueliumImport, MetalWardIsAnAnisotropicConductorOfWardsSlopes) {
    const auto s = import_scene(scene_file(
        "ward.xml",
        one_surface(kMedia,
                    R"(<material type="MetalW" tangent="0.1" bitangent="0.3"><metal name="gold"/></material>)")));
    const auto& m = material_of_type(s, "anisotropic_conductor");
    // Ward's alpha_x, alpha_y are the same numbers in vitrail's ward_alpha_x/y (no sqrt, unlike MetalB).
    EXPECT_DOUBLE_EQ(m["ward_alpha_x"].get<double>(), 0.1);
    EXPECT_DOUBLE_EQ(m["ward_alpha_y"].get<double>(), 0.3);
    EXPECT_FALSE(m.contains("roughness"));
    EXPECT_EQ(file_named(s, m["material"]).text, kGoldNk);
    const std::string bad = error_of(
        scene_file("ward_bad.xml",
                   one_surface(kMedia, R"(<material type="MetalW" tangent="1.5"><metal name="gold"/></material>)")));
    EXPECT_NE(bad.find("ward_bad.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find("tangent and bitangent"), std::string::npos) << bad;
}

TEST(VirtueliumImport, AlloyMixesTwoMetalsByCoef) {
    const auto s = import_scene(scene_file(
        "alloy.xml",
        one_surface(
            std::string(kMedia) + R"(<medium name="default" indices="air125.xml"/>)",
            R"(<material type="Alloy" roughness="0.09"><metal name="gold" coef="0.3"/><metal name="goldk" coef="0.7"/></material>)")));
    const auto& m = material_of_type(s, "alloy");
    EXPECT_EQ(m["mixing"], "linear");
    EXPECT_DOUBLE_EQ(m["roughness"].get<double>(), 0.3);
    ASSERT_EQ(m["metals"].size(), 2u);
    EXPECT_DOUBLE_EQ(m["metals"][0]["fraction"].get<double>(), 0.3);
    EXPECT_DOUBLE_EQ(m["metals"][1]["fraction"].get<double>(), 0.7);
    // Each metal relative to the outside index 1.25 (dividing both permittivities by 1.25^2
    // commutes with the linear mix): 1.5/1.25 = 1.2, 1.8/1.25 = 1.44.
    EXPECT_EQ(file_named(s, m["metals"][0]["material"]).text,
              "wavelength_nm,n,k\n400,1.2,1.44\n500,0.16,3.2\n600,0.16,3.2\n700,0.16,3.2\n");
    const std::string bad = error_of(scene_file(
        "alloy_bad.xml",
        one_surface(
            kMedia,
            R"(<material type="Alloy"><metal name="gold" coef="0.3"/><metal name="goldk" coef="0.6"/></material>)")));
    EXPECT_NE(bad.find("alloy_bad.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find("sum to 0.9"), std::string::npos) << bad;
}

TEST(VirtueliumImport, BlendedNestsBlendsByFactorAndFillsWithBlack) {
    const auto s = import_scene(scene_file("blend.xml", one_surface(kMedia, R"(<material type="Blended">
      <material factor="0.25" type="Layered"/>
      <material factor="0.75" type="MetalB" roughness="0.04"><metal name="gold"/></material>
    </material><medium name="grey"/>)")));
    const auto& m = material_of_type(s, "blend");
    EXPECT_EQ(m["a"]["type"], "diffuse");    // the first child: Layered over the grey medium
    EXPECT_EQ(m["b"]["type"], "conductor");  // the second: MetalB
    EXPECT_DOUBLE_EQ(m["b"]["roughness"].get<double>(), 0.2);
    EXPECT_DOUBLE_EQ(m["weight"].get<double>(), 0.75);  // f_2 / (f_1 + f_2)
    // Three children: the third over the blend of the first two, weight f_3 / (f_1 + f_2 + f_3);
    // factors summing to 0.8: the rest (0.2) is black.
    const auto t = import_scene(scene_file("blend3.xml", one_surface(kMedia, R"(<material type="Blended">
      <material factor="0.2" type="Layered"/>
      <material factor="0.2" type="Layered" roughness="0.5"/>
      <material factor="0.4" type="MetalB"><metal name="gold"/></material>
    </material><medium name="grey"/>)")));
    const auto& b = material_of_type(t, "blend");
    EXPECT_EQ(b["a"], (nlohmann::json{{"type", "diffuse"}, {"reflectance", 0}}));
    EXPECT_DOUBLE_EQ(b["weight"].get<double>(), 0.8);
    EXPECT_DOUBLE_EQ(b["b"]["weight"].get<double>(), 0.5);  // 0.4 / 0.8
    EXPECT_EQ(b["b"]["b"]["type"], "conductor");
    EXPECT_DOUBLE_EQ(b["b"]["a"]["weight"].get<double>(), 0.5);  // 0.2 / 0.4
    EXPECT_EQ(b["b"]["a"]["a"]["type"], "diffuse");
    EXPECT_EQ(b["b"]["a"]["b"]["type"], "rough_diffuse");
    const std::string over = error_of(scene_file(
        "blend_bad.xml",
        one_surface(
            kMedia,
            R"(<material type="Blended"><material factor="0.7" type="Layered"/><material factor="0.7" type="Layered"/></material><medium name="grey"/>)")));
    EXPECT_NE(over.find("the factors sum to 1.4"), std::string::npos) << over;
    const std::string glass = error_of(scene_file(
        "blend_glass.xml",
        one_surface(
            kMedia,
            R"(<material type="Blended"><material factor="1" type="Layered"/></material><medium name="glass"/>)")));
    EXPECT_NE(glass.find("not supported yet: a blend of a transmitting material"), std::string::npos) << glass;
}

TEST(VirtueliumImport, KubelkaMunkLayersArePigmentLayersOverTheInsideSpectrum) {
    const auto s = import_scene(scene_file("km_scene.xml", one_surface(kMedia, R"(<material type="Layered">
      <layer medium="km" thickness="0.5"/><layer medium="km" thickness="2e-3"/></material><medium name="grey"/>)")));
    const auto& m = material_of_type(s, "pigment_layer");
    ASSERT_EQ(m["layers"].size(), 2u);
    // K and S unchanged from the file's k and s (per metre, with the thickness in metres), outside first.
    EXPECT_EQ(file_named(s, m["layers"][0]["K"]).text, "wavelength_nm,value\n400,1\n500,2\n600,3\n700,4\n");
    EXPECT_EQ(file_named(s, m["layers"][0]["S"]).text, "wavelength_nm,value\n400,10\n500,20\n600,30\n700,40\n");
    EXPECT_DOUBLE_EQ(m["layers"][0]["thickness_m"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(m["layers"][1]["thickness_m"].get<double>(), 2e-3);
    EXPECT_EQ(file_named(s, m["substrate"]).text, "wavelength_nm,value\n400,0.5\n500,0.5\n600,0.5\n700,0.5\n");
    EXPECT_FALSE(m.contains("surface_ior"));  // Virtuelium has no Saunderson correction
    // Over a pigment medium: an opaque last layer (no thickness).
    const auto t = import_scene(scene_file(
        "km_inf.xml",
        one_surface(kMedia,
                    R"(<material type="Layered"><layer medium="km" thickness="0.1"/></material><medium name="km"/>)")));
    const auto& p = material_of_type(t, "pigment_layer");
    ASSERT_EQ(p["layers"].size(), 2u);
    EXPECT_FALSE(p["layers"][1].contains("thickness_m"));
    EXPECT_FALSE(p.contains("substrate"));
}

TEST(VirtueliumImport, FresnelLayerStacksAreLayeredWithVirtueliumsCoherenceRule) {
    // Two 100 nm films over gold: thinner than 4 x 700 nm, so the stack is coherent; absolute
    // indices, the outside's n as outside_ior; roughness sqrt(m) over the opaque base.
    const auto s = import_scene(
        scene_file("stack.xml", one_surface(std::string(kMedia) + R"(<medium name="default" indices="air125.xml"/>)",
                                            R"(<material type="Layered" roughness="0.16">
      <layer medium="coat" thickness="100E-9"/><layer medium="default" thickness="1e-5"/></material><medium name="gold"/>)")));
    const auto& m = material_of_type(s, "layered");
    ASSERT_EQ(m["layers"].size(), 2u);
    EXPECT_DOUBLE_EQ(m["layers"][0]["thickness_m"].get<double>(), 1e-7);
    EXPECT_EQ(m["layers"][0]["coherent"], true);
    EXPECT_EQ(m["layers"][1]["coherent"], true);  // one decision for the whole stack, as Virtuelium
    EXPECT_EQ(file_named(s, m["layers"][0]["material"]).text,
              "wavelength_nm,n,k\n400,1.5,0\n500,1.5,0\n600,1.5,0\n700,1.5,0\n");
    EXPECT_EQ(file_named(s, m["layers"][1]["material"]).text,
              "wavelength_nm,n,k\n400,1.25,0\n500,1.25,0\n600,1.25,0\n700,1.25,0\n");
    EXPECT_EQ(m["base"]["type"], "conductor");
    EXPECT_EQ(file_named(s, m["base"]["material"]).text, kGoldNk);
    EXPECT_DOUBLE_EQ(m["outside_ior"].get<double>(), 1.25);
    EXPECT_DOUBLE_EQ(m["roughness"].get<double>(), 0.4);
    // Every layer at least 4 x 700 nm = 2.8 um thick (here 3 um): incoherent; over glass: a dielectric base,
    // smooth (vitrail's rough stacks need a conductor base), which a note says.
    const auto t =
        import_scene(scene_file("stack_thick.xml", one_surface(kMedia, R"(<material type="Layered" roughness="0.16">
      <layer medium="coat" thickness="3e-6"/></material><medium name="glass"/>)")));
    const auto& g = material_of_type(t, "layered");
    EXPECT_EQ(g["layers"][0]["coherent"], false);
    EXPECT_EQ(g["base"]["type"], "dielectric");
    EXPECT_FALSE(g.contains("roughness"));
    EXPECT_FALSE(g.contains("outside_ior"));
    bool noted = false;
    for (const auto& n : t.notes) noted |= n.find("is smooth in vitrail") != std::string::npos;
    EXPECT_TRUE(noted);
    const std::string mixed = error_of(scene_file(
        "stack_mixed.xml",
        one_surface(
            kMedia,
            R"(<material type="Layered"><layer medium="km" thickness="1e-3"/><layer medium="coat" thickness="1e-6"/></material><medium name="gold"/>)")));
    EXPECT_NE(mixed.find("not supported yet: a <layer> stack mixing"), std::string::npos) << mixed;
    const std::string undeclared = error_of(scene_file(
        "stack_undeclared.xml",
        one_surface(
            kMedia,
            R"(<material type="Layered"><layer medium="nope" thickness="1e-6"/></material><medium name="gold"/>)")));
    EXPECT_NE(undeclared.find("stack_undeclared.xml:"), std::string::npos) << undeclared;
    EXPECT_NE(undeclared.find("medium 'nope' is not declared"), std::string::npos) << undeclared;
}

namespace {
std::string camera_scene(const std::string& geometry, const std::string& renderer) {
    return std::string(R"(<scenery version="2" spectrum="bands4.xml">)") + renderer + R"(
  <camera resx="40" resy="20">)" +
           geometry + R"(
    <colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt"/></camera>
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>)" +
           kLamp + "</scenery>";
}
}  // namespace

TEST(VirtueliumImport, OrthoscopicFishEyeAndPolarCameras) {
    const std::string scaled = R"(<renderer type="SimpleRenderer" scale="0.1"/>)";
    const auto o = import_scene(scene_file(
        "ortho.xml", camera_scene(R"(<geometry type="Orthoscopic" height="2" originx="5" originy="0" originz="1"
      lookatx="0" lookaty="0" lookatz="1" upx="0" upy="0" upz="1"/>)",
                                  scaled)));
    const auto& c = o.scene["camera"];
    EXPECT_EQ(c["type"], "orthographic");
    EXPECT_DOUBLE_EQ(c["view_height_m"].get<double>(), 0.2);  // height in scene units x scale
    EXPECT_EQ(c["eye"], nlohmann::json({5 * 0.1f, 0.0f, 1 * 0.1f}));
    EXPECT_EQ(c["look_at"], nlohmann::json({0.0f, 0.0f, 1 * 0.1f}));
    EXPECT_FALSE(c.contains("fov_deg"));
    EXPECT_FALSE(c.contains("pixel_sampling"));
    EXPECT_FALSE(c.contains("mirror"));
    // FishEye: the full sphere on the disc (180 degrees from the axis at the edge), along +x, z up.
    const auto f = import_scene(scene_file(
        "fish.xml", camera_scene(R"(<geometry type="FishEye" originx="1" originy="2" originz="3"/>)", scaled)));
    EXPECT_EQ(f.scene["camera"]["type"], "fisheye");
    EXPECT_EQ(f.scene["camera"]["fisheye_law"], "virtuelium");  // 360 degrees across the larger side
    EXPECT_EQ(f.scene["camera"]["eye"], nlohmann::json({1 * 0.1f, 2 * 0.1f, 3 * 0.1f}));
    EXPECT_EQ(f.scene["camera"]["look_at"], nlohmann::json({2 * 0.1f, 2 * 0.1f, 3 * 0.1f}));
    EXPECT_EQ(f.scene["camera"]["up"], nlohmann::json({0.0f, 0.0f, 1.0f}));
    EXPECT_EQ(f.scene["camera"]["mirror"], true);  // +y to the right, as Virtuelium draws it
    const auto p = import_scene(scene_file("polar.xml", camera_scene(R"(<geometry type="Polar"/>)", scaled)));
    EXPECT_EQ(p.scene["camera"]["type"], "latlong");
    EXPECT_EQ(p.scene["camera"]["up"], nlohmann::json({0.0f, 0.0f, 1.0f}));
    EXPECT_EQ(p.scene["camera"]["mirror"], true);  // the camera test checks Virtuelium's formula
    // Virtuelium's one ray through the pixel corner, as an import option.
    ImportOptions corner;
    corner.pixel_corner = true;
    const auto q = import_scene(
        scene_file("corner.xml", camera_scene(R"(<geometry type="Perspective" fov="20"/>)", scaled)), corner);
    EXPECT_EQ(q.scene["camera"]["pixel_sampling"], "corner");
    EXPECT_EQ(q.scene["camera"]["fov_deg"], 20.0);
    const std::string bad =
        error_of(scene_file("ortho_bad.xml", camera_scene(R"(<geometry type="Orthoscopic"/>)", scaled)));
    EXPECT_NE(bad.find("ortho_bad.xml:"), std::string::npos) << bad;
    EXPECT_NE(bad.find("height"), std::string::npos) << bad;
}

TEST(VirtueliumImport, DirectionnalIsABeamOfIrradiancePowerOverUTimesV) {
    // P = 100, |u| = 2, |v| = 4 (scene units), s = (1, 2, 3, 4)/10: E_i = P s_i / (|u| |v|).
    const auto s = import_scene(scene_file("beam.xml", scene(R"(
  <medium name="grey" spectrum="grey50.xml"/>
  <surface><geometry type="Sphere" radius="0.5"/><medium name="grey"/></surface>
  <source name="sun"><geometry type="Null"/><source type="Directionnal" spectrum="ramp_lamp.xml" power="100"
     directionx="0" directiony="0" directionz="-2" ox="-1" oy="-2" oz="4" ux="2" vy="4"/></source>)",
                                                             R"(<renderer type="SimpleRenderer" scale="0.5"/>)")));
    ASSERT_EQ(s.scene["lights"].size(), 1u);
    const auto& b = s.scene["lights"][0];
    EXPECT_EQ(b["type"], "beam");
    EXPECT_EQ(b["direction"], nlohmann::json({0.0f, 0.0f, -1.0f}));
    EXPECT_EQ(b["corner"], nlohmann::json({-0.5f, -1.0f, 2.0f}));
    EXPECT_EQ(b["u"], nlohmann::json({1.0f, 0.0f, 0.0f}));
    EXPECT_EQ(b["v"], nlohmann::json({0.0f, 2.0f, 0.0f}));
    EXPECT_EQ(file_named(s, b["irradiance"]).text,
              fmt::format("wavelength_nm,value\n400,{:.9g}\n500,{:.9g}\n600,{:.9g}\n700,{:.9g}\n", 100 * 0.1 / 8.0,
                          100 * 0.2 / 8.0, 100 * 0.3 / 8.0, 100 * 0.4 / 8.0));
    // Edges not orthogonal: the rule is P / (|u| |v|) (the format notes), not P / |u x v|.
    const auto t = import_scene(scene_file("beam_skew.xml", scene(R"(
  <source name="sun"><geometry type="Null"/><source type="Directionnal" spectrum="ramp_lamp.xml" power="100"
     directionz="-1" ux="2" vx="1" vy="1"/></source>)")));
    const double uv = 2 * std::sqrt(2.0);
    EXPECT_EQ(file_named(t, t.scene["lights"][0]["irradiance"]).text,
              fmt::format("wavelength_nm,value\n400,{:.9g}\n500,{:.9g}\n600,{:.9g}\n700,{:.9g}\n", 10 / uv, 20 / uv,
                          30 / uv, 40 / uv));
    const std::string grazing = error_of(scene_file("beam_bad.xml", scene(R"(
  <source name="sun"><geometry type="Null"/><source type="Directionnal" spectrum="ramp_lamp.xml" power="1"
     directionx="1" ux="2" vy="1"/></source>)")));
    EXPECT_NE(grazing.find("beam_bad.xml:"), std::string::npos) << grazing;
    EXPECT_NE(grazing.find("in the rectangle's plane"), std::string::npos) << grazing;
}

TEST(VirtueliumImport, MappedIsAMixWeightedByTheChildrensMaps) {
    // MappedBRDF: f = sum_k f_k f_r,k with f_k child k's map (red channel, nearest texel, edge
    // clamp), unnormalised, for any number of children: vitrail's mix.
    const std::string p3 = scene_file("mapped3.xml", one_surface(kMedia, R"(<material type="Mapped">
      <material type="Layered" map="mask.png"/>
      <material type="MetalB" map="mask.png"><metal name="gold"/></material>
      <material type="MetalB" map="mask2.png" roughness="0.1"><metal name="gold"/></material>
    </material><medium name="grey"/>)"));
    for (const char* f : {"mask.png", "mask2.png"})
        fs::copy_file(test::test_data("virtuelium/mask.png"), fs::path(p3).parent_path() / f,
                      fs::copy_options::overwrite_existing);
    const auto s3 = import_scene(p3);
    const auto& m = material_of_type(s3, "mix");
    const auto& c = m["components"];
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[0]["material"]["type"], "diffuse");
    EXPECT_EQ(c[1]["material"]["type"], "conductor");
    EXPECT_EQ(c[2]["material"]["type"], "conductor");
    EXPECT_GT(c[2]["material"]["roughness"].get<double>(), 0.0);
    for (size_t k = 0; k < 3; ++k) {
        const auto& w = c[k]["weight"];
        const std::string tex = w["texture"];
        EXPECT_TRUE(fs::path(tex).is_absolute()) << tex;
        EXPECT_EQ(fs::path(tex).filename(), k == 2 ? "mask2.png" : "mask.png");
        EXPECT_EQ(w["channel"], "r");  // data, linear: as Virtuelium reads a map
        EXPECT_EQ(w["filter"], "nearest");
        EXPECT_EQ(w["wrap"], "clamp");
    }
    const std::string one = error_of(scene_file(
        "mapped1.xml", one_surface(kMedia, R"(<material type="Mapped"><material type="Layered" map="mask.png"/></material><medium name="grey"/>)")));
    EXPECT_NE(one.find("needs two or more child materials"), std::string::npos) << one;
    const std::string nomap = error_of(
        scene_file("mapped_nomap.xml", one_surface(kMedia, R"(<material type="Mapped"><material type="Layered"/>
      <material type="Layered"/></material><medium name="grey"/>)")));
    EXPECT_NE(nomap.find("mapped_nomap.xml:"), std::string::npos) << nomap;
    EXPECT_NE(nomap.find("needs map="), std::string::npos) << nomap;
}

TEST(VirtueliumImport, SpectrumColourHandlerWritesAnMhdriWithAChannelPerBand) {
    // bands4.xml: 400, 500, 600, 700 nm. 4 film bins over 350-750 nm have their centres there.
    const std::string body =
        std::string(R"(<scenery version="2" spectrum="bands4.xml"><renderer type="SimpleRenderer"/>
  <camera><geometry type="Perspective"/><colorhandler type="Spectrum"/></camera>)") +
        kLamp + "</scenery>";
    const auto s = import_scene(scene_file("spectral_out.xml", body));
    EXPECT_EQ(s.render_options, (std::vector<std::string>{"-o", "spectral_out.mhdri", "--bins", "4", "--wavelengths",
                                                          "350,750"}));
}

TEST(VirtueliumImport, SpectrophotometerAveragesTheWholeFrameAtTheBands) {
    // Virtuelium's Spectrophotometer: the image is its nested handler's; its file, the mean
    // spectral radiance over the frame at each band (Spectrophotometer.cpp). vitrail: the nested
    // handler's mapping plus a whole-frame spectrophotometer whose bins are centred on the bands.
    auto body = [](const std::string& handler) {
        return std::string(R"(<scenery version="2" spectrum="bands4.xml"><renderer type="SimpleRenderer"/>
  <camera resx="16" resy="12"><geometry type="Perspective"/>)") +
               handler + "</camera>" + kLamp + "</scenery>";
    };
    const auto cie = import_scene(scene_file(
        "spectro_cie.xml", body(R"(<colorhandler type="Spectrophotometer" resultfile="patch.txt" samples="4">
      <colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt"/></colorhandler>)")));
    EXPECT_EQ(cie.render_options,
              (std::vector<std::string>{"--spectrophotometer", "0:0:16:12", "--spectro-out", "patch.csv",
                                        "--spectro-bins", "4", "--wavelengths", "350,750"}));
    EXPECT_EQ(cie.scene["render"]["tonemap"], "none");  // the nested CIE handler's development
    bool csv_noted = false, samples_noted = false;
    for (const auto& n : cie.notes) {
        csv_noted |= n.find("patch.csv") != std::string::npos && n.find("patch.txt") != std::string::npos;
        samples_noted |= n.find("samples=\"4\"") != std::string::npos;
    }
    EXPECT_TRUE(csv_noted);
    EXPECT_TRUE(samples_noted);
    // Over a Spectrum handler the film's bins are the image's (--bins), shared.
    const auto spec = import_scene(scene_file(
        "spectro_spec.xml", body(R"(<colorhandler type="Spectrophotometer" resultfile="out/s.csv">
      <colorhandler type="Spectrum"/></colorhandler>)")));
    EXPECT_EQ(spec.render_options,
              (std::vector<std::string>{"-o", "spectro_spec.mhdri", "--bins", "4", "--wavelengths", "350,750",
                                        "--spectrophotometer", "0:0:16:12", "--spectro-out", "out/s.csv"}));
    struct Bad {
        const char *handler, *needle;
    };
    for (const Bad& b : {Bad{R"(<colorhandler type="Spectrophotometer" resultfile="r.csv"/>)", "one nested"},
                         Bad{R"(<colorhandler type="Spectrophotometer"><colorhandler type="Spectrum"/></colorhandler>)",
                             "resultfile"},
                         Bad{R"(<colorhandler type="Spectrophotometer" resultfile="r.csv" samples="0">
                                <colorhandler type="Spectrum"/></colorhandler>)",
                             "samples"},
                         Bad{R"(<colorhandler type="Spectrophotometer" resultfile="r.csv">
                                <colorhandler type="Spectrophotometer" resultfile="q.csv">
                                <colorhandler type="Spectrum"/></colorhandler></colorhandler>)",
                             "inside a Spectrophotometer"}}) {
        const std::string e = error_of(scene_file("spectro_bad.xml", body(b.handler)));
        EXPECT_NE(e.find("spectro_bad.xml:"), std::string::npos) << e;
        EXPECT_NE(e.find(b.needle), std::string::npos) << e;
    }
}

// --- named materials, backface, infinite planes ------------------------------------------------

TEST(VirtueliumImport, NamedMaterialsAreReusedByName) {
    // Virtuelium keeps a named material in a library: a later <material> of that name is an
    // instance of it whatever its type and the media around it (V2MaterialParser::create).
    const auto s = import_scene(scene_file("named.xml", scene(std::string(kMedia) + R"(
  <medium name="air" indices="air125.xml"/>
  <surface name="first"><geometry type="Sphere" radius="0.5"/>
    <material name="shiny" type="MetalB" roughness="0.25"><metal name="gold"/></material></surface>
  <surface name="second"><geometry type="Sphere" radius="0.2" centerz="1"/>
    <medium name="air"/><material name="shiny"/></surface>
  <surface name="third"><geometry type="Sphere" radius="0.2" centerz="2"/>
    <material name="shiny" type="Layered" roughness="0.5"/><medium name="grey"/></surface>
  <surface name="mix"><geometry type="Sphere" radius="0.2" centerz="3"/>
    <material type="Blended"><material name="shiny" factor="0.5"/><material factor="0.5" type="Layered"/></material>
    <medium name="grey"/></surface>)")));
    std::map<std::string, std::string> material;
    for (const auto& m : s.scene["meshes"]) material[m["file"].get<std::string>()] = m["material"];
    auto of = [&](const std::string& mesh) {
        for (const auto& [file, m] : s.meshes)
            if (m.name == mesh) return material.at(file);
        throw std::runtime_error("no mesh " + mesh);
    };
    const std::string shiny = of("first");
    EXPECT_EQ(s.scene["materials"][shiny]["type"], "conductor");
    EXPECT_DOUBLE_EQ(s.scene["materials"][shiny]["roughness"].get<double>(), 0.5);
    // The instance keeps the first surface's outside (default, n = 1), not this one's air (1.25):
    // the same vitrail material; a type given with the name changes nothing either.
    EXPECT_EQ(of("second"), shiny);
    EXPECT_EQ(of("third"), shiny);
    // An instance as a Blended child: the conductor is one half of the blend.
    const auto& mix = s.scene["materials"][of("mix")];
    EXPECT_EQ(mix["type"], "blend");
    EXPECT_EQ(mix["a"], s.scene["materials"][shiny]);
    EXPECT_EQ(std::count_if(s.notes.begin(), s.notes.end(),
                            [](const std::string& n) { return n.find("an instance of the material") != std::string::npos; }),
              3);
    // The instance's own attributes are ignored, as by Virtuelium, and said so.
    EXPECT_TRUE(std::any_of(s.notes.begin(), s.notes.end(), [](const std::string& n) {
        return n.find("named.xml:") != std::string::npos && n.find("ignored attributes") != std::string::npos &&
               n.find("roughness") != std::string::npos;
    }));
    // A name with no type and no material of that name before it: file:line, element.
    const std::string err = error_of(scene_file(
        "named_bad.xml", one_surface(kMedia, R"(
<material name="later"/><medium name="grey"/>)")));
    EXPECT_NE(err.find("named_bad.xml:"), std::string::npos) << err;
    EXPECT_NE(err.find("<material>: material 'later' has no type and no material of that name comes before it"),
              std::string::npos)
        << err;
}

TEST(VirtueliumImport, NamedTexturedMaterialTilesTheInstancesSurfaceToo) {
    ImageF img(2, 2, 3);
    const std::string path = scene_file("named_tex.xml", scene(std::string(kMedia) + R"(
  <texture name="t" file="tex.png"/>
  <surface name="a"><geometry type="Sphere" radius="0.5"/>
    <material name="tiled" type="Textured" texture="t" tileU="3" modeU="repeat" modeV="repeat"/><medium name="grey"/></surface>
  <surface name="b"><geometry type="Sphere" radius="0.5" centerz="2"/><material name="tiled"/><medium name="grey"/></surface>
  <surface name="c"><geometry type="Sphere" radius="0.5" centerz="4"/>
    <material type="Textured" texture="t" tileU="2" modeU="repeat" modeV="repeat">
      <material name="tiled"/></material><medium name="grey"/></surface>)"));
    io::write_png8((fs::path(path).parent_path() / "tex.png").string(), img);
    // Surface c's two tilings (2 and the instance's 3) cannot both be its uvs.
    EXPECT_NE(error_of(path).find("two Textured materials of different tiling on one surface"), std::string::npos);
    std::string text;
    {
        std::ifstream in(path);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    text = text.substr(0, text.find("<surface name=\"c\">")) + text.substr(text.find("</surface>", text.find("<surface name=\"c\">")) + 10);
    std::ofstream(path) << text;
    const auto s = import_scene(path);
    for (const char* name : {"a", "b"}) {
        float max_u = 0;
        for (const Vec2f& uv : mesh_named(s, name).uvs) max_u = std::max(max_u, uv.x);
        EXPECT_FLOAT_EQ(max_u, 3.0f) << name;
    }
}

TEST(VirtueliumImport, BackfaceIsBothFacesTheOuterInterface) {
    // Virtuelium's backface="true" turns the shading normal toward the ray (Sphere, Triangle, OBJ):
    // a reflecting material is then the same on both faces, as vitrail's reflecting materials are;
    // the import is the one without backface.
    const std::string surfaces = R"(
  <surface name="tri"><geometry type="Triangle" %B% vertex1x="0" vertex2x="1" vertex3y="1"
      normal1z="1" normal2z="1" normal3z="1"/><medium name="grey"/></surface>
  <surface name="obj"><geometry type="OBJ" file="tri.obj" %B%/><material type="MetalB"><metal name="gold"/></material></surface>
  <surface name="ball"><geometry type="Translate" z="2"><geometry type="Sphere" radius="0.5" %B%/></geometry>
    <medium name="grey"/></surface>)";
    auto with = [&](const std::string& b) {
        std::string t = surfaces;
        for (size_t p; (p = t.find("%B%")) != std::string::npos;) t.replace(p, 3, b);
        return import_scene(scene_file("backface" + std::to_string(b.size()) + ".xml", scene(kMedia + t)));
    };
    const auto plain = with(""), two = with("backface=\"true\"");
    EXPECT_EQ(plain.scene, two.scene);
    ASSERT_EQ(plain.meshes.size(), two.meshes.size());
    for (const auto& [file, m] : plain.meshes) {
        EXPECT_EQ(m.positions, two.meshes.at(file).positions) << file;
        EXPECT_EQ(m.indices, two.meshes.at(file).indices) << file;
    }
    // A Plane ignores it in Virtuelium (its normal is set after the flip): noted.
    const auto p = import_scene(scene_file(
        "backface_plane.xml",
        scene(std::string(kMedia) +
              R"(<surface><geometry type="Plane" finite="1" backface="1" ux="1" vy="1" normalz="1"/><medium name="grey"/></surface>)")));
    EXPECT_TRUE(std::any_of(p.notes.begin(), p.notes.end(),
                            [](const std::string& n) { return n.find("no effect on a Plane") != std::string::npos; }));
    // A transmitting material would be entered from both sides: refused, naming the surface's
    // line and the geometry's; likewise under a NormalMap (whose normal replaces the flip).
    const std::string glass = error_of(scene_file("backface_glass.xml", scene(std::string(kMedia) + R"(
  <surface>
    <geometry type="Sphere" radius="0.5" backface="TRUE"/><medium name="glass"/></surface>)")));
    EXPECT_NE(glass.find("not supported yet: backface=\"true\" (line 14) on a surface of the transmitting material "
                         "'dielectric'"),
              std::string::npos)
        << glass;
    EXPECT_NE(glass.find("backface_glass.xml:13"), std::string::npos) << glass;
    const std::string nmap = error_of(scene_file("backface_nmap.xml", scene(std::string(kMedia) + R"(
  <surface><geometry type="NormalMap" map="tri.obj" global="true"><geometry type="Sphere" radius="0.5" backface="1"/></geometry>
    <medium name="grey"/></surface>)")));
    EXPECT_NE(nmap.find("under a NormalMap"), std::string::npos) << nmap;
    // "false" and any other value than Virtuelium's true spellings are no backface.
    EXPECT_NO_THROW(import_scene(scene_file("backface_no.xml", scene(std::string(kMedia) + R"(
  <surface><geometry type="Sphere" radius="0.5" backface="yes"/><medium name="glass"/></surface>)"))));
}

TEST(VirtueliumImport, InfinitePlaneCoversTheSceneWithAThousandfoldMargin) {
    // An infinite Plane: the plane's parallelogram (of its own u, v) containing every point of it
    // within 1000 R of the point nearest the centre of the rest of the scene, R that scene's
    // half-diagonal; uvs Virtuelium's (OM.u/|u|^2, OM.v/|v|^2).
    const auto s = import_scene(scene_file("infinite.xml", scene(std::string(kMedia) + R"(
  <surface name="ball"><geometry type="Sphere" radius="0.5" centerx="0" centery="0" centerz="0.5"/><medium name="grey"/></surface>
  <surface name="floor"><geometry type="Plane" originx="1" originy="2" ux="2" vx="1" vy="1" normalz="1"/>
    <medium name="grey"/></surface>
  <surface name="wall"><geometry type="Translate" x="-3"><geometry type="Rotate" axis="y" angle="90">
    <geometry type="Plane" ux="1" vy="1" normalz="1" finite="false"/></geometry></geometry>
    <medium name="grey"/></surface>)")));
    const auto& floor = mesh_named(s, "floor");
    ASSERT_EQ(floor.triangle_count(), 2u);
    ASSERT_EQ(floor.positions.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        const Vec3f p = floor.positions[i];
        EXPECT_EQ(p.z, 0.0f);
        EXPECT_EQ(floor.normals[i], (Vec3f{0, 0, 1}));
        // OM = (x - 1, y - 2); u = (2, 0), v = (1, 1): s = OM.u/4, t = OM.v/2.
        const double ox = p.x - 1.0, oy = p.y - 2.0;
        EXPECT_NEAR(floor.uvs[i].x, ox * 2 / 4, 1e-3 * std::abs(ox) + 1e-3);
        EXPECT_NEAR(floor.uvs[i].y, (ox + oy) / 2, 1e-3 * (std::abs(ox) + std::abs(oy)) + 1e-3);
    }
    EXPECT_GT(winding_normal(floor, 0).z, 0);  // wound to its normal
    // The rest of the scene: the ball, the lamp (z up to 2), the camera at (3, 0, 1): centre
    // (0.5, 0, 1), half-diagonal R = |(3.5, 1, 2)| / 2... the floor reaches 1000 R from (0.5, 0).
    Bounds3f rest;
    rest.extend(mesh_named(s, "ball").bounds());
    rest.extend(Vec3f{3, 0, 1});
    rest.extend(Vec3f{-0.1f, -0.1f, 2});
    rest.extend(Vec3f{0.1f, 0.1f, 2});
    const float r = 0.5f * length(rest.diagonal());
    const Bounds3f fb = floor.bounds();
    const Vec3f c = rest.center();
    // The parallelogram holds the disc of radius 1000 R about (c.x, c.y): its inscribed circle.
    for (float dir : {0.0f, 0.7f, 1.6f, 2.5f, 3.9f, 5.2f}) {
        const float x = c.x + 999.0f * r * std::cos(dir), y = c.y + 999.0f * r * std::sin(dir);
        // Point in the parallelogram p0 + a U + b V, a, b in [0, 1].
        const Vec3f p0 = floor.positions[0], U = floor.positions[1] - p0, V = floor.positions[3] - p0;
        const float det = U.x * V.y - U.y * V.x;
        const float a = ((x - p0.x) * V.y - (y - p0.y) * V.x) / det, b = (U.x * (y - p0.y) - U.y * (x - p0.x)) / det;
        EXPECT_TRUE(a > 0 && a < 1 && b > 0 && b < 1) << dir << ": " << a << ", " << b;
    }
    EXPECT_LT(fb.hi.x - fb.lo.x, 6000 * r);  // and not much more
    // The wall: the plane z = 0 rotated 90 degrees about y (normal +x) and moved to x = -3.
    const auto& wall = mesh_named(s, "wall");
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR(wall.positions[i].x, -3, 1e-3);
        EXPECT_NEAR(wall.normals[i].x, 1, 1e-6);
    }
    EXPECT_GT(wall.bounds().hi.z - wall.bounds().lo.z, 1900 * r);
    // Bad input stays bad: no area.
    EXPECT_NE(error_of(scene_file("infinite_bad.xml", scene(std::string(kMedia) + R"(
  <surface><geometry type="Plane" ux="1" vx="2" normalz="1"/><medium name="grey"/></surface>)")))
                  .find("infinite_bad.xml:13: <geometry>: u and v span no area"),
              std::string::npos);
}

TEST(VirtueliumImport, TexturedModesPerAxisAreThePerAxisWrap) {
    // Virtuelium's TextureBRDF wraps u by modeU and v by modeV: the texture's "wrap": [u, v]
    // (off -> clamp, where the uvs stay in [0, 1]); equal modes stay one name.
    const std::string path = scene_file("axes.xml", scene(std::string(kMedia) + R"(
  <texture name="t" file="tex.png"/>
  <surface name="a"><geometry type="Sphere" radius="0.5"/>
    <material type="Textured" texture="t" tileU="2" tileV="3" modeU="mirror" modeV="repeat" alpha="on"/><medium name="grey"/></surface>
  <surface name="b"><geometry type="Sphere" radius="0.5" centerz="2"/>
    <material type="Textured" texture="t" tileV="3" modeV="mirror"/><medium name="grey"/></surface>)"));
    io::write_png8((fs::path(path).parent_path() / "tex.png").string(), ImageF(2, 2, 3));
    const auto s = import_scene(path);
    std::vector<nlohmann::json> wraps;
    for (const auto& [name, m] : s.scene["materials"].items()) {
        if (m["type"] == "blend") {
            wraps.push_back(m["b"]["reflectance"]["wrap"]);
            EXPECT_EQ(m["weight"]["wrap"], m["b"]["reflectance"]["wrap"]);
        } else if (name.rfind("textured_", 0) == 0) {
            wraps.push_back(m["reflectance"]["wrap"]);
        }
    }
    ASSERT_EQ(wraps.size(), 2u) << s.scene["materials"].dump();
    std::sort(wraps.begin(), wraps.end());
    EXPECT_EQ(wraps[0], nlohmann::json({"clamp", "mirror"}));
    EXPECT_EQ(wraps[1], nlohmann::json({"mirror", "repeat"}));
    // The uvs are tiled per axis: u' = 2 u, v' = 1 - 3 (1 - v) on the sphere.
    float lo_v = 1, hi_u = 0;
    for (const Vec2f& uv : mesh_named(s, "a").uvs) lo_v = std::min(lo_v, uv.y), hi_u = std::max(hi_u, uv.x);
    EXPECT_FLOAT_EQ(hi_u, 2.0f);
    EXPECT_FLOAT_EQ(lo_v, -2.0f);
}

TEST(VirtueliumImport, Mesh3IsReadAsVirtueliumReadsIt) {
    // Header, overall box, 4 vertices with normals (+z), two boxes of one face each (0-based
    // indices, a face normal); the second face is wound against its vertex normals.
    const std::string mesh = "4 2 2\n0 0 0 1 1 0\n"
                             "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 2\n"
                             "1 0 0 0 1 1 0\n0 1 2 0 0 1\n"
                             "1 0 0 0 1 1 0\n1 2 3 0 0 -1\n";
    const std::string path = scene_file("mesh3.xml", scene(std::string(kMedia) + R"(
  <surface name="m3"><geometry type="Mesh3" file="quad.m3"/><medium name="grey"/></surface>)"));
    const fs::path dir = fs::path(path).parent_path();
    std::ofstream(dir / "quad.m3") << mesh;
    const auto s = import_scene(path);
    const auto& m = mesh_named(s, "m3");
    ASSERT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(m.positions[4], (Vec3f{0, 1, 0}));
    EXPECT_EQ(m.normals[5], (Vec3f{0, 0, 1}));  // normalised
    EXPECT_GT(winding_normal(m, 0).z, 0);
    EXPECT_GT(winding_normal(m, 1).z, 0);  // turned to agree with its normals
    // Bad files: one line naming the file and the line.
    struct Case {
        std::string text, needle;
    };
    const std::vector<Case> cases = {
        {"4 2 2\n0 0 0 1 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n1 0 0 0 1 1 0\n0 1 4 0 0 1\n",
         "quad.m3:8: vertex index 4 out of range (0..3)"},
        {"4 2 1\n0 0 0 1 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n1 0 0 0 1 1 0\n0 1 2 0 0 1\n",
         "quad.m3:8: the boxes hold 1 faces, the header says 2"},
        {"4 1 1\n0 0 0 1 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n2 0 0 0 1 1 0\n0 1 2 0 0 1\n1 2 3 0 0 1\n",
         "quad.m3:9: more faces in the boxes than the 1 of the header"},
        {"4 1 1\n0 0 0 1 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 x 0 1\n", "quad.m3:5: 'x' is not a finite number"},
        {"4 1 1\n0 0 0 1 1 0\n0 0 0 0 0 1\n1 0 0 0 0 0\n", "quad.m3:4: vertex 1 has a zero normal"},
        {"4 1 1\n0 0 0 1 1 0\n0 0 0 0 0 1\n", "quad.m3:4: the file ends before a vertex"},
        {"4 1.5 1\n", "quad.m3:1: the face count must be a whole number"},
    };
    for (const auto& c : cases) {
        std::ofstream(dir / "quad.m3") << c.text;
        const std::string e = error_of(path);
        EXPECT_NE(e.find(c.needle), std::string::npos) << e;
    }
}
