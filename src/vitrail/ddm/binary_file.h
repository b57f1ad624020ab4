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
    const char* what;   // "sub-model", "replicated-part": in messages
};

// Writes header and payload to `file` (a temporary name, then renamed); returns its size.
int64_t write_binary_file(const std::filesystem::path& file, const BinaryKind& kind, const Directory& d, uint32_t word0,
                          uint32_t word1, const std::string& payload);
// Reads `file`, checks it against `d`, fills `header`, returns the payload.
std::string read_binary_file(const std::filesystem::path& file, const BinaryKind& kind, const Directory& d,
                             BinaryHeader* header);

}  // namespace vitrail::ddm
