#include "vitrail/io/ply_reader.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"

namespace vitrail::io {

namespace {

enum class Type { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<Type> type_from_name(std::string_view s) {
    if (s == "char" || s == "int8") return Type::Int8;
    if (s == "uchar" || s == "uint8") return Type::Uint8;
    if (s == "short" || s == "int16") return Type::Int16;
    if (s == "ushort" || s == "uint16") return Type::Uint16;
    if (s == "int" || s == "int32") return Type::Int32;
    if (s == "uint" || s == "uint32") return Type::Uint32;
    if (s == "float" || s == "float32") return Type::Float32;
    if (s == "double" || s == "float64") return Type::Float64;
    return std::nullopt;
}

size_t type_size(Type t) {
    switch (t) {
        case Type::Int8:
        case Type::Uint8: return 1;
        case Type::Int16:
        case Type::Uint16: return 2;
        case Type::Int32:
        case Type::Uint32:
        case Type::Float32: return 4;
        case Type::Float64: return 8;
    }
    return 0;
}

bool is_integer(Type t) { return t != Type::Float32 && t != Type::Float64; }

struct Property {
    std::string name;
    Type type = Type::Float32;
    bool is_list = false;
    Type count_type = Type::Uint8;
};

struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
    int header_line = 0;
};

enum class Format { Ascii, BinaryLe, BinaryBe };

std::vector<std::string_view> words(std::string_view line) {
    std::vector<std::string_view> w;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        const size_t b = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
        if (i > b) w.push_back(line.substr(b, i - b));
    }
    return w;
}

// Reads values of the body, binary or ascii, with every read bounds-checked.
class Body {
public:
    Body(std::string_view data, size_t start, Format format, const std::string& label, int first_line)
        : m_data(data), m_pos(start), m_format(format), m_label(label), m_line(first_line) {}

    void at(const Element& e, uint64_t index) {
        m_element = &e;
        m_index = index;
    }
    size_t remaining() const { return m_data.size() - m_pos; }

