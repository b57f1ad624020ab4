// The strict PLY reader (io/ply_reader.h): valid files of each encoding against Assimp's reading
// of the same files, and every kind of malformed file refused with one line naming it.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <fstream>

#include "support/paths.h"
#include "vitrail/core/error.h"
#include "vitrail/io/ply_reader.h"

using namespace vitrail;
using io::parse_ply;

namespace {

// A small mesh: 5 vertices with normals and uvs, one triangle and one quad (fan: 2 triangles),
// an extra vertex property (skipped), an extra face list (skipped) and an extra element.
struct Vtx {
    float x, y, z, nx, ny, nz, u, v;
    unsigned char quality;
};
const Vtx kVerts[5] = {{0, 0, 0, 0, 0, 1, 0, 0, 7},
                       {1, 0, 0, 0, 0, 1, 1, 0, 8},
                       {1, 1, 0, 0, 0, 1, 1, 1, 9},
                       {0, 1, 0, 0, 0, 1, 0, 1, 10},
                       {0.5f, 0.5f, 2, 0, 1, 0, 0.5f, 0.25f, 11}};

std::string header(const std::string& format) {
    return "ply\nformat " + format +
           " 1.0\ncomment test mesh\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n"
           "property uchar quality\nelement face 2\nproperty list uchar int vertex_indices\n"
           "property list uchar float texcoord\nelement edge 1\nproperty int vertex1\nproperty int vertex2\n"
           "end_header\n";
}

std::string ascii_mesh() {
    std::string s = header("ascii");
    for (const auto& v : kVerts)
        s += fmt::format("{} {} {} {} {} {} {} {} {}\n", v.x, v.y, v.z, v.nx, v.ny, v.nz, v.u, v.v, int(v.quality));
    s += "3 0 1 4 0\n4 0 1 2 3 2 0.5 0.5\n0 1\n";
    return s;
}

template <typename T>
void put(std::string& s, T v, bool big) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != (std::endian::native == std::endian::big))
        for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

std::string binary_mesh(bool big) {
    std::string s = header(big ? "binary_big_endian" : "binary_little_endian");
    for (const auto& v : kVerts) {
        for (float f : {v.x, v.y, v.z, v.nx, v.ny, v.nz, v.u, v.v}) put(s, f, big);
        put(s, v.quality, big);
    }
    put<unsigned char>(s, 3, big);
    for (int i : {0, 1, 4}) put<int32_t>(s, i, big);
    put<unsigned char>(s, 0, big);
    put<unsigned char>(s, 4, big);
    for (int i : {0, 1, 2, 3}) put<int32_t>(s, i, big);
    put<unsigned char>(s, 2, big);
    put<float>(s, 0.5f, big);
    put<float>(s, 0.5f, big);
    put<int32_t>(s, 0, big);
    put<int32_t>(s, 1, big);
    return s;
}

