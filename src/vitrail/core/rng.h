#pragma once
// Counter-based random numbers: every value is a hash of (seed, sample identity, branch,
// dimension), never of a thread or a schedule, so an image is the same whatever the thread
// count, the sub-domain count or the MPI ranks (docs/architecture.md, docs/ddm.md "Why the image is bit-identical").
#include <cstdint>

namespace vitrail {

// SplitMix64 finaliser (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number
// generators", OOPSLA): a bijective 64-bit mixer with full avalanche.
constexpr uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

constexpr uint64_t hash_combine(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b)); }

// A float in [0, 1) from the top 24 bits of a hash.
constexpr float to_unit_float(uint64_t h) { return static_cast<float>(h >> 40) * 0x1p-24f; }

// A stream of uniform numbers for one path branch: u_i = H(stream, i). `stream` folds the
// seed and the sample's identity (pixel, sample index, kind, branch); `dim` is the position
// in the stream (the integrators derive it from the path depth, render/kernels.cpp).
struct KeyedRng {
    uint64_t stream = 0;
    uint32_t dim = 0;

    static constexpr uint64_t make_stream(uint64_t seed, uint64_t key, uint64_t branch) {
        return hash_combine(hash_combine(mix64(seed), key), branch);
    }
    float next() { return to_unit_float(hash_combine(stream, dim++)); }
};

}  // namespace vitrail
