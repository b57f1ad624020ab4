// Importers (Assimp behind io/mesh_import.h) and material binding in the scene loader.
#include <gtest/gtest.h>

#include "support/paths.h"
#include "support/scenes.h"
#include "vitrail/core/error.h"
#include "vitrail/io/mesh_import.h"

using namespace vitrail;

TEST(Import, ObjWithMaterialsAndADegenerateTriangle) {
    const auto m = io::import_model(test::test_data("models/cube.obj"));
    EXPECT_EQ(m.mesh.triangle_count(), 12u);
    EXPECT_EQ(m.degenerate_triangles, 1u);
    ASSERT_GE(m.materials.size(), 2u);
    bool stone = false, glass = false;
    for (const auto& mat : m.materials) {
        if (mat.name == "red_stone") {
            stone = true;
            EXPECT_NEAR(mat.diffuse_rgb[0], 0.7f, 1e-6f);
        }
        if (mat.name == "window_glass") {
            glass = true;
            EXPECT_NEAR(mat.opacity, 0.2f, 1e-6f);
        }
    }
    EXPECT_TRUE(stone && glass);
    EXPECT_EQ(m.mesh.uvs.size(), m.mesh.positions.size());
    const Bounds3f b = m.mesh.bounds();
    EXPECT_EQ(b.lo, (Vec3f{0, 0, 0}));
    EXPECT_EQ(b.hi, (Vec3f{1, 1, 1}));
}

TEST(Import, Ply) {
    const auto m = io::import_model(test::test_data("models/tri.ply"));
    EXPECT_EQ(m.mesh.triangle_count(), 2u);
    EXPECT_EQ(m.mesh.bounds().hi, (Vec3f{2, 3, 0}));
}

TEST(Import, GltfAppliesNodeTransform) {
    const auto m = io::import_model(test::test_data("models/quad.gltf"));
    EXPECT_EQ(m.mesh.triangle_count(), 2u);
    EXPECT_FLOAT_EQ(m.mesh.bounds().lo.z, 5.0f);
    EXPECT_EQ(m.mesh.material_names.at(m.mesh.material[0]), "gilded");
}

TEST(Import, MissingAndBrokenFiles) {
    EXPECT_THROW(io::import_model(test::test_data("models/nope.obj")), InputError);
    const std::string junk = test::write_temp("junk.ply", "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n");
    EXPECT_THROW(io::import_model(junk), InputError);
    const std::string empty = test::write_temp("empty.obj", "# nothing\nv 0 0 0\n");
    EXPECT_THROW(io::import_model(empty), InputError);
}

