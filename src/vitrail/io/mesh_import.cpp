#include "vitrail/io/mesh_import.h"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/io/ply_reader.h"

namespace vitrail::io {

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

uint32_t le32(const unsigned char* b) {
    return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

// A glTF's JSON (a .gltf file, a .glb's JSON chunk) must be strict JSON, UTF-8 (glTF 2.0
// specification, section 3.2): Assimp's glTF readers overran their buffer (ASan: strlen) on a
// mutated .gltf with invalid UTF-8 in a key and unbalanced braces (fuzz/corpus/mesh_gltf/
// bad_utf8_key.gltf). Checked by nlohmann-json before Assimp sees the file.
void check_gltf_json(const std::string& path, const std::string& text, const char* what) {
    try {
        (void)nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        input_error("{}: {} is not valid JSON (at byte {})", path, what, e.byte);
    } catch (const nlohmann::json::exception&) {
        // out_of_range 406: a number beyond a double (fuzz/corpus/mesh_gltf/number_overflow.gltf).
        input_error("{}: {} holds a number beyond the range of a double", path, what);
    }
}

std::string read_bytes(const std::string& path, uint64_t offset, uint64_t n) {
    std::ifstream in(path, std::ios::binary);
    std::string s(n, '\0');
    if (!in.seekg(static_cast<std::streamoff>(offset)) || !in.read(s.data(), static_cast<std::streamsize>(n)))
        input_error("{}: cannot read {} bytes at offset {}", path, n, offset);
    return s;
}

// glTF 2.0 binary container (Khronos glTF 2.0 specification, section 4.4 "GLB File Format"):
// a 12-byte header (magic, version, length), then chunks (length, type, data). Every length is
// checked against the file size before Assimp sees the file, and the JSON chunk is strict JSON.
void check_glb(const std::string& path, uint64_t size) {
    std::ifstream in(path, std::ios::binary);
    unsigned char h[12];
    if (size < 12 || !in.read(reinterpret_cast<char*>(h), 12))
        input_error("{}: GLB file shorter than its 12-byte header", path);
    if (std::memcmp(h, "glTF", 4) != 0) input_error("{}: not a GLB file (no 'glTF' magic)", path);
    if (le32(h + 4) != 2) input_error("{}: GLB version {} (only 2 is supported)", path, le32(h + 4));
    const uint64_t total = le32(h + 8);
    if (total > size) input_error("{}: GLB header declares {} bytes, the file has {} (truncated?)", path, total, size);
    uint64_t at = 12;
    int chunk = 0;
    while (at < total) {
        unsigned char c[8];
        if (total - at < 8 || !in.seekg(static_cast<std::streamoff>(at)) || !in.read(reinterpret_cast<char*>(c), 8))
            input_error("{}: GLB chunk {} header runs past the end of the file", path, chunk);
        const uint64_t len = le32(c);
        if (len > total - at - 8)
            input_error("{}: GLB chunk {} declares {} bytes, more than the {} left in the file", path, chunk, len,
                        total - at - 8);
        if (chunk == 0) {
            if (le32(c + 4) != 0x4E4F534Au) input_error("{}: the first GLB chunk is not JSON", path);
            if (len > kMaxTextFileBytes)
                input_error("{}: the GLB's JSON chunk is {} bytes (at most {})", path, len, kMaxTextFileBytes);
            check_gltf_json(path, read_bytes(path, at + 8, len), "the GLB's JSON chunk");
        }
        at += 8 + len;
        ++chunk;
    }
    if (chunk == 0) input_error("{}: GLB file has no chunks", path);
}

bool finite3(const aiVector3D& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// What Assimp returned, checked before use: index ranges and finite values.
void check_assimp_scene(const aiScene* s, const std::string& path) {
    for (unsigned i = 0; i < s->mNumMeshes; ++i) {
        const aiMesh* am = s->mMeshes[i];
        if (!am || (am->mNumVertices > 0 && !am->mVertices)) input_error("{}: mesh {} has no vertex array", path, i);
        for (unsigned v = 0; v < am->mNumVertices; ++v) {
            if (!finite3(am->mVertices[v])) input_error("{}: mesh {} vertex {} is not finite", path, i, v);
            if (am->HasNormals() && !finite3(am->mNormals[v]))
                input_error("{}: mesh {} normal {} is not finite", path, i, v);
            if (am->HasTextureCoords(0) && !finite3(am->mTextureCoords[0][v]))
                input_error("{}: mesh {} texture coordinate {} is not finite", path, i, v);
        }
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
            const aiFace& face = am->mFaces[f];
            if (face.mNumIndices > 0 && !face.mIndices) input_error("{}: mesh {} face {} has no indices", path, i, f);
            for (unsigned k = 0; k < face.mNumIndices; ++k)
                if (face.mIndices[k] >= am->mNumVertices)
                    input_error("{}: mesh {} face {}: vertex index {} is outside [0, {})", path, i, f, face.mIndices[k],
                                am->mNumVertices);
        }
    }
}

// Drops zero-area and non-finite triangles of `m` (counted in model.degenerate_triangles).
void append_triangle(ImportedModel& model, uint32_t a, uint32_t b, uint32_t c, uint32_t mat) {
    auto& out = model.mesh;
    const Vec3f pa = out.positions[a], pb = out.positions[b], pc = out.positions[c];
    const Vec3f n = cross(pb - pa, pc - pa);
    const float area2 = length(n);
    if (!(area2 > 0.0f) || !std::isfinite(area2)) {
        ++model.degenerate_triangles;
        return;
    }
    out.indices.insert(out.indices.end(), {a, b, c});
    out.material.push_back(mat);
}

ImportedModel import_ply(const std::string& path) {
    PlyMesh ply = read_ply(path);
    ImportedModel model;
    ImportedMaterial fallback;
    fallback.name = "default";
    model.materials.push_back(fallback);
    auto& out = model.mesh;
    out.name = std::filesystem::path(path).stem().string();
    out.material_names.push_back("default");
    out.positions = std::move(ply.mesh.positions);
    out.normals = std::move(ply.mesh.normals);
    out.uvs = std::move(ply.mesh.uvs);
    const auto& idx = ply.mesh.indices;
    for (size_t t = 0; t + 2 < idx.size(); t += 3) append_triangle(model, idx[t], idx[t + 1], idx[t + 2], 0);
    if (out.indices.empty()) input_error("{}: the mesh has no (non-degenerate) triangles", path);
    return model;
}

}  // namespace

ImportedModel import_model(const std::string& path) {
    const uint64_t size = check_regular_input(path, "mesh file");
    const std::string ext = lower_extension(path);
    if (ext == ".ply") return import_ply(path);
    if (ext == ".glb") check_glb(path, size);
    if (ext == ".gltf") check_gltf_json(path, read_input_file(path, "glTF file"), "the glTF file");
    Assimp::Importer importer;
    // Only the importer that claims the extension is used (otherwise Assimp tries every
    // importer's signature in turn, which is slow and lets any reader see any file).
    if (ext.empty() || !importer.IsExtensionSupported(ext))
        input_error("{}: unsupported mesh file type '{}' (use .obj, .ply, .gltf, .glb or another Assimp format)", path,
                    ext);
    // Points and lines are dropped; polygons are triangulated; node transforms are applied;
    // Assimp checks its own data structure (indices in range, counts) first.
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const aiScene* s = importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                                   aiProcess_PreTransformVertices | aiProcess_SortByPType);
    auto fail = [&](const std::string& message) {
        // Free Assimp's memory before the exception leaves (the importer also would, but a
        // scene it could not finish is dropped here at once).
        importer.FreeScene();
        throw InputError(message);
    };
    if (!s) {
        std::string why = importer.GetErrorString();
        if (why.find("No output meshes") != std::string::npos)
            fail(fmt::format("{}: the mesh has no (non-degenerate) triangles", path));
        for (auto& c : why)
            if (c == '\n' || c == '\r') c = ' ';
        fail(fmt::format("{}: cannot read mesh: {}", path, why));
    }
    if ((s->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !s->mRootNode)
        fail(fmt::format("{}: cannot read mesh: the file holds no complete scene", path));
    try {
        check_assimp_scene(s, path);
    } catch (const InputError& e) {
        fail(e.what());
    }

    ImportedModel model;
    for (unsigned m = 0; m < s->mNumMaterials; ++m) {
        const aiMaterial* am = s->mMaterials[m];
        ImportedMaterial im;
        aiString name;
        im.name = am->Get(AI_MATKEY_NAME, name) == AI_SUCCESS ? name.C_Str() : "";
        if (im.name.empty()) im.name = "material" + std::to_string(m);
        aiColor3D c;
        if (am->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) {
            im.has_diffuse = true;
            im.diffuse_rgb[0] = c.r;
            im.diffuse_rgb[1] = c.g;
            im.diffuse_rgb[2] = c.b;
        }
        float opacity = 1.0f;
        if (am->Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS) im.opacity = opacity;
        if (am->Get(AI_MATKEY_COLOR_TRANSPARENT, c) == AI_SUCCESS) {
            im.transmission_rgb[0] = c.r;
            im.transmission_rgb[1] = c.g;
            im.transmission_rgb[2] = c.b;
        }
        aiString tex;
        if (am->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS) im.diffuse_texture = tex.C_Str();
        model.materials.push_back(im);
        model.mesh.material_names.push_back(im.name);
    }
    if (model.materials.empty()) {
        ImportedMaterial fallback;
        fallback.name = "default";
        model.materials.push_back(fallback);
        model.mesh.material_names.push_back("default");
    }

    auto& out = model.mesh;
    out.name = std::filesystem::path(path).stem().string();
    bool all_normals = true, all_uvs = true;
    for (unsigned i = 0; i < s->mNumMeshes; ++i) {
        all_normals &= s->mMeshes[i]->HasNormals();
        all_uvs &= s->mMeshes[i]->HasTextureCoords(0);
    }
    for (unsigned i = 0; i < s->mNumMeshes; ++i) {
        const aiMesh* am = s->mMeshes[i];
        if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        if (out.positions.size() + am->mNumVertices > std::numeric_limits<uint32_t>::max())
            input_error("{}: more than {} vertices", path, std::numeric_limits<uint32_t>::max());
        const uint32_t base = static_cast<uint32_t>(out.positions.size());
        for (unsigned v = 0; v < am->mNumVertices; ++v) {
            out.positions.push_back({am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z});
            if (all_normals) out.normals.push_back({am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z});
            if (all_uvs) out.uvs.push_back({am->mTextureCoords[0][v].x, am->mTextureCoords[0][v].y});
        }
        const uint32_t mat = std::min<uint32_t>(am->mMaterialIndex, static_cast<uint32_t>(model.materials.size() - 1));
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
            const aiFace& face = am->mFaces[f];
            if (face.mNumIndices != 3) continue;
            append_triangle(model, base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2], mat);
        }
    }
    if (out.indices.empty()) input_error("{}: the mesh has no (non-degenerate) triangles", path);
    return model;
}

}  // namespace vitrail::io
