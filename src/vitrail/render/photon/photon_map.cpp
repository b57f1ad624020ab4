#include "vitrail/render/photon/photon_map.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

#include "vitrail/core/rng.h"

namespace vitrail::render::photon {
namespace {

constexpr int kCoordBits = 20;
constexpr int kCoordBias = 1 << (kCoordBits - 1);

int cell_coord(float x, float inv_cell) {
    const float c = std::floor(x * inv_cell);
    return static_cast<int>(std::clamp(c, float(-kCoordBias), float(kCoordBias - 1)));
}

float sign_not_zero(float v) { return v >= 0 ? 1.0f : -1.0f; }

constexpr uint32_t kNormalMax = 254;

}  // namespace

uint64_t photon_key(uint32_t pass, uint64_t index, uint32_t bounce) {
    return (uint64_t(pass) << 44) | ((index & ((1ull << 39) - 1)) << 5) | (bounce & 31u);
}

namespace {

// The octahedron's lower half folded over the upper one (and back: the map is its own inverse).
void fold(float& u, float& v) {
    const float pu = (1.0f - std::fabs(v)) * sign_not_zero(u);
    const float pv = (1.0f - std::fabs(u)) * sign_not_zero(v);
    u = pu;
    v = pv;
}

// Octahedral encoding (Cigolle et al. 2014, "A Survey of Efficient Representations for
// Independent Unit Vectors", JCGT 3(2), listing 1), `bits` per coordinate, codes 0 ... kMax.
// Normals use an even kMax (254 of 8 bits), so that 0 is a code: an axis-aligned normal is
// exact, and the normal test rejects a perpendicular surface's photons on both sides alike.
template <int bits, uint32_t kMax>
uint32_t encode_octahedral(Vec3f d) {
    const float l1 = std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z);
    float u = d.x / l1, v = d.y / l1;
    if (d.z < 0) fold(u, v);
    auto q = [](float x) {
        return static_cast<uint32_t>(std::lround((std::clamp(x, -1.0f, 1.0f) * 0.5f + 0.5f) * float(kMax)));
    };
    return q(u) | (q(v) << bits);
}

// The decoded direction, not normalised.
template <int bits, uint32_t kMax>
Vec3f unfold_octahedral(uint32_t oct) {
    constexpr uint32_t kMask = (1u << bits) - 1;
    float u = (oct & kMask) / float(kMax) * 2.0f - 1.0f;
    float v = ((oct >> bits) & kMask) / float(kMax) * 2.0f - 1.0f;
    const float z = 1.0f - std::fabs(u) - std::fabs(v);
    if (z < 0) fold(u, v);
    return {u, v, z};
}

// n . q > c for the normal of an encode_normal() code and a unit q, without normalising n:
// n . q > c |n|, squared on the side where the sign allows it.
bool normal_within(uint16_t oct, Vec3f q, float c) {
    const Vec3f n = unfold_octahedral<8, kNormalMax>(oct);
    const float d = dot(n, q), cc_len2 = c * c * dot(n, n);
    return c >= 0 ? (d > 0 && d * d > cc_len2) : (d >= 0 || d * d < cc_len2);
}

}  // namespace

uint32_t encode_direction(Vec3f d) { return encode_octahedral<16, 65535>(d); }
Vec3f decode_direction(uint32_t oct) { return normalize(unfold_octahedral<16, 65535>(oct)); }
uint16_t encode_normal(Vec3f n) { return static_cast<uint16_t>(encode_octahedral<8, kNormalMax>(n)); }
Vec3f decode_normal(uint16_t oct) { return normalize(unfold_octahedral<8, kNormalMax>(oct)); }

void append_cell_keys(std::span<const Photon> v, float s, std::vector<uint64_t>& keys) {
    const float inv = 1.0f / s;
    auto q = [&](float x) {
        return static_cast<uint64_t>(std::clamp(std::floor(x * inv) + 1048576.0f, 0.0f, 2097151.0f));
    };
    for (const Photon& ph : v) keys.push_back((q(ph.p[0]) << 42) | (q(ph.p[1]) << 21) | q(ph.p[2]));
}

float filter_weight(Filter f, float d2, float r2) {
    if (!(d2 <= r2) || !(r2 > 0)) return 0.0f;
    const float inv_area = 1.0f / (kPi * r2);
    switch (f) {
        case Filter::Uniform: return inv_area;
        case Filter::Cone: return 3.0f * (1.0f - std::sqrt(d2 / r2)) * inv_area;  // 1 / (1 - 2/3) = 3
        case Filter::Epanechnikov: return 2.0f * (1.0f - d2 / r2) * inv_area;
    }
    return 0.0f;
}

uint64_t PhotonMap::cell_key(int x, int y, int z, int group) const {
    const uint64_t mask = (1ull << kCoordBits) - 1;
    return (uint64_t(group & 15) << 60) | ((uint64_t(x + kCoordBias) & mask) << 40) |
           ((uint64_t(y + kCoordBias) & mask) << 20) | (uint64_t(z + kCoordBias) & mask);
}

