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

// Point i of the two-dimensional Sobol' (0, 2)-sequence (van der Corput's radical inverse in
// base 2, and Sobol's second dimension), each coordinate XOR-scrambled by a random 32-bit word
// (Kollig & Keller 2002, "Efficient multidimensional sampling", Computer Graphics Forum 21(3),
// §2.2 and Fig. 5): every prefix of 2^k points has one point in each of the 2^k elementary
// intervals of any shape, and with uniformly random scrambles each point is uniform on its own.
// Coordinates in [0, 1) with 24 bits.
constexpr uint32_t reverse_bits32(uint32_t v) {
    v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
    v = ((v >> 8) & 0x00ff00ffu) | ((v & 0x00ff00ffu) << 8);
    return (v >> 16) | (v << 16);
}
constexpr uint32_t sobol2_bits(uint32_t i, uint32_t scramble) {
    for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
        if (i & 1) scramble ^= v;
    return scramble;
}
struct Point2 {
    float x, y;
};
constexpr Point2 sobol02(uint32_t i, uint64_t scramble) {
    const uint32_t x = reverse_bits32(i) ^ static_cast<uint32_t>(scramble);
    const uint32_t y = sobol2_bits(i, static_cast<uint32_t>(scramble >> 32));
    return {static_cast<float>(x >> 8) * 0x1p-24f, static_cast<float>(y >> 8) * 0x1p-24f};
}

}  // namespace vitrail
