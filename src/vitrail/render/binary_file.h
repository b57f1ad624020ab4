#pragma once
// Little-endian binary files of the render layer (checkpoints, render/checkpoint.h; photon maps,
// render/photon/photon_file.h): appending plain values and arrays to a byte string, and reading
// them back with every read bounds-checked (InputError "PATH: WHAT is truncated ...").
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "vitrail/core/error.h"
#include "vitrail/render/checkpoint.h"

namespace vitrail::render {

template <typename T>
void put(std::string& out, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.append(b, sizeof(T));
}

template <typename T>
void put_array(std::string& out, const std::vector<T>& v) {
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// Bounds-checked reading of a file's bytes; `what` names the kind of file in messages.
struct ByteReader {
    const std::string& bytes;
    const std::string& path;
    const char* what;
    size_t pos = 0;

    [[noreturn]] void truncated() const {
        input_error("{}: {} is truncated ({} bytes, more expected after byte {})", path, what, bytes.size(), pos);
    }
    void need(uint64_t n) const {
        if (n > bytes.size() - pos) truncated();
    }
    template <typename T>
    T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, bytes.data() + pos, sizeof(T));
        pos += sizeof(T);
        return v;
    }
    template <typename T>
    std::vector<T> get_array(uint64_t count) {
        if (count > (bytes.size() - pos) / sizeof(T)) truncated();
        std::vector<T> v(count);
        if (count) std::memcpy(v.data(), bytes.data() + pos, count * sizeof(T));  // data() of none: null
        pos += count * sizeof(T);
        return v;
    }
};

// The framing of both files: 8 bytes of magic, u32 version, u32 0, u64 H and H bytes of JSON
// header, u64 P and P bytes of payload, u64 FNV-1a 64 of every byte before it.
inline void begin_framed(std::string& out, const char (&magic)[8], uint32_t version, const std::string& header,
                         uint64_t payload_bytes) {
    out.append(magic, 8);
    put<uint32_t>(out, version);
    put<uint32_t>(out, 0);
    put<uint64_t>(out, header.size());
    out += header;
    put<uint64_t>(out, payload_bytes);
}
inline void end_framed(std::string& out) { put<uint64_t>(out, fnv1a64(out.data(), out.size())); }

// Checks a framed file (magic, version, sizes, then the checksum, so that a truncated or altered
// file is named as such, not by what it breaks) and returns its header; r.pos is then at the
// payload, of *payload_bytes bytes. InputError "PATH: WHAT ..." otherwise.
inline std::string read_framed(ByteReader& r, const char (&magic)[8], uint32_t version, uint64_t* payload_bytes) {
    const std::string& bytes = r.bytes;
    if (bytes.size() < 8 || std::memcmp(bytes.data(), magic, 8) != 0)
        input_error("{}: not a vitrail {}", r.path, r.what);
    r.pos = 8;
    const auto v = r.get<uint32_t>();
    if (v != version) input_error("{}: {} of version {}; this vitrail reads version {}", r.path, r.what, v, version);
    r.get<uint32_t>();
    if (bytes.size() < r.pos + 16) input_error("{}: {} is truncated ({} bytes)", r.path, r.what, bytes.size());
    uint64_t stored_sum;
    std::memcpy(&stored_sum, bytes.data() + bytes.size() - 8, 8);
    const auto header_len = r.get<uint64_t>();
    r.need(header_len);
    std::string header = bytes.substr(r.pos, header_len);
    r.pos += header_len;
    const auto payload_len = r.get<uint64_t>();
    r.need(payload_len);
    if (bytes.size() - r.pos < payload_len + 8)
        input_error("{}: {} is truncated ({} bytes)", r.path, r.what, bytes.size());
    if (bytes.size() - r.pos != payload_len + 8)
        input_error("{}: {} has {} bytes after its end", r.path, r.what, bytes.size() - r.pos - payload_len - 8);
    if (fnv1a64(bytes.data(), bytes.size() - 8) != stored_sum)
        input_error("{}: {} is corrupt (its checksum does not match)", r.path, r.what);
    *payload_bytes = payload_len;
    return header;
}

}  // namespace vitrail::render