PhotonMap::PhotonMap(std::vector<Photon> photons, float cell_size_m, int knn)
    : m_photons(std::move(photons)), m_cell(cell_size_m), m_inv_cell(1.0f / cell_size_m) {
    if (m_photons.empty()) return;
    if (knn > 0) {
        // Photons lie on surfaces: halving the cell about quadruples the occupied cells. Stop at
        // about 2k photons per occupied cell (a k-nearest query then reads a few cells).
        const double target = 2.0 * knn;
        std::vector<uint64_t> keys;
        for (int halvings = 0; halvings < 12; ++halvings) {
            keys.clear();
            append_cell_keys(m_photons, m_cell, keys);
            std::sort(keys.begin(), keys.end());
            const size_t cells = static_cast<size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
            if (static_cast<double>(m_photons.size()) / static_cast<double>(cells) <= target) break;
            m_cell *= 0.5f;
        }
        m_inv_cell = 1.0f / m_cell;
    }
    auto key_of = [&](const Photon& ph) {
        return cell_key(cell_coord(ph.p[0], m_inv_cell), cell_coord(ph.p[1], m_inv_cell),
                        cell_coord(ph.p[2], m_inv_cell), ph.group);
    };
    // Sort by (cell, photon key): the layout depends only on the set of photons.
    struct Entry {
        uint64_t cell, key;
        uint32_t index;
    };
    std::vector<Entry> order(m_photons.size());
    for (size_t i = 0; i < m_photons.size(); ++i)
        order[i] = {key_of(m_photons[i]), m_photons[i].key, static_cast<uint32_t>(i)};
    tbb::parallel_sort(order.begin(), order.end(), [](const Entry& a, const Entry& b) {
        return a.cell != b.cell ? a.cell < b.cell : a.key < b.key;
    });
    std::vector<Photon> sorted(m_photons.size());
    size_t cells = 0;
    for (size_t i = 0; i < order.size(); ++i) {
        sorted[i] = m_photons[order[i].index];
        if (i == 0 || order[i].cell != order[i - 1].cell) ++cells;
    }
    m_photons = std::move(sorted);
    m_table.assign(std::bit_ceil(std::max<size_t>(16, 2 * cells)), Cell{});
    const size_t mask = m_table.size() - 1;
    for (size_t i = 0; i < order.size();) {
        size_t j = i;
        while (j < order.size() && order[j].cell == order[i].cell) ++j;
        size_t slot = mix64(order[i].cell) & mask;
        while (m_table[slot].key != ~0ull) slot = (slot + 1) & mask;
        m_table[slot] = {order[i].cell, static_cast<uint32_t>(i), static_cast<uint32_t>(j - i)};
        i = j;
    }
}

const PhotonMap::Cell* PhotonMap::find(uint64_t key) const {
    if (m_table.empty()) return nullptr;
    const size_t mask = m_table.size() - 1;
    for (size_t slot = mix64(key) & mask;; slot = (slot + 1) & mask) {
        const Cell& c = m_table[slot];
        if (c.key == key) return &c;
        if (c.key == ~0ull) return nullptr;
    }
}

size_t PhotonMap::memory_bytes() const {
    return m_photons.capacity() * sizeof(Photon) + m_table.capacity() * sizeof(Cell) +
           (m_irradiance ? m_irradiance->memory_bytes() : 0);
}

void PhotonMap::gather(const PhotonQuery& q, float r, std::vector<std::pair<float, const Photon*>>& cand) const {
    const float r2 = r * r;
    const int x0 = cell_coord(q.p.x - r, m_inv_cell), x1 = cell_coord(q.p.x + r, m_inv_cell);
    const int y0 = cell_coord(q.p.y - r, m_inv_cell), y1 = cell_coord(q.p.y + r, m_inv_cell);
    const int z0 = cell_coord(q.p.z - r, m_inv_cell), z1 = cell_coord(q.p.z + r, m_inv_cell);
    const bool normal_test = q.min_cos >= -1.0f;
    auto test = [&](const Photon& ph) {
        if (!(ph.flags & q.flag_mask)) return;
        const float dx = ph.p[0] - q.p.x, dy = ph.p[1] - q.p.y, dz = ph.p[2] - q.p.z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (!(d2 <= r2)) return;
        if (normal_test && !normal_within(ph.n_oct, q.n, q.min_cos)) return;
        cand.push_back({d2, &ph});
    };
    // A radius of many cells (a k-nearest search that found too few photons nearby goes out to
    // its cap) visits more cells than there are photons: read the photons instead. The set is
    // the same; query() orders it.
    const double cells = double(x1 - x0 + 1) * double(y1 - y0 + 1) * double(z1 - z0 + 1);
    if (cells > static_cast<double>(m_photons.size())) {
        for (const Photon& ph : m_photons)
            if (ph.group == q.group) test(ph);
        return;
    }
    for (int x = x0; x <= x1; ++x)
        for (int y = y0; y <= y1; ++y)
            for (int z = z0; z <= z1; ++z) {
                const Cell* c = find(cell_key(x, y, z, q.group));
                if (!c) continue;
                for (uint32_t i = c->begin; i < c->begin + c->count; ++i) test(m_photons[i]);
            }
}

