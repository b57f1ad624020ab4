#pragma once
// Opening input files safely: only regular files are read (a FIFO, a device such as /dev/zero
// or a directory is refused without blocking), with a size limit checked before anything is
// allocated. Every reader of a user file (scene JSON, spectrum CSV, YAML, meshes, textures,
// partition files) goes through these, so that a bad path gives one line naming it
// (InputError) instead of a hang or unbounded memory. See docs/scene-format.md, "Input files".
#include <cstdint>
#include <string>

namespace vitrail {

// Limits for text inputs (CSV, JSON, YAML): the largest file and the longest line read.
inline constexpr uint64_t kMaxTextFileBytes = uint64_t(256) << 20;  // 256 MiB
inline constexpr size_t kMaxTextLineBytes = size_t(1) << 20;        // 1 MiB
// Binary inputs (meshes) may be larger.
inline constexpr uint64_t kMaxBinaryFileBytes = uint64_t(16) << 30;  // 16 GiB

// Checks that `path` names a regular file (following symlinks; stat only, never opens it).
// `what` describes the file in the message ("mesh file", "spectrum file", ...). Returns its size.
uint64_t check_regular_input(const std::string& path, const char* what, uint64_t max_bytes = kMaxBinaryFileBytes);

// Reads a whole regular file (opened with O_NONBLOCK, then checked with fstat, so a FIFO
// never blocks), refusing files larger than `max_bytes`. Errors: "PATH: <what> ...".
std::string read_input_file(const std::string& path, const char* what, uint64_t max_bytes = kMaxTextFileBytes);

// Reads a text file as above and refuses any line longer than kMaxTextLineBytes
// ("PATH:LINE: line longer than ...").
std::string read_text_input(const std::string& path, const char* what, uint64_t max_bytes = kMaxTextFileBytes);

}  // namespace vitrail
