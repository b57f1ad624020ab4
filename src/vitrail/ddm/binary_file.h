#pragma once
// The flat binary files of a partition folder (sub-model files, the replicated part): a
// 64-byte header (magic, format version, the scene's geometry hash and K of the directory, the
// payload's size and checksum, two words of the file's own) then one payload read whole.
// Reading checks all of it; every problem is a one-line InputError naming the file.
#include <cstdint>
#include <filesystem>
#include <string>

#include "vitrail/ddm/partition.h"

namespace vitrail::ddm {

struct BinaryHeader {
    char magic[8];
    uint32_t version;
    uint32_t word0;  // sub-model: its sub-domain; replicated part: its section count
    uint64_t scene_hash;
    uint32_t domains;
    uint32_t word1;  // sub-model: its mesh count
    uint64_t payload_bytes;
    uint64_t payload_hash;
    uint8_t pad[16];
};
static_assert(sizeof(BinaryHeader) == 64);

struct BinaryKind {
    const char* magic;  // 8 characters
    uint32_t version;
    const char* what;  // "sub-model", "replicated-part": in messages
};

// Writes header and payload to `file` (a temporary name, then renamed); returns its size.
int64_t write_binary_file(const std::filesystem::path& file, const BinaryKind& kind, const Directory& d, uint32_t word0,
                          uint32_t word1, const std::string& payload);
// Reads `file`, checks it against `d`, fills `header`, returns the payload. `checksum` false:
// the payload's checksum is not recomputed (a file read again that was checked at its first
// read in this run; every other check is made).
std::string read_binary_file(const std::filesystem::path& file, const BinaryKind& kind, const Directory& d,
                             BinaryHeader* header, bool checksum = true);

// Appends `count` raw values to a payload.
template <typename T>
void put_raw(std::string& buf, const T* data, size_t count) {
    if (count) buf.append(reinterpret_cast<const char*>(data), count * sizeof(T));
}

// A cursor over a payload read by read_binary_file; running past its end is an InputError
// naming the file ("corrupt <what> file (sizes)").
class PayloadReader {
public:
    PayloadReader(const std::string& payload, const std::filesystem::path& file, const BinaryKind& kind)
        : m_payload(payload), m_file(file), m_what(kind.what) {}
    void take(void* dst, size_t bytes);
    size_t offset() const { return m_off; }
    size_t remaining() const { return m_payload.size() - m_off; }
    void seek(size_t off) { m_off = off; }
    const std::string& payload() const { return m_payload; }
    // "<file>: corrupt <what> file (<why>)"
    [[noreturn]] void fail(const std::string& why) const;

private:
    const std::string& m_payload;
    std::filesystem::path m_file;
    const char* m_what;
    size_t m_off = 0;
};

// The arrays of a mesh (SubMesh, SceneMesh) as both file kinds store them: positions (3
// floats per vertex and 1 of Embree padding), normals (flags & 1), uvs (flags & 2), 3 indices
// and 1 material per triangle.
template <typename Mesh>
void put_mesh_arrays(std::string& buf, const Mesh& m) {
    put_raw(buf, m.positions.data(), m.positions.size());
    put_raw(buf, m.normals.data(), m.normals.size());
    put_raw(buf, m.uvs.data(), m.uvs.size());
    put_raw(buf, m.indices.data(), m.indices.size());
    put_raw(buf, m.material.data(), m.material.size());
}
inline uint32_t mesh_array_flags(bool normals, bool uvs) { return (normals ? 1u : 0u) | (uvs ? 2u : 0u); }
// Reads them back (indices checked against the vertex count).
template <typename Mesh>
void take_mesh_arrays(PayloadReader& r, Mesh& m, uint32_t vertices, uint32_t triangles, uint32_t flags) {
    // The sizes come from the file: they are checked against what the payload holds before
    // anything is allocated (a corrupt count must not ask for gigabytes).
    const size_t need = (3 * size_t(vertices) + 1) * sizeof(float) +
                        ((flags & 1u) ? size_t(vertices) * sizeof(m.normals[0]) : 0) +
                        ((flags & 2u) ? size_t(vertices) * sizeof(m.uvs[0]) : 0) + 4 * size_t(triangles) * sizeof(uint32_t);
    if (need > r.remaining()) r.fail("mesh arrays larger than the payload");
    m.positions.resize(3 * size_t(vertices) + 1);
    r.take(m.positions.data(), m.positions.size() * sizeof(float));
    if (flags & 1u) {
        m.normals.resize(vertices);
        r.take(m.normals.data(), m.normals.size() * sizeof(m.normals[0]));
    }
    if (flags & 2u) {
        m.uvs.resize(vertices);
        r.take(m.uvs.data(), m.uvs.size() * sizeof(m.uvs[0]));
    }
    m.indices.resize(3 * size_t(triangles));
    r.take(m.indices.data(), m.indices.size() * sizeof(uint32_t));
    m.material.resize(triangles);
    r.take(m.material.data(), m.material.size() * sizeof(uint32_t));
    for (uint32_t v : m.indices)
        if (v >= vertices) r.fail("vertex index out of range");
}

}  // namespace vitrail::ddm