void PhotonMap::query(const PhotonQuery& q, std::vector<const Photon*>& out, float& radius2_out) const {
    out.clear();
    const float r = q.radius_m, r2 = r * r;
    radius2_out = r2;
    if (m_photons.empty() || !(r > 0)) return;
    thread_local std::vector<std::pair<float, const Photon*>> cand;
    cand.clear();
    if (q.knn > 0) {
        // Outward: every photon within s of the point, s doubling from one cell to the cap r.
        // Once more than k are within s, the k nearest are among them (any other is farther
        // than s) and the search of the whole radius also finds more than k, so the set, the
        // radius and the image are the same as its.
        for (float s = std::min(r, m_cell);; s = std::min(r, 2.0f * s)) {
            cand.clear();
            gather(q, s, cand);
            if (cand.size() > static_cast<size_t>(q.knn) || s >= r) break;
        }
    } else {
        gather(q, r, cand);
    }
    if (q.knn > 0 && cand.size() > static_cast<size_t>(q.knn)) {
        // k nearest; equal distances break by photon key (docs/ddm.md "Why the image is bit-identical").
        auto less = [](const auto& a, const auto& b) {
            if (a.first != b.first) return a.first < b.first;
            return a.second->key < b.second->key;
        };
        std::nth_element(cand.begin(), cand.begin() + (q.knn - 1), cand.end(), less);
        radius2_out = cand[q.knn - 1].first;
        cand.resize(q.knn);
    }
    out.reserve(cand.size());
    for (const auto& c : cand) out.push_back(c.second);
    std::sort(out.begin(), out.end(), [](const Photon* a, const Photon* b) { return a->key < b->key; });
}

void PhotonMap::precompute_irradiance(const PhotonQuery& q0, Filter filter, int stride) {
    // Irradiance records are meant for a nearest search (k = 1): cells of about
    // 2 x kCellRecords records.
    constexpr int kCellRecords = 2;
    std::vector<uint32_t> at;
    const uint64_t n = static_cast<uint64_t>(std::max(1, stride));
    for (size_t i = 0; i < m_photons.size(); ++i)
        if (mix64(m_photons[i].key) % n == 0) at.push_back(static_cast<uint32_t>(i));
    std::vector<Photon> records(at.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, at.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
        std::vector<const Photon*> found;
        for (size_t k = range.begin(); k != range.end(); ++k) {
            Photon rec = m_photons[at[k]];
            PhotonQuery q = q0;
            q.p = rec.position();
            q.n = decode_normal(rec.n_oct);
            q.group = rec.group;
            // Leave the photon itself out (and take one more neighbour): at a photon the estimate
            // that counts it is biased up by its own power at the kernel's peak (+1.5 % on the
            // built-in nave, +5 % at k = 20).
            if (q.knn > 0) ++q.knn;
            float r2 = 0;
            query(q, found, r2);
            float e[4] = {0, 0, 0, 0};
            for (const Photon* ph : found) {  // key order (query)
                if (ph->key == rec.key) continue;
                // Photons that arrived from the other side of the surface add no irradiance.
                if (!(dot(decode_direction(ph->wi_oct), q.n) > 0)) continue;
                const float dx = ph->p[0] - q.p.x, dy = ph->p[1] - q.p.y, dz = ph->p[2] - q.p.z;
                const float w = filter_weight(filter, dx * dx + dy * dy + dz * dz, r2);
                for (int j = 0; j < 4; ++j) e[j] += ph->power[j] * w;
            }
            for (int j = 0; j < 4; ++j) rec.power[j] = e[j];
            records[k] = rec;
        }
    });
    m_irradiance = std::make_shared<const PhotonMap>(std::move(records), m_cell, kCellRecords);
}

PhotonMap PhotonMap::region(const Bounds3f& box, float halo_m) const {
    std::vector<Photon> sel;
    for (const Photon& ph : m_photons) {
        const Vec3f p = ph.position();
        if (box.contains(p)) {
            sel.push_back(ph);
            continue;
        }
        // Sphere-box test: distance from p to the box.
        const Vec3f d = vmax(vmax(box.lo - p, p - box.hi), Vec3f{0, 0, 0});
        if (dot(d, d) <= halo_m * halo_m) {
            Photon g = ph;
            g.flags |= kPhotonGhost;
            sel.push_back(g);
        }
    }
    return PhotonMap(std::move(sel), m_cell);
}

}  // namespace vitrail::render::photon
