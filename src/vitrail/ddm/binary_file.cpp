#include "vitrail/ddm/binary_file.h"

#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/paths.h"

namespace vitrail::ddm {
namespace fs = std::filesystem;

namespace {
[[noreturn]] void bad_file(const fs::path& file, const std::string& why) { input_error("{}: {}", file.string(), why); }
}  // namespace

int64_t write_binary_file(const fs::path& file, const BinaryKind& kind, const Directory& d, uint32_t word0,
                          uint32_t word1, const std::string& payload) {
    BinaryHeader h{};
    std::memcpy(h.magic, kind.magic, 8);
    h.version = kind.version;
    h.word0 = word0;
    h.scene_hash = d.scene_hash;
    h.domains = static_cast<uint32_t>(d.domains);
    h.word1 = word1;
    h.payload_bytes = payload.size();
    h.payload_hash = payload_hash(payload.data(), payload.size());
    write_file_atomically(file, {std::string_view(reinterpret_cast<const char*>(&h), sizeof h), payload});
    return static_cast<int64_t>(sizeof h + payload.size());
}

std::string read_binary_file(const fs::path& file, const BinaryKind& kind, const Directory& d, BinaryHeader* header,
                             bool checksum) {
    std::error_code ec;
    if (!fs::exists(file, ec)) bad_file(file, fmt::format("cannot open the {} file (not found)", kind.what));
    const std::string what = fmt::format("{} file", kind.what);
    const auto size = static_cast<size_t>(check_regular_input(file.string(), what.c_str()));
    std::ifstream in(file, std::ios::binary);
    if (!in) bad_file(file, fmt::format("cannot open the {} file", kind.what));
    in.seekg(0);
    if (size < sizeof(BinaryHeader)) bad_file(file, fmt::format("truncated {} file ({} bytes)", kind.what, size));
    BinaryHeader& h = *header;
    in.read(reinterpret_cast<char*>(&h), sizeof h);
    if (std::memcmp(h.magic, kind.magic, 8) != 0)
        bad_file(file, fmt::format("not a vitrail {} file (bad magic)", kind.what));
    if (h.version != kind.version)
        bad_file(file, fmt::format("{} format version {} (expected {})", kind.what, h.version, kind.version));
    if (h.scene_hash != d.scene_hash || h.domains != static_cast<uint32_t>(d.domains))
        bad_file(file, fmt::format("{} from another partition or scene (scene hash differs from the directory's)",
                                   kind.what));
    if (h.payload_bytes != size - sizeof h)
        bad_file(file,
                 fmt::format("truncated {} file ({} bytes, expected {})", kind.what, size, h.payload_bytes + sizeof h));
    std::string payload(h.payload_bytes, '\0');
    in.read(payload.data(), static_cast<std::streamsize>(payload.size()));
    if (!in) bad_file(file, "read error");
    if (checksum && payload_hash(payload.data(), payload.size()) != h.payload_hash)
        bad_file(file, fmt::format("corrupt {} file (checksum)", kind.what));
    return payload;
}

void PayloadReader::take(void* dst, size_t bytes) {
    if (bytes > remaining()) fail("sizes");
    if (bytes) std::memcpy(dst, m_payload.data() + m_off, bytes);
    m_off += bytes;
}

void PayloadReader::fail(const std::string& why) const {
    bad_file(m_file, fmt::format("corrupt {} file ({})", m_what, why));
}

}  // namespace vitrail::ddm
