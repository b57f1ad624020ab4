#pragma once
// Checkpoints of long renders (docs/architecture.md, "Checkpoints"): the state of the one render
// driver at a round boundary — the film's integer sums, the samples (or sppm passes) done, and
// sppm's per-pixel statistics and counters — with a description of the job (the command line,
// the scene's hash, the output path) that the executable writes beside it. The driver resumes
// from it with the same result bit for bit: the film holds integer sums (order does not matter)
// and every sample is indexed by (pixel, sample index), so where a render stops and starts again
// does not change the image.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vitrail::render {

// The driver's state at a round boundary.
struct CheckpointState {
    std::string integrator;  // scene::to_string of the integrator
    int width = 0, height = 0, spectral_bins = 0;
    int spp = 0;           // the render's settings.spp
    int samples_done = 0;  // direct, path, photon: samples per pixel done; sppm: passes done
    // The film's fixed-point accumulators (Film::raw_accumulators): the sum over every process.
    std::vector<int64_t> film;
    // sppm: the sums over passes of each pixel's luminance and of its square (the noise
    // estimate), the initial radius, the counters so far and the time spent (its time limit).
    std::vector<double> s1, s2;
    double initial_radius_m = 0;
    uint64_t photons_shot = 0, photons_stored = 0, photon_rays = 0;
    // The time spent so far (the time limits of every integrator).
    double elapsed_s = 0;
    // An adaptive camera render (--noise-target): the samples per pixel of each noise tile
    // (render/noise.h); empty: every pixel has samples_done.
    std::vector<uint32_t> tile_samples;
};

// A checkpoint file: the job (free JSON of the executable's) and the driver's state.
struct Checkpoint {
    nlohmann::json job;
    CheckpointState state;
};

// The format's version; a file of another version is refused.
inline constexpr uint32_t kCheckpointVersion = 2;

// The bytes of a checkpoint (the format is in docs/architecture.md, "Checkpoints").
std::string encode_checkpoint(const nlohmann::json& job, const CheckpointState& state);
// Writes it atomically (core/paths.h write_file_atomically): a process killed mid-way leaves
// the previous checkpoint in place.
void write_checkpoint(const std::string& path, const nlohmann::json& job, const CheckpointState& state);
// Reads one; InputError naming the file when it is not a checkpoint, of another version,
// truncated, corrupt or inconsistent.
Checkpoint decode_checkpoint(const std::string& bytes, const std::string& path);
Checkpoint read_checkpoint(const std::string& path);

// FNV-1a 64 of bytes (the checkpoint's own checksum, and the scene file's hash).
uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 0xcbf29ce484222325ull);

}  // namespace vitrail::render
