#pragma once
// The photon integrator's photon maps in a file (`vitrail render --save-photons FILE` /
// `--load-photons FILE`, Virtuelium's --save-init; docs/photon-mapping.md, "Saved photon maps"):
// the global and caustic photons of the photon pass, written after it, and read instead of
// tracing it. The camera pass that follows is the same as after tracing them, so the image is
// bit-identical to the render that saved them (the maps sort photons by key, render/photon/
// photon_map.h: the order they were traced or read in does not matter).
//
// The file carries a fingerprint of everything the photon pass reads (the caller's scene id —
// `vitrail render` hashes the scene file and counts its triangles —, the wavelength range and
// groups, seed, depths, photon count, which photons each map keeps, and a probe of the emitter:
// the first rays and powers of evenly spaced photons, which changes with the lights, the sun's
// time and the geometry they aim at); a file whose fingerprint differs is refused.
//
// Layout (every integer little-endian):
//   8 bytes   magic "VTRPHOT\0"
//   u32       version (kPhotonFileVersion), u32 0
//   u64 H, H bytes of JSON {"fingerprint": {...}, "global": G, "caustic": C, "rejected", "rays"}
//   u64 P = 45 (G + C), then G + C photons of 45 bytes: p[3], power[4] (float32), key (u64),
//       wi_oct (u32), group, flags, vertex (u8), n_oct (u16), sorted by key in each map
//   (version 1: 43-byte records without n_oct, refused: its photons have no normal)
//   u64       FNV-1a 64 of every byte before it
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vitrail/render/backend.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/photon/photon_tracer.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render::photon {

inline constexpr uint32_t kPhotonFileVersion = 2;
inline constexpr size_t kPhotonFileRecordBytes = 45;

struct PhotonFile {
    nlohmann::json fingerprint;
    uint64_t rejected = 0, rays = 0;  // the traced pass's counters
    std::vector<Photon> global, caustic;
};

// What the photon pass of `kernels` depends on (see above); scene_id: the caller's.
nlohmann::json photon_fingerprint(const scene::Scene& scene, const std::string& scene_id, const PhotonKernels& kernels);

std::string encode_photon_file(const PhotonFile& file);
// InputError naming the file (one line): not a photon file, another version, truncated, corrupt
// (checksum), inconsistent counts, or a photon no map can hold (non-finite, bad group or flags).
PhotonFile decode_photon_file(const std::string& bytes, const std::string& path);
// Atomically (core/paths.h write_file_atomically): on any error no file is left behind.
void write_photon_file(const std::string& path, const PhotonFile& file);
PhotonFile read_photon_file(const std::string& path);

// The photon integrator's photon pass: traced by the backend and, with options.save_photons,
// written there; or, with options.load_photons, read from there (refused, InputError, when its
// fingerprint is not this render's) and kept by the backend in place of traced photons.
PassPhotons photon_pass(const scene::Scene& scene, const RenderOptions& options, Backend& backend,
                        const PhotonKernels& kernels, RenderStats& stats);

}  // namespace vitrail::render::photon