void expect_mesh(const io::PlyMesh& m) {
    ASSERT_EQ(m.mesh.positions.size(), 5u);
    ASSERT_EQ(m.mesh.normals.size(), 5u);
    ASSERT_EQ(m.mesh.uvs.size(), 5u);
    for (size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(m.mesh.positions[i], (Vec3f{kVerts[i].x, kVerts[i].y, kVerts[i].z}));
        EXPECT_EQ(m.mesh.normals[i], (Vec3f{kVerts[i].nx, kVerts[i].ny, kVerts[i].nz}));
        EXPECT_EQ(m.mesh.uvs[i].x, kVerts[i].u);
        EXPECT_EQ(m.mesh.uvs[i].y, kVerts[i].v);
    }
    // The quad 0 1 2 3 as the fan (0 1 2) (0 2 3).
    EXPECT_EQ(m.mesh.indices, (std::vector<uint32_t>{0, 1, 4, 0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(m.skipped_faces, 0u);
}

// Assimp's reading of a file (triangulated, one mesh): positions per triangle corner.
std::vector<Vec3f> assimp_corners(const std::string& path) {
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile(path, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
    std::vector<Vec3f> out;
    if (!s) return out;
    for (unsigned m = 0; m < s->mNumMeshes; ++m)
        for (unsigned f = 0; f < s->mMeshes[m]->mNumFaces; ++f)
            for (unsigned k = 0; k < s->mMeshes[m]->mFaces[f].mNumIndices; ++k) {
                const aiVector3D& v = s->mMeshes[m]->mVertices[s->mMeshes[m]->mFaces[f].mIndices[k]];
                out.push_back({v.x, v.y, v.z});
            }
    return out;
}

std::vector<Vec3f> corners(const io::PlyMesh& m) {
    std::vector<Vec3f> out;
    for (uint32_t i : m.mesh.indices) out.push_back(m.mesh.positions[i]);
    return out;
}

// Triangles as oriented corner triples, each rotated to start at its smallest corner, sorted:
// the same surface whichever corner a triangulation starts its fan at.
std::vector<std::array<float, 9>> triangles(const std::vector<Vec3f>& c) {
    auto key = [](const Vec3f& v) { return std::array<float, 3>{v.x, v.y, v.z}; };
    std::vector<std::array<float, 9>> out;
    for (size_t t = 0; t + 2 < c.size(); t += 3) {
        size_t first = 0;
        for (size_t k = 1; k < 3; ++k)
            if (key(c[t + k]) < key(c[t + first])) first = k;
        std::array<float, 9> tri{};
        for (size_t k = 0; k < 3; ++k) {
            const Vec3f& v = c[t + (first + k) % 3];
            tri[3 * k] = v.x, tri[3 * k + 1] = v.y, tri[3 * k + 2] = v.z;
        }
        out.push_back(tri);
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string error_of(const std::string& data, const std::string& label = "bad.ply") {
    try {
        parse_ply(data, label);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(PlyReader, AsciiAndBothBinaryEncodingsGiveTheSameMesh) {
    expect_mesh(parse_ply(ascii_mesh(), "a.ply"));
    expect_mesh(parse_ply(binary_mesh(false), "le.ply"));
    expect_mesh(parse_ply(binary_mesh(true), "be.ply"));
}

TEST(PlyReader, MatchesAssimpOnTheRepositoryFileAndOnEachEncoding) {
    const std::string tri = test::test_data("models/tri.ply");
    const io::PlyMesh m = io::read_ply(tri);
    EXPECT_EQ(m.mesh.triangle_count(), 2u);
    EXPECT_EQ(triangles(corners(m)), triangles(assimp_corners(tri)));
    for (const auto& [name, data] : {std::pair<std::string, std::string>{"enc_a.ply", ascii_mesh()},
                                     {"enc_le.ply", binary_mesh(false)},
                                     {"enc_be.ply", binary_mesh(true)}}) {
        const std::string path = test::write_temp(name, data);
        const auto ours = corners(io::read_ply(path));
        EXPECT_EQ(ours.size(), 9u) << name;
        EXPECT_EQ(triangles(ours), triangles(assimp_corners(path))) << name;
    }
}

TEST(PlyReader, IntegerTypesAndAlternativeNames) {
    const std::string s =
        "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty double x\r\nproperty int16 y\r\nproperty uchar z\r\n"
        "property float s\r\nproperty float t\r\nelement face 1\r\nproperty list int uint "
        "vertex_index\r\nend_header\r\n"
        "0.5 -2 7 0.25 0.75\r\n1 0 0 0 0\r\n0 1 0 0 0\r\n3 2 1 0\r\n";
    const auto m = parse_ply(s, "alt.ply");
    EXPECT_EQ(m.mesh.positions[0], (Vec3f{0.5f, -2.0f, 7.0f}));
    EXPECT_EQ(m.mesh.uvs.at(0).x, 0.25f);
    EXPECT_TRUE(m.mesh.normals.empty());
    EXPECT_EQ(m.mesh.indices, (std::vector<uint32_t>{2, 1, 0}));
}

TEST(PlyReader, MalformedFilesAreRefusedWithOneLineNamingTheFile) {
    const std::string good = ascii_mesh();
    // The ascii mesh with its first vertex's x replaced.
    auto first_vertex = [&](const std::string& x) {
        const size_t at = good.find("end_header\n") + 11;
        return good.substr(0, at) + x + good.substr(good.find(' ', at));
    };
    const std::string bin = binary_mesh(false);
    const size_t body = bin.find("end_header\n") + 11;
    struct Case {
        std::string name, data, needle;
    };
    std::vector<Case> cases = {
        {"empty", "", "not a PLY file"},
        {"not ply", "plx\nformat ascii 1.0\n", "not a PLY file"},
        {"header cut mid-word", good.substr(0, good.find("end_header") + 4), "no 'end_header'"},
        {"header cut in element", "ply\nformat ascii 1.0\nelem", "no 'end_header'"},
        {"no format", "ply\nelement vertex 0\nend_header\n", "'element' before 'format'"},
        {"bad format", "ply\nformat utf8 1.0\nend_header\n", "unknown format"},
        {"bad version", "ply\nformat ascii 2.0\nend_header\n", "format ascii"},
        {"unknown keyword", "ply\nformat ascii 1.0\nvertex 3\nend_header\n", "unknown keyword"},
        {"negative count", "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", "not a non-negative integer"},
        {"count junk", "ply\nformat ascii 1.0\nelement vertex 3x\nend_header\n", "not a non-negative integer"},
        {"huge count",
         "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\nproperty float x\n"
         "property float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\n"
         "end_header\n",
         "more than"},
        {"count beyond file",
         "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
         "property float y\nproperty float z\nelement face 0\n"
         "property list uchar int vertex_indices\nend_header\n" +
             std::string(24, '\0'),
         "bytes after the header"},
        {"unknown type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", "unknown type"},
        {"float list count",
         "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n", "list count"},
        {"property first", "ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any 'element'"},
        {"no vertex", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
         "no 'element vertex'"},
        {"no face",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n0 0 0\n",
         "no 'element face'"},
        {"no z",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nelement face 0\n"
         "property list uchar int vertex_indices\nend_header\n0 0\n",
         "x, y and z"},
        {"float indices",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
         "property float z\nelement face 0\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n",
         "list of integers"},
        {"duplicate element", "ply\nformat ascii 1.0\nelement vertex 0\nelement vertex 0\nend_header\n",
         "second element"},
        {"duplicate property",
         "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float x\nend_header\n",
         "second property"},
        {"ascii index out of range", good.substr(0, good.find("3 0 1 4 0")) + "3 0 1 5 0\n4 0 1 2 3 0\n0 1\n",
         "vertex index 5 is outside [0, 5)"},
        {"ascii negative index", good.substr(0, good.find("3 0 1 4 0")) + "3 0 -1 4 0\n4 0 1 2 3 0\n0 1\n",
         "vertex index -1"},
        {"ascii not a number", good.substr(0, good.find("3 0 1 4 0")) + "3 0 x 4 0\n4 0 1 2 3 0\n0 1\n",
         "'x' is not a number"},
        {"ascii fractional index", good.substr(0, good.find("3 0 1 4 0")) + "3 0 1.5 4 0\n4 0 1 2 3 0\n0 1\n",
         "not an integer"},
        {"ascii short line", good.substr(0, good.find("3 0 1 4 0")) + "3 0 1\n4 0 1 2 3 0\n0 1\n", "fewer values"},
        {"ascii long line", good.substr(0, good.find("3 0 1 4 0")) + "3 0 1 4 0 9\n4 0 1 2 3 0\n0 1\n", "more values"},
        {"ascii nan", first_vertex("nan"), "not a finite float"},
        {"ascii float overflow", first_vertex("1e39"), "not a finite float"},
        {"ascii truncated", good.substr(0, good.size() - 10), "ends inside"},
        {"ascii huge list", good.substr(0, good.find("3 0 1 4 0")) + "4000000000 0 1 4\n", "fewer values"},
        {"binary truncated header body", bin.substr(0, body + 10), "bytes after the header"},
        {"binary truncated", bin.substr(0, bin.size() - 3), "ends inside"},
    };
    // Binary: an out-of-range and a negative index in the first face, a huge list count.
    const size_t face0 = body + 5 * (8 * 4 + 1);
    std::string b = bin;
    int32_t big = 5;
    std::memcpy(&b[face0 + 1 + 8], &big, 4);
    cases.push_back({"binary index out of range", b, "vertex index 5"});
    b = bin;
    big = -7;
    std::memcpy(&b[face0 + 1 + 4], &big, 4);
    cases.push_back({"binary negative index", b, "vertex index -7"});
    b = bin;
    b[face0] = static_cast<char>(200);
    cases.push_back({"binary long list", b, "past the end"});
    b = bin;
    const float inf = std::numeric_limits<float>::infinity();
    std::memcpy(&b[body + 4], &inf, 4);
    cases.push_back({"binary infinite y", b, "property 'y'"});
    for (const auto& c : cases) {
        const std::string e = error_of(c.data);
        EXPECT_NE(e.find(c.needle), std::string::npos) << c.name << ": " << e;
        EXPECT_EQ(e.rfind("bad.ply", 0), 0u) << c.name << ": " << e;
        EXPECT_EQ(e.find('\n'), std::string::npos) << c.name << ": " << e;
    }
    // Every truncation of the binary and the ascii file is refused (never a crash or a hang).
    for (size_t n = 0; n < bin.size(); ++n) EXPECT_NE(error_of(bin.substr(0, n)), "") << "binary cut at " << n;
    for (size_t n = 0; n + 1 < good.size(); ++n)
        if (good[n] != '\n') {
            EXPECT_NE(error_of(good.substr(0, n)), "") << "ascii cut at " << n;
        }
}

TEST(PlyReader, OnlyRegularFiles) {
    EXPECT_THROW(io::read_ply("/dev/zero"), InputError);
    EXPECT_THROW(io::read_ply(test::temp_dir()), InputError);
    EXPECT_THROW(io::read_ply(test::temp_dir() + "/no_such.ply"), InputError);
}
