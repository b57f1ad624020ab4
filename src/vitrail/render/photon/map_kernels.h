#pragma once
// The camera-side kernels of photon mapping over path-state records: radiance estimates from
// the photon maps at a camera path's first non-specular vertex, and the final-gathering rays
// (records of kind Gather) whose first non-specular hit reads the global map. Like
// render/kernels.h they never touch an acceleration structure: the caller intersects and
// passes the surface, and names the maps that hold the photons around it (the whole scene's,
// or one sub-domain's own photons plus its ghosts), so the one-domain renderer and the domain
// decomposition add the same contributions to the film.
//
// A Gather record: beta = camera throughput x BSDF weight / rays (Jensen 2001, §9.3.4: the
// mean over the gathering rays, each deposited on its own); branch = 0x40000000 |
// camera depth << 16 | ray index (its random stream with pixel and sample, and the camera depth
// for the path-length rule); depth = specular bounces so far; medium, prev_prim and lambda_u /
// kFlagSecondaryDropped as for camera paths.
#include <cstdint>
#include <vector>

#include "vitrail/render/film.h"
#include "vitrail/render/kernels.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/scene/scene.h"

namespace vitrail::render::photon {

// The maps a camera vertex reads (nullptr: none).
struct MapSet {
    const PhotonMap* global = nullptr;
    const PhotonMap* caustic = nullptr;
};

struct MapSettings {
    uint32_t pass = 0;        // photon pass whose wavelength groups the camera samples share
    int knn = 0;              // 0: every photon within the radius
    float global_radius = 0;  // m
    uint8_t global_mask = 0;  // photon flags the global estimate counts
    int fg_rays = 0;          // > 0: the global map is read through final gathering
    float caustic_radius = 0;
    bool caustic = false;  // a caustic map is read
    // The largest distance from a query point at which a photon can count (the ghost halo).
    float halo_m() const { return std::max(global_radius, caustic ? caustic_radius : 0.0f); }
};

struct MapCounters {
    uint64_t lookups = 0, gather_rays = 0, deposits = 0, invalid_samples = 0;
    MapCounters& operator+=(const MapCounters& o) {
        lookups += o.lookups;
        gather_rays += o.gather_rays;
        deposits += o.deposits;
        invalid_samples += o.invalid_samples;
        return *this;
    }
};

// Wavelength group of a camera sample: the pixel's hash rotates the groups so that
// neighbouring pixels see different wavelengths (colour noise becomes fine-grained).
int camera_group(uint32_t pixel, uint32_t sample);

class MapKernels {
public:
    MapKernels(const scene::Scene& scene, const Kernels& kernels, Film& film, const MapSettings& settings);

    const MapSettings& settings() const { return m_set; }
    // A camera path whose hero wavelengths are those of its photon group in this pass.
    PathState camera_path(uint32_t x, uint32_t y, uint32_t sample) const;
    // Whether the camera vertex of `ps` at a surface of material `mat` reads the maps.
    bool reads_maps(const PathState& ps, const scene::Material& mat) const;
    // At a camera path's first non-specular vertex: the caustic estimate and the global one
    // (deposited), or final-gathering records appended to `gather`.
    void at_vertex(const PathState& ps, const scene::SurfacePoint& sp, const MapSet& maps,
                   std::vector<PathState>& gather, MapCounters& c) const;
    // A gathering segment's closest hit (nullptr: none): the global estimate at a non-specular
    // surface, or the next segment after a specular bounce appended to `next`.
    void gather_step(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, const MapSet& maps,
                     std::vector<PathState>& next, MapCounters& c) const;
    // Any camera-pass segment's closest hit (nullptr: none): gather_step for a gathering ray;
    // for a camera path the map estimates where reads_maps says so, then the direct kernels.
    // `maps`: those of where the hit is (unused for a miss).
    void step(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, const MapSet& maps,
              std::vector<PathState>& shadows, std::vector<PathState>& next, KernelCounters& kc, MapCounters& c) const;

private:
    // max_vertex: the photons whose vertex number exceeds it make a path longer than max_depth
    // (docs/photon-mapping.md, "Agreement": path length).
    spectral::SampledSpectrum estimate(const PhotonMap& map, float radius, uint8_t mask, int group,
                                       const scene::SurfacePoint& sp, const scene::Material& mat, Vec3f wo_world,
                                       const spectral::SampledWavelengths& w, int max_vertex, MapCounters& c) const;
    void deposit(const PathState& ps, const spectral::SampledSpectrum& L, const spectral::SampledWavelengths& w,
                 MapCounters& c) const;

    const scene::Scene& m_scene;
    const Kernels& m_kernels;
    Film& m_film;
    MapSettings m_set;
};

}  // namespace vitrail::render::photon