TEST(Import, MalformedMeshesAreInputErrorsNamingTheFile) {
    auto expect = [](const std::string& path, const std::string& needle) {
        try {
            io::import_model(path);
            ADD_FAILURE() << "no error for " << path;
        } catch (const InputError& e) {
            const std::string what = e.what();
            EXPECT_EQ(what.rfind(path, 0), 0u) << what;
            EXPECT_NE(what.find(needle), std::string::npos) << what;
        }
    };
    // PLY through the strict reader: out of range, negative, counts beyond the file.
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    expect(test::write_temp("oor.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "vertex index 3");
    expect(test::write_temp("negi.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"), "vertex index -1");
    expect(test::write_temp("short.ply", head + "0 0 0\n"), "bytes after the header");
    // OBJ through Assimp, checked: an index beyond the vertices, a non-finite vertex.
    expect(test::write_temp("nanv.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "");
    // A .glb whose chunk claims more bytes than the file: refused before Assimp.
    std::string glb = "glTF";
    for (uint32_t w : {2u, 28u, 0x7FFFFFF0u, 0x4E4F534Au}) glb.append(reinterpret_cast<const char*>(&w), 4);
    glb += "{}      ";
    expect(test::write_temp("huge_chunk.glb", glb), "GLB chunk 0 declares 2147483632 bytes");
    // glTF JSON that is not JSON (invalid UTF-8 in a key, unbalanced braces: Assimp's reader
    // overran its buffer on it) is refused before Assimp, in a .gltf and in a .glb's JSON chunk.
    const std::string bad_json = "{\n \"asset\xcd\xcd\": {\n{{";
    expect(test::write_temp("bad_utf8.gltf", bad_json), "the glTF file is not valid JSON (at byte");
    std::string glb2 = "glTF";
    const uint32_t n = static_cast<uint32_t>(bad_json.size());
    for (uint32_t w : {2u, 20u + n, n, 0x4E4F534Au}) glb2.append(reinterpret_cast<const char*>(&w), 4);
    glb2 += bad_json;
    expect(test::write_temp("bad_json_chunk.glb", glb2), "the GLB's JSON chunk is not valid JSON");
    // Valid JSON whose number overflows a double (nlohmann-json's out_of_range, not a parse error).
    expect(test::write_temp("overflow.gltf", "{\"asset\": {\"version\": 1e99999}}"),
           "the glTF file holds a number beyond the range of a double");
    expect(test::write_temp("model.unknownext", "x"), "unsupported mesh file type");
    expect(test::temp_dir(), "a directory");
}

TEST(Import, PlyWithNormalsUvsAndAQuadAsAssimpWouldTriangulate) {
    const std::string p = test::write_temp(
        "quad_nuv.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n4 0 1 2 3\n");
    const auto m = io::import_model(p);
    EXPECT_EQ(m.mesh.triangle_count(), 2u);
    EXPECT_EQ(m.mesh.normals.size(), 4u);
    EXPECT_EQ(m.mesh.uvs.size(), 4u);
    EXPECT_EQ(m.mesh.material_names, std::vector<std::string>{"default"});
    EXPECT_EQ(m.mesh.uvs[2].x, 1.0f);
}

TEST(SceneLoader, BindsMeshMaterialsByNameWithOverridesAndDefaults) {
    Json j;
    j["camera"] = {{"eye", {3, -3, 2}}, {"look_at", {0.5, 0.5, 0.5}}, {"width", 8}, {"height", 8}};
    j["materials"] = {{"red_stone", {{"type", "diffuse"}, {"reflectance", 0.3}}},
                      {"clear", {{"type", "thin_glass"}, {"transmittance", 0.8}}}};
    j["meshes"] =
        Json::array({{{"file", test::test_data("models/cube.obj")}, {"materials", {{"window_glass", "clear"}}}}});
    const auto s = scene::load_scene_json(j, "t.json", ".");
    ASSERT_EQ(s.materials.size(), 2u) << "only the scene's two materials are used";
    EXPECT_EQ(s.stats.triangles, 12u);
    EXPECT_EQ(s.stats.degenerate_skipped, 1u);
    // Without the override, window_glass gets a default: glass (d 0.2), a thin sheet.
    j["meshes"][0].erase("materials");
    const auto s2 = scene::load_scene_json(j, "t.json", ".");
    bool default_glass = false;
    for (const auto& m : s2.materials) default_glass |= m.name == "window_glass" && m.passes_shadow_rays();
    EXPECT_TRUE(default_glass);
}

TEST(SceneLoader, BadInputNamesTheField) {
    Json base;
    base["camera"] = {{"eye", {3, -3, 2}}, {"look_at", {0, 0, 0}}, {"width", 8}, {"height", 8}};
    base["materials"] = {{"stone", {{"type", "diffuse"}, {"reflectance", 0.3}}}};
    base["meshes"] = Json::array({{{"file", "plane"}, {"material", "stone"}}});
    scene::MeshMap m;
    m["plane"] = test::quad_mesh({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, "x");
    auto expect = [&](Json j, const std::string& needle) {
        try {
            test::scene_from(j, m);
            ADD_FAILURE() << "no error, expected " << needle;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    {
        Json j = base;
        j["camra"] = 1;
        expect(j, "did you mean 'camera'");
    }
    {
        Json j = base;
        j["meshes"][0]["material"] = "stome";
        expect(j, "unknown material 'stome' (did you mean 'stone'?)");
    }
    {
        Json j = base;
        j["materials"]["stone"]["reflectance"] = -0.5;
        expect(j, "/materials/stone/reflectance");
    }
    {
        Json j = base;
        j["materials"]["stone"]["reflectance"] = 1.5;
        expect(j, "[0, 1]");
    }
    {
        Json j = base;
        j["camera"]["width"] = 1000000;
        expect(j, "/camera/width");
    }
    {
        Json j = base;
        j["camera"]["look_at"] = {3, -3, 2};
        expect(j, "eye and look_at coincide");
    }
    {
        Json j = base;
        j["render"] = {{"spp", 0}};
        expect(j, "/render/spp");
    }
    {
        Json j = base;
        j["render"] = {{"integrator", "magic"}};
        expect(j, "unknown integrator 'magic'");
    }
    {
        Json j = base;
        j["render"] = {{"observer", 5}};
        expect(j, "/render/observer");
    }
    {
        Json j = base;
        j["meshes"][0]["file"] = "missing.obj";
        expect(j, "not found");
    }
    {
        Json j = base;
        j["lights"] = Json::array({{{"type", "sun"}, {"direction", {0, 0, 1}}, {"irradiance", "nope.csv"}}});
        expect(j, "/lights/0/irradiance");
    }
    {
        Json j = base;
        j["lights"] = Json::array({{{"type", "laser"}}});
        expect(j, "unknown light type 'laser'");
    }
}
