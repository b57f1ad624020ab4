#include "vitrail/io/obj_writer.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::io {
namespace {

namespace fs = std::filesystem;

// Buffered writer: formats into memory and hands the OS big blocks.
class BlockFile {
public:
    BlockFile(const fs::path& tmp, std::string target) : m_target(std::move(target)) {
        m_file = std::fopen(tmp.c_str(), "wb");
        if (!m_file) input_error("{}: cannot open for writing: {}", m_target, std::strerror(errno));
    }
    ~BlockFile() {
        if (m_file) std::fclose(m_file);
    }
    BlockFile(const BlockFile&) = delete;
    BlockFile& operator=(const BlockFile&) = delete;

    fmt::memory_buffer& buffer() { return m_buf; }
    void maybe_flush() {
        if (m_buf.size() >= (1u << 22)) flush();
    }
    void close() {
        flush();
        const int rc = std::fclose(m_file);
        m_file = nullptr;
        if (rc != 0) input_error("{}: cannot write: {}", m_target, std::strerror(errno));
    }

private:
    void flush() {
        if (m_buf.size() && std::fwrite(m_buf.data(), 1, m_buf.size(), m_file) != m_buf.size())
            input_error("{}: cannot write: {}", m_target, std::strerror(errno));
        m_buf.clear();
    }
    std::FILE* m_file = nullptr;
    std::string m_target;
    fmt::memory_buffer m_buf;
};

void check_mesh(const geometry::TriangleMesh& m) {
    if (m.indices.size() % 3 != 0) throw std::invalid_argument("write_obj: index count is not a multiple of 3");
    if (!m.normals.empty() && m.normals.size() != m.positions.size())
        throw std::invalid_argument("write_obj: normals and positions differ in count");
    if (!m.uvs.empty() && m.uvs.size() != m.positions.size())
        throw std::invalid_argument("write_obj: uvs and positions differ in count");
    if (!m.material.empty() && m.material.size() != m.triangle_count())
        throw std::invalid_argument("write_obj: one material index per triangle expected");
    for (uint32_t i : m.indices)
        if (i >= m.positions.size()) throw std::invalid_argument("write_obj: vertex index out of range");
    const size_t n_mat = std::max<size_t>(1, m.material_names.size());
    for (uint32_t k : m.material)
        if (k >= n_mat) throw std::invalid_argument("write_obj: material index out of range");
}

}  // namespace

void write_obj(const std::string& obj_path, const geometry::TriangleMesh& mesh, const std::string& mtl_file_name) {
    check_mesh(mesh);
    const fs::path obj(obj_path);
    const fs::path mtl = obj.parent_path() / mtl_file_name;
    const std::vector<std::string> names =
        mesh.material_names.empty() ? std::vector<std::string>{"default"} : mesh.material_names;

    write_atomically(mtl, [&](const fs::path& tmp) {
        BlockFile f(tmp, mtl.string());
        auto out = std::back_inserter(f.buffer());
        fmt::format_to(out, "# vitrail: placeholder colours; the scene JSON binds materials by name\n");
        for (const auto& n : names) fmt::format_to(out, "newmtl {}\nKd 0.5 0.5 0.5\n\n", n);
        f.close();
    });

    write_atomically(obj, [&](const fs::path& tmp) {
        BlockFile f(tmp, obj.string());
        auto out = std::back_inserter(f.buffer());
        fmt::format_to(out, "# vitrail OBJ: {} vertices, {} triangles\nmtllib {}\no {}\n", mesh.positions.size(),
                       mesh.triangle_count(), mtl_file_name, mesh.name.empty() ? "mesh" : mesh.name);
        for (const auto& p : mesh.positions) {
            fmt::format_to(out, "v {} {} {}\n", p.x, p.y, p.z);
            f.maybe_flush();
        }
        for (const auto& t : mesh.uvs) {
            fmt::format_to(out, "vt {} {}\n", t.x, t.y);
            f.maybe_flush();
        }
        for (const auto& n : mesh.normals) {
            fmt::format_to(out, "vn {} {} {}\n", n.x, n.y, n.z);
            f.maybe_flush();
        }
        const bool has_n = !mesh.normals.empty(), has_t = !mesh.uvs.empty();
        int64_t current = -1;
        for (size_t t = 0; t < mesh.triangle_count(); ++t) {
            const int64_t m = mesh.material.empty() ? 0 : mesh.material[t];
            if (m != current) {
                fmt::format_to(out, "usemtl {}\n", names[static_cast<size_t>(m)]);
                current = m;
            }
            out = fmt::format_to(out, "f");
            for (int k = 0; k < 3; ++k) {
                const uint64_t i = uint64_t{mesh.indices[3 * t + k]} + 1;
                if (has_t && has_n)
                    fmt::format_to(out, " {0}/{0}/{0}", i);
                else if (has_n)
                    fmt::format_to(out, " {0}//{0}", i);
                else if (has_t)
                    fmt::format_to(out, " {0}/{0}", i);
                else
                    fmt::format_to(out, " {}", i);
            }
            fmt::format_to(out, "\n");
            f.maybe_flush();
        }
        f.close();
    });
}

}  // namespace vitrail::io
