#pragma once
// Photon records and photon maps stored by spatial region (a hash grid of cubic cells).
//
// A Photon is a plain 48-byte record (docs/architecture.md "Why path states"): position, incoming
// direction, power at the 4 hero wavelengths of its wavelength group, and a unique key
// (pass, photon index, bounce). Nothing in it points anywhere, so a sub-domain can be given
// exactly its own photons plus a halo of ghosts (PhotonMap::region).
//
// The map sorts the photons by (wavelength group, cell, key) and indexes every non-empty cell
// in an open-addressing hash table; a query visits the cells overlapping its sphere. Results
// never depend on the order the photons were traced in: ties in k-nearest searches break by
// photon key and the selected photons are summed in key order (docs/ddm.md "Why the image is bit-identical").
#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "vitrail/core/math.h"

namespace vitrail::render::photon {

// Photons of one render are split into wavelength groups: a group shares its 4 hero
// wavelengths, and a camera sample looks only at the photons of its own group, so that photon
// power and camera throughput refer to the same wavelengths (see docs/photon-mapping.md).
inline constexpr int kWavelengthGroups = 16;

enum PhotonFlags : uint8_t {
    kPhotonDirect = 1,     // light -> (thin-glass pass-through)* -> here: ray tracing computes this
    kPhotonCaustic = 2,    // light -> specular+ -> here
    kPhotonIndirect = 4,   // at least one diffuse bounce before
    kPhotonGhost = 8,      // a halo copy owned by another region
    kPhotonHeroOnly = 16,  // a dispersive refraction left only the hero wavelength (power[0])
};

struct Photon {
    float p[3];       // position, m
    float power[4];   // W per nm at the group's 4 wavelengths (already divided by photons emitted)
    uint8_t vertex;   // this hit's number among the photon's scattering vertices (1 = the first)
    uint8_t unused;
    uint16_t n_oct;   // surface normal on the side the photon arrived from, octahedral 2 x 8 bit
    uint64_t key;     // (pass << 44) | (photon index << 5) | bounce: unique, orders sums
    uint32_t wi_oct;  // unit direction toward where the photon came from, octahedral 2 x 16 bit
    uint8_t group;    // wavelength group
    uint8_t flags;    // PhotonFlags
    uint16_t reserved;

    Vec3f position() const { return {p[0], p[1], p[2]}; }
};
static_assert(std::is_trivially_copyable_v<Photon>);
static_assert(sizeof(Photon) == 48);

uint64_t photon_key(uint32_t pass, uint64_t index, uint32_t bounce);
// Appends the key of the cube of side s (a grid aligned on the origin) each photon lies in.
void append_cell_keys(std::span<const Photon> photons, float s, std::vector<uint64_t>& keys);
uint32_t encode_direction(Vec3f d);
Vec3f decode_direction(uint32_t oct);
// The same at 8 bits per coordinate (surface normals: about 1 degree, enough for a normal test).
uint16_t encode_normal(Vec3f n);
Vec3f decode_normal(uint16_t oct);

enum class Filter {
    Uniform,       // K = 1 / (pi r^2)
    Cone,          // Jensen 2001, eq. 7.10 with k = 1: w = 1 - d/r, normalised by 1 / (1 - 2/3)
    Epanechnikov,  // K = 2 / (pi r^2) (1 - d^2 / r^2) (Silverman 1986, 2-d)
};
// Kernel value at distance^2 d2 for radius^2 r2 (integrates to 1 over the disk).
float filter_weight(Filter f, float d2, float r2);

struct PhotonQuery {
    Vec3f p;
    float radius_m;  // fixed radius, or the hard cap of a k-nearest search
    int knn = 0;     // 0: every photon within radius_m
    uint8_t group = 0;
    uint8_t flag_mask = 0xff;  // only photons with (flags & mask) != 0
    // Only photons whose surface normal n' has n . n' > min_cos (the photon-map normal test,
    // Jensen 2001 §7.3: the far face of a thin wall is not read); min_cos < -1: no test.
    Vec3f n{0, 0, 0};
    float min_cos = -2.0f;
};

class PhotonMap {
public:
    PhotonMap() = default;
    // cell_size_m: at least the largest query radius used (queries visit 3^3 cells or more).
    // knn > 0: the map answers k-nearest queries of about that k; its cells are then halved
    // (down to 1/4096 of cell_size_m) until they hold about 2 k photons on average, and a query
    // searches outward from the point (query()), so a large radius cap (Virtuelium's 20 m)
    // does not make every query read every photon.
    PhotonMap(std::vector<Photon> photons, float cell_size_m, int knn = 0);

    size_t size() const { return m_photons.size(); }
    bool empty() const { return m_photons.empty(); }
    float cell_size() const { return m_cell; }
    std::span<const Photon> photons() const { return m_photons; }
    size_t memory_bytes() const;

    // The photons the query selects, in key order; radius2_out: the squared radius the
    // estimate must normalise by (the k-th distance, or radius_m^2 when fewer are found).
    void query(const PhotonQuery& q, std::vector<const Photon*>& out, float& radius2_out) const;

    // The photons of region `box` (flags unchanged) plus ghost copies (kPhotonGhost) of those
    // within halo_m outside it: what one sub-domain needs for queries inside `box` with radii
    // up to halo_m (docs/ddm.md "Photon mapping").
    PhotonMap region(const Bounds3f& box, float halo_m) const;

    // Precomputed irradiance (Christensen 1999, "Faster Photon Map Global Illumination", JGT
    // 4(3)): at every `stride`-th photon (chosen by a hash of its key, so the subset is the same
    // in every sub-domain), the irradiance E = sum_p Phi_p K(d_p) of the photons the query `q`
    // selects around it (q.p, q.n and q.group are the photon's own; the normal test with the
    // photon's normal), stored as a record of the same photon with power = E (W m^-2 nm^-1 at
    // its group's 4 wavelengths) in a map of its own (irradiance()). Each estimate reads only
    // this map, so the result is a pure function of its photons: computed in parallel, the
    // same for any thread count and in a sub-domain whose halo covers the estimates.
    void precompute_irradiance(const PhotonQuery& q, Filter filter, int stride);
    // The precomputed irradiance records (nullptr: none).
    const PhotonMap* irradiance() const { return m_irradiance.get(); }

private:
    struct Cell {
        uint64_t key = ~0ull;  // hash-grid key, ~0: empty slot
        uint32_t begin = 0, count = 0;
    };
    uint64_t cell_key(int x, int y, int z, int group) const;
    const Cell* find(uint64_t key) const;
    // Appends every photon within radius r of q.p that passes q's group and flags.
    void gather(const PhotonQuery& q, float r, std::vector<std::pair<float, const Photon*>>& cand) const;

    std::vector<Photon> m_photons;  // sorted by (cell key, photon key)
    std::vector<Cell> m_table;      // open addressing, power-of-two size
    float m_cell = 1.0f, m_inv_cell = 1.0f;
    std::shared_ptr<const PhotonMap> m_irradiance;
};

}  // namespace vitrail::render::photon
