#include "vitrail/render/checkpoint.h"

#include <bit>
#include <cstring>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/paths.h"
#include "vitrail/render/binary_file.h"

namespace vitrail::render {

// The layout (docs/architecture.md, "Checkpoints"), every integer little-endian:
//   8 bytes   magic "VTRCKPT\0"
//   u32       version (kCheckpointVersion)
//   u32       0 (reserved)
//   u64       H, the length of the header
//   H bytes   header: JSON {"job": ..., "state": {scalars, "film_values", "sppm_pixels", "tiles"}}
//   u64       P, the length of the payload
//   P bytes   payload: the film's int64 accumulators, then sppm's s1 and s2 (double each), then
//             the adaptive render's samples per tile (u32 each; "tiles" of them, 0 when absent)
//   u64       FNV-1a 64 of every byte before it
static_assert(std::endian::native == std::endian::little, "checkpoints are written little-endian");

namespace {

constexpr char kMagic[8] = {'V', 'T', 'R', 'C', 'K', 'P', 'T', '\0'};

}  // namespace

uint64_t fnv1a64(const void* data, size_t n, uint64_t h) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

std::string encode_checkpoint(const nlohmann::json& job, const CheckpointState& s) {
    nlohmann::json st;
    st["integrator"] = s.integrator;
    st["width"] = s.width;
    st["height"] = s.height;
    st["spectral_bins"] = s.spectral_bins;
    st["spp"] = s.spp;
    st["samples_done"] = s.samples_done;
    st["film_values"] = s.film.size();
    st["sppm_pixels"] = s.s1.size();
    st["initial_radius_m"] = s.initial_radius_m;
    st["photons_shot"] = s.photons_shot;
    st["photons_stored"] = s.photons_stored;
    st["photon_rays"] = s.photon_rays;
    st["elapsed_s"] = s.elapsed_s;
    st["tiles"] = s.tile_samples.size();
    nlohmann::json h;
    h["job"] = job;
    h["state"] = st;
    const std::string header = h.dump();

    std::string out;
    const size_t payload = (s.film.size() + s.s1.size() + s.s2.size()) * 8 + s.tile_samples.size() * 4;
    out.reserve(64 + header.size() + payload);
    begin_framed(out, kMagic, kCheckpointVersion, header, payload);
    put_array(out, s.film);
    put_array(out, s.s1);
    put_array(out, s.s2);
    put_array(out, s.tile_samples);
    end_framed(out);
    return out;
}

void write_checkpoint(const std::string& path, const nlohmann::json& job, const CheckpointState& state) {
    write_file_atomically(path, encode_checkpoint(job, state));
}

Checkpoint decode_checkpoint(const std::string& bytes, const std::string& path) {
    ByteReader r{bytes, path, "checkpoint"};
    uint64_t payload_len = 0;
    const std::string header = read_framed(r, kMagic, kCheckpointVersion, &payload_len);

    Checkpoint c;
    auto& s = c.state;
    uint64_t film_values = 0, pixels = 0, tiles = 0;
    try {
        const auto h = nlohmann::json::parse(header);
        c.job = h.at("job");
        const auto& st = h.at("state");
        s.integrator = st.at("integrator").get<std::string>();
        s.width = st.at("width").get<int>();
        s.height = st.at("height").get<int>();
        s.spectral_bins = st.at("spectral_bins").get<int>();
        s.spp = st.at("spp").get<int>();
        s.samples_done = st.at("samples_done").get<int>();
        film_values = st.at("film_values").get<uint64_t>();
        pixels = st.at("sppm_pixels").get<uint64_t>();
        s.initial_radius_m = st.at("initial_radius_m").get<double>();
        s.photons_shot = st.at("photons_shot").get<uint64_t>();
        s.photons_stored = st.at("photons_stored").get<uint64_t>();
        s.photon_rays = st.at("photon_rays").get<uint64_t>();
        s.elapsed_s = st.at("elapsed_s").get<double>();
        tiles = st.value("tiles", uint64_t(0));  // absent before adaptive sampling: none
    } catch (const nlohmann::json::exception& e) {
        input_error("{}: checkpoint header is malformed: {}", path, e.what());
    }
    const uint64_t px = uint64_t(std::max(s.width, 0)) * uint64_t(std::max(s.height, 0));
    if (s.width < 1 || s.height < 1 || s.spectral_bins < 0 || s.spp < 1 || s.samples_done < 0 ||
        (film_values != px * (3 + uint64_t(s.spectral_bins)) && film_values != px * (4 + uint64_t(s.spectral_bins))) ||
        (pixels != 0 && pixels != px) || tiles > px || payload_len != (film_values + 2 * pixels) * 8 + tiles * 4)
        input_error("{}: checkpoint is inconsistent (its sizes and counts do not agree)", path);
    s.film = r.get_array<int64_t>(film_values);
    s.s1 = r.get_array<double>(pixels);
    s.s2 = r.get_array<double>(pixels);
    s.tile_samples = r.get_array<uint32_t>(tiles);
    return c;
}

Checkpoint read_checkpoint(const std::string& path) {
    return decode_checkpoint(read_input_file(path, "checkpoint", kMaxBinaryFileBytes), path);
}

}  // namespace vitrail::render