    // The next value as a double (exact for every PLY integer type).
    double value(Type t) {
        if (m_format == Format::Ascii) return ascii_value(t);
        const size_t n = type_size(t);
        if (remaining() < n) fail("the file ends inside this element (truncated?)");
        unsigned char b[8];
        std::memcpy(b, m_data.data() + m_pos, n);
        m_pos += n;
        const bool swap = (m_format == Format::BinaryBe) != (std::endian::native == std::endian::big);
        if (swap)
            for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
        switch (t) {
            case Type::Int8: {
                int8_t v;
                std::memcpy(&v, b, 1);
                return v;
            }
            case Type::Uint8: return b[0];
            case Type::Int16: {
                int16_t v;
                std::memcpy(&v, b, 2);
                return v;
            }
            case Type::Uint16: {
                uint16_t v;
                std::memcpy(&v, b, 2);
                return v;
            }
            case Type::Int32: {
                int32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case Type::Uint32: {
                uint32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case Type::Float32: {
                float v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case Type::Float64: {
                double v;
                std::memcpy(&v, b, 8);
                return v;
            }
        }
        return 0.0;
    }

    void skip(Type t) {
        if (m_format == Format::Ascii) {
            (void)ascii_value(t);
            return;
        }
        const size_t n = type_size(t);
        if (remaining() < n) fail("the file ends inside this element (truncated?)");
        m_pos += n;
    }

    // Ascii: the rest of the element's line must be empty (one element per line).
    void end_element() {
        if (m_format != Format::Ascii) return;
        skip_blanks(false);
        if (m_pos < m_data.size() && m_data[m_pos] != '\n' && m_data[m_pos] != '\r')
            fail("more values on the line than the header declares");
    }

    [[noreturn]] void fail(const std::string& message) const {
        if (m_format == Format::Ascii)
            input_error("{}:{}: PLY element '{}' {}: {}", m_label, m_line, m_element->name, m_index, message);
        input_error("{}: PLY element '{}' {} (byte {}): {}", m_label, m_element->name, m_index, m_pos, message);
    }

private:
    void skip_blanks(bool newlines) {
        while (m_pos < m_data.size()) {
            const char c = m_data[m_pos];
            if (c == ' ' || c == '\t' || c == '\r') {
                ++m_pos;
            } else if (c == '\n' && newlines) {
                ++m_pos;
                ++m_line;
            } else {
                break;
            }
        }
    }

    double ascii_value(Type t) {
        // An element starts on a new line; its values are on that line.
        skip_blanks(m_at_start);
        m_at_start = false;
        if (m_pos >= m_data.size()) fail("the file ends inside this element (truncated?)");
        if (m_data[m_pos] == '\n') fail("fewer values on the line than the header declares");
        size_t end = m_pos;
        while (end < m_data.size() && !std::isspace(static_cast<unsigned char>(m_data[end]))) ++end;
        const std::string_view tok = m_data.substr(m_pos, end - m_pos);
        m_pos = end;
        double v = 0.0;
        const char* b = tok.data();
        if (!tok.empty() && tok[0] == '+') ++b;
        const auto [p, ec] = std::from_chars(b, tok.data() + tok.size(), v);
        if (ec != std::errc() || p != tok.data() + tok.size()) fail(fmt::format("'{}' is not a number", tok));
        if (is_integer(t) && v != std::floor(v)) fail(fmt::format("'{}' is not an integer", tok));
        return v;
    }

public:
    void begin_element() { m_at_start = true; }
    // Bytes left after the last element other than blanks (0 if none).
    size_t trailing_data() const {
        const std::string_view rest = m_data.substr(m_pos);
        return rest.find_first_not_of(" \t\r\n") == std::string_view::npos ? 0 : rest.size();
    }

private:
    std::string_view m_data;
    size_t m_pos;
    Format m_format;
    const std::string& m_label;
    int m_line;
    bool m_at_start = true;
    const Element* m_element = nullptr;
    uint64_t m_index = 0;
};

// The smallest number of bytes one element can take in the body (binary: fixed sizes and
// list counts; ascii: one character and a separator per scalar).
uint64_t min_element_bytes(const Element& e, Format f) {
    uint64_t n = 0;
    for (const auto& p : e.props) {
        if (f == Format::Ascii)
            n += 2;
        else
            n += type_size(p.is_list ? p.count_type : p.type);
    }
    return n;
}

int find_prop(const Element& e, std::initializer_list<const char*> names) {
    for (const char* name : names)
        for (size_t i = 0; i < e.props.size(); ++i)
            if (!e.props[i].is_list && e.props[i].name == name) return static_cast<int>(i);
    return -1;
}

}  // namespace

PlyMesh parse_ply(std::string_view data, const std::string& label) {
    // --- Header ---------------------------------------------------------------------------
    size_t pos = 0;
    int line_no = 0;
    bool ended = false;
    std::optional<Format> format;
    std::vector<Element> elements;
    while (pos < data.size()) {
        const size_t nl = data.find('\n', pos);
        if (nl == std::string_view::npos) break;  // a header line always ends with a newline
        std::string_view line = data.substr(pos, nl - pos);
        pos = nl + 1;
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line.size() > 4096) input_error("{}:{}: PLY header line too long", label, line_no);
        const auto w = words(line);
        if (line_no == 1) {
            if (w.size() != 1 || w[0] != "ply")
                input_error("{}:1: not a PLY file (the first line must be 'ply')", label);
            continue;
        }
        if (w.empty()) continue;
        const std::string_view key = w[0];
        if (key == "comment" || key == "obj_info") continue;
        if (key == "format") {
            if (format) input_error("{}:{}: PLY header: a second 'format' line", label, line_no);
            if (w.size() != 3 || w[2] != "1.0")
                input_error("{}:{}: PLY header: expected 'format ascii|binary_little_endian|binary_big_endian 1.0'",
                            label, line_no);
            if (w[1] == "ascii")
                format = Format::Ascii;
            else if (w[1] == "binary_little_endian")
                format = Format::BinaryLe;
            else if (w[1] == "binary_big_endian")
                format = Format::BinaryBe;
            else
                input_error("{}:{}: PLY header: unknown format '{}'", label, line_no, w[1]);
        } else if (key == "element") {
            if (!format) input_error("{}:{}: PLY header: 'element' before 'format'", label, line_no);
            if (w.size() != 3) input_error("{}:{}: PLY header: expected 'element NAME COUNT'", label, line_no);
            Element e;
            e.name = std::string(w[1]);
            e.header_line = line_no;
            const auto [p, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
            if (ec != std::errc() || p != w[2].data() + w[2].size())
                input_error("{}:{}: PLY header: element '{}': count '{}' is not a non-negative integer", label, line_no,
                            e.name, w[2]);
            for (const auto& other : elements)
                if (other.name == e.name)
                    input_error("{}:{}: PLY header: a second element '{}'", label, line_no, e.name);
            elements.push_back(std::move(e));
        } else if (key == "property") {
            if (elements.empty()) input_error("{}:{}: PLY header: 'property' before any 'element'", label, line_no);
            Property p;
            if (w.size() == 5 && w[1] == "list") {
                const auto ct = type_from_name(w[2]), it = type_from_name(w[3]);
                if (!ct || !it) input_error("{}:{}: PLY header: unknown type in '{}'", label, line_no, line);
                if (!is_integer(*ct))
                    input_error("{}:{}: PLY header: a list count must be an integer type", label, line_no);
                p.is_list = true;
                p.count_type = *ct;
                p.type = *it;
                p.name = std::string(w[4]);
            } else if (w.size() == 3) {
                const auto t = type_from_name(w[1]);
                if (!t) input_error("{}:{}: PLY header: unknown type '{}'", label, line_no, w[1]);
                p.type = *t;
                p.name = std::string(w[2]);
            } else {
                input_error("{}:{}: PLY header: expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'",
                            label, line_no);
            }
            for (const auto& q : elements.back().props)
                if (q.name == p.name) input_error("{}:{}: PLY header: a second property '{}'", label, line_no, p.name);
            elements.back().props.push_back(std::move(p));
        } else if (key == "end_header") {
            if (w.size() != 1) input_error("{}:{}: PLY header: 'end_header' followed by other words", label, line_no);
            ended = true;
            break;
        } else {
            input_error("{}:{}: PLY header: unknown keyword '{}'", label, line_no, key);
        }
    }
    if (line_no == 0 && (data.size() < 3 || data.substr(0, 3) != "ply"))
        input_error("{}: not a PLY file (the first line must be 'ply')", label);
    if (!ended) input_error("{}: PLY header: no 'end_header' line (truncated header?)", label);
    if (!format) input_error("{}: PLY header: no 'format' line", label);

    // --- Which element and properties hold the mesh ----------------------------------------
    const Element* vert = nullptr;
    const Element* face = nullptr;
    for (const auto& e : elements) {
        if (e.name == "vertex") vert = &e;
        if (e.name == "face") face = &e;
    }
    if (!vert) input_error("{}: PLY header: no 'element vertex'", label);
    if (!face) input_error("{}: PLY header: no 'element face' (the mesh has no triangles)", label);
    const int ix = find_prop(*vert, {"x"}), iy = find_prop(*vert, {"y"}), iz = find_prop(*vert, {"z"});
    if (ix < 0 || iy < 0 || iz < 0)
        input_error("{}:{}: PLY header: element vertex needs properties x, y and z", label, vert->header_line);
    const int inx = find_prop(*vert, {"nx"}), iny = find_prop(*vert, {"ny"}), inz = find_prop(*vert, {"nz"});
    const bool has_normals = inx >= 0 && iny >= 0 && inz >= 0;
    const int iu = find_prop(*vert, {"u", "s", "texture_u", "texture_s"});
    const int iv = find_prop(*vert, {"v", "t", "texture_v", "texture_t"});
    const bool has_uvs = iu >= 0 && iv >= 0;
    for (const auto& p : vert->props)
        if (p.is_list && (p.name == "x" || p.name == "y" || p.name == "z"))
            input_error("{}:{}: PLY header: vertex property '{}' is a list", label, vert->header_line, p.name);
    int iidx = -1;
    for (size_t i = 0; i < face->props.size(); ++i)
        if (face->props[i].name == "vertex_indices" || face->props[i].name == "vertex_index") {
            iidx = static_cast<int>(i);
            break;
        }
    if (iidx < 0 || !face->props[static_cast<size_t>(iidx)].is_list ||
        !is_integer(face->props[static_cast<size_t>(iidx)].type))
        input_error("{}:{}: PLY header: element face needs a list of integers 'vertex_indices'", label,
                    face->header_line);
    if (vert->count > std::numeric_limits<uint32_t>::max())
        input_error("{}:{}: PLY header: {} vertices is more than {}", label, vert->header_line, vert->count,
                    std::numeric_limits<uint32_t>::max());

    // --- Counts against the file size, before allocating ------------------------------------
    {
        uint64_t left = data.size() - pos;
        if (*format == Format::Ascii) left += 1;  // the last line may lack its newline
        for (const auto& e : elements) {
            const uint64_t m = min_element_bytes(e, *format);
            if (m == 0 && e.count > 0)
                input_error("{}:{}: PLY header: element '{}' has no properties", label, e.header_line, e.name);
            if (m > 0 && e.count > left / m)
                input_error(
                    "{}:{}: PLY header: element '{}' declares {} entries, more than the {} bytes after the "
                    "header can hold (truncated file?)",
                    label, e.header_line, e.name, e.count, data.size() - pos);
            left -= e.count * m;
        }
    }

    // --- Body -------------------------------------------------------------------------------
    PlyMesh out;
    auto& mesh = out.mesh;
    const size_t nv = static_cast<size_t>(vert->count);
    mesh.positions.resize(nv);
    if (has_normals) mesh.normals.resize(nv);
    if (has_uvs) mesh.uvs.resize(nv);
    Body body(data, pos, *format, label, line_no + 1);
    std::vector<double> values;
    constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());
    for (const auto& e : elements) {
        const bool is_vert = &e == vert, is_face = &e == face;
        values.assign(e.props.size(), 0.0);
        for (uint64_t n = 0; n < e.count; ++n) {
            body.at(e, n);
            body.begin_element();
            for (size_t pi = 0; pi < e.props.size(); ++pi) {
                const Property& p = e.props[pi];
                if (!p.is_list) {
                    if (is_vert) {
                        const double v = body.value(p.type);
                        if (!std::isfinite(v) || std::fabs(v) > kFloatMax)
                            body.fail(fmt::format("property '{}' = {} is not a finite float", p.name, v));
                        values[pi] = v;
                    } else {
                        body.skip(p.type);
                    }
                    continue;
                }
                const double cd = body.value(p.count_type);
                if (cd < 0) body.fail(fmt::format("list '{}' has a negative length {}", p.name, cd));
                if (cd > 4294967295.0) body.fail(fmt::format("list '{}' has a length {} beyond 2^32", p.name, cd));
                const uint64_t count = static_cast<uint64_t>(cd);
                if (*format != Format::Ascii && count > body.remaining() / type_size(p.type))
                    body.fail(fmt::format("list '{}' of {} entries runs past the end of the file", p.name, count));
                if (!(is_face && static_cast<int>(pi) == iidx)) {
                    for (uint64_t k = 0; k < count; ++k) body.skip(p.type);
                    continue;
                }
                uint32_t first = 0, prev = 0;
                for (uint64_t k = 0; k < count; ++k) {
                    const double d = body.value(p.type);
                    if (!(d >= 0) || d >= static_cast<double>(nv))
                        body.fail(fmt::format("vertex index {} is outside [0, {})", d, nv));
                    const uint32_t idx = static_cast<uint32_t>(d);
                    if (k == 0) first = idx;
                    if (k >= 2) mesh.indices.insert(mesh.indices.end(), {first, prev, idx});
                    prev = idx;
                }
                if (count < 3) ++out.skipped_faces;
            }
            body.end_element();
            if (is_vert) {
                const size_t i = static_cast<size_t>(n);
                auto f = [&](int k) { return static_cast<float>(values[static_cast<size_t>(k)]); };
                mesh.positions[i] = {f(ix), f(iy), f(iz)};
                if (has_normals) mesh.normals[i] = {f(inx), f(iny), f(inz)};
                if (has_uvs) mesh.uvs[i] = {f(iu), f(iv)};
            }
        }
    }
    // Nothing but blanks after the last element: more data means the header's counts are wrong.
    if (const size_t extra = body.trailing_data(); extra > 0)
        input_error("{}: PLY: {} bytes of data after the last element (the header's counts disagree with the file)",
                    label, extra);
    mesh.name = label;
    return out;
}

PlyMesh read_ply(const std::string& path) {
    const std::string data = read_input_file(path, "mesh file", kMaxBinaryFileBytes);
    return parse_ply(data, path);
}

}  // namespace vitrail::io
