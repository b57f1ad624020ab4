// Hits that do not depend on the BVH: the same ray and triangle give the same answer (hit or
// miss, t, u, v) whatever else the Accel holds, and occluded() agrees with intersect(). Issue
// 15: a shadow ray grazing a wall's edge by 1e-7 was a hit for Embree's own triangle test
// when the triangle sat alone in a leaf and a miss when a box tight on that edge was tested
// first (docs/ddm.md, determinism).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "vitrail/geometry/accel.h"

namespace vitrail::geometry {
namespace {

// Triangles as a soup with their global ids; an Accel over any subset (re-indexed, as a
// sub-model stores them).
struct Soup {
    std::vector<Vec3f> v;  // 3 per triangle
    size_t size() const { return v.size() / 3; }
    void add(Vec3f a, Vec3f b, Vec3f c) { v.insert(v.end(), {a, b, c}); }
};

struct SubsetAccel {
    std::vector<float> positions;
    std::vector<uint32_t> indices, global;
    std::unique_ptr<Accel> accel;
    SubsetAccel(const Soup& s, const std::vector<uint32_t>& tris) : global(tris) {
        for (uint32_t t : tris)
            for (int k = 0; k < 3; ++k) {
                const Vec3f p = s.v[3 * t + k];
                positions.insert(positions.end(), {p.x, p.y, p.z});
                indices.push_back(static_cast<uint32_t>(indices.size()));
            }
        positions.push_back(0.0f);
        accel = std::make_unique<Accel>();
        accel->add_mesh({positions.data(), indices.size(), indices.data(), tris.size(), global.data(), 0});
        accel->commit();
    }
    // Global id of the hit, or kInvalidId.
    uint32_t id(const Hit& h) const { return h.valid() ? global[h.prim] : kInvalidId; }
};

uint32_t bits(float f) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}

// The same answer, bit for bit.
void expect_same(const SubsetAccel& a, const Hit& ha, const SubsetAccel& b, const Hit& hb, const char* what) {
    ASSERT_EQ(a.id(ha), b.id(hb)) << what;
    if (!ha.valid()) return;
    EXPECT_EQ(bits(ha.t), bits(hb.t)) << what;
    EXPECT_EQ(bits(ha.u), bits(hb.u)) << what;
    EXPECT_EQ(bits(ha.v), bits(hb.v)) << what;
}

TEST(AccelBvhIndependence, IssueFifteenRayGrazingAWallEdge) {
    // The nave's triangles 49063..49067 (a wall at x = 12.53 and the slope above it) and the
    // shadow ray of issue 15, which passes 1e-7 (in barycentrics, double precision) outside
    // the edge y = -5.95 of triangle 49065.
    Soup s;
    const float x0 = 0x1.90fd9cp+3f, x1 = 0x1.904bp+3f, ya = -0x1.433334p+2f, yb = -0x1.7ccccep+2f;
    const float z1 = 0x1.bf0c3p-2f, z2 = 0x1.833334p+2f, z3 = 0x1.9f017cp+2f;
    s.add({x0, ya, 0}, {x0, yb, 0}, {x0, yb, z1});
    s.add({x0, ya, z1}, {x0, yb, z2}, {x0, ya, z2});
    s.add({x0, ya, z1}, {x0, yb, z1}, {x0, yb, z2});  // 49065
    s.add({x0, ya, z2}, {x1, yb, z3}, {x1, ya, z3});
    s.add({x0, ya, z2}, {x0, yb, z2}, {x1, yb, z3});
    const Ray ray{{0x1.8f667ep+3f, -0x1.78817p+2f, 0x1.623b26p+0f},
                  {0x1.c5a7f2p-2f, -0x1.3242ap-1f, 0x1.55e73p-1f},
                  0.0f,
                  kInfinity};
    const SubsetAccel alone(s, {2}), all(s, {0, 1, 2, 3, 4}), pair(s, {1, 2});
    const Hit h_alone = alone.accel->intersect(ray), h_all = all.accel->intersect(ray),
              h_pair = pair.accel->intersect(ray);
    expect_same(alone, h_alone, all, h_all, "alone vs all five");
    expect_same(alone, h_alone, pair, h_pair, "alone vs pair");
    EXPECT_FALSE(h_all.valid()) << "the ray passes outside the triangle (double precision: w = -1.03e-7)";
    EXPECT_EQ(all.accel->occluded(ray), h_all.valid());
    EXPECT_EQ(alone.accel->occluded(ray), h_alone.valid());
}

TEST(AccelBvhIndependence, RandomEdgeGrazingRaysAgreeOverSubsets) {
    // A jittered wall of 12 x 12 quads (288 triangles) at x ~ 12.5 (coordinates like the
    // nave's), and rays aimed within 1e-5 of a random edge of a random triangle, from random
    // directions (a quarter nearly along the wall). Each ray's closest hit in an Accel over a
    // random subset of the triangles must be the nearest (lowest id on ties) of the hits in
    // one-triangle Accels: whatever the BVH groups together, each triangle answers the same.
    std::mt19937 g(2026);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    const int n = 12;
    std::vector<Vec3f> grid;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            grid.push_back({12.53f + 0.02f * (U(g) - 0.5f), -5.95f + 0.9f * i / n, 0.43f + 5.6f * j / n});
    Soup s;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const Vec3f a = grid[j * (n + 1) + i], b = grid[j * (n + 1) + i + 1], c = grid[(j + 1) * (n + 1) + i + 1],
                        d = grid[(j + 1) * (n + 1) + i];
            s.add(a, b, c);
            s.add(a, c, d);
        }
    std::vector<std::unique_ptr<SubsetAccel>> single;
    for (uint32_t t = 0; t < s.size(); ++t)
        single.push_back(std::make_unique<SubsetAccel>(s, std::vector<uint32_t>{t}));
    std::vector<std::unique_ptr<SubsetAccel>> subsets;
    for (int k = 0; k < 6; ++k) {
        std::vector<uint32_t> tris;
        const float keep = 0.15f + 0.17f * k;
        for (uint32_t t = 0; t < s.size(); ++t)
            if (U(g) < keep || k == 5) tris.push_back(t);
        subsets.push_back(std::make_unique<SubsetAccel>(s, tris));
    }
    int hits = 0, misses = 0;
    for (int r = 0; r < 4000; ++r) {
        const uint32_t t = std::uniform_int_distribution<uint32_t>(0, uint32_t(s.size() - 1))(g);
        const int e = std::uniform_int_distribution<int>(0, 2)(g);
        const Vec3f a = s.v[3 * t + e], b = s.v[3 * t + (e + 1) % 3], c = s.v[3 * t + (e + 2) % 3];
        const Vec3f on = a + (b - a) * U(g);
        // Off the edge in the triangle's plane, outwards (away from c) or inwards, by 1e-8 to
        // 1e-5 m (log-uniform): Embree's own test accepts up to ~1e-7 outside.
        const Vec3f ab = normalize(b - a);
        Vec3f out = (on - c) - ab * dot(on - c, ab);
        out = normalize(out);
        const float off = (U(g) < 0.5f ? -1.0f : 1.0f) * std::pow(10.0f, -8.0f + 3.0f * U(g));
        const Vec3f target = on + out * off;
        // Every fourth ray nearly along the wall: 1e-6 to 1e-1 rad off its plane (log-uniform).
        Vec3f dir = normalize(Vec3f{U(g) - 0.5f, U(g) - 0.5f, U(g) - 0.5f});
        if (std::fabs(dir.x) < 0.05f) dir = normalize(Vec3f{0.3f, dir.y, dir.z});
        if (r % 4 == 3) {
            const float along = std::pow(10.0f, -6.0f + 5.0f * U(g));
            dir = normalize(Vec3f{std::copysign(std::sin(along), dir.x),
                                  dir.y * std::cos(along) / std::hypot(dir.y, dir.z),
                                  dir.z * std::cos(along) / std::hypot(dir.y, dir.z)});
        }
        const Ray ray{target - dir * (0.05f + 3.0f * U(g)), dir, 0.0f, kInfinity};
        // The reference: nearest over the one-triangle Accels, lowest id on ties.
        Hit best;
        uint32_t best_id = kInvalidId;
        for (uint32_t q = 0; q < s.size(); ++q) {
            const Hit h = single[q]->accel->intersect(ray);
            if (h.valid() && (h.t < best.t || (h.t == best.t && q < best_id))) best = h, best_id = q;
        }
        for (const auto& sub : subsets) {
            Hit want;
            uint32_t want_id = kInvalidId;
            for (uint32_t q : sub->global) {
                const Hit h = single[q]->accel->intersect(ray);
                if (h.valid() && (h.t < want.t || (h.t == want.t && q < want_id))) want = h, want_id = q;
            }
            const Hit got = sub->accel->intersect(ray);
            ASSERT_EQ(sub->id(got), want_id) << "ray " << r << " subset of " << sub->global.size();
            if (want.valid()) {
                EXPECT_EQ(bits(got.t), bits(want.t)) << "ray " << r;
                EXPECT_EQ(bits(got.u), bits(want.u)) << "ray " << r;
                EXPECT_EQ(bits(got.v), bits(want.v)) << "ray " << r;
            }
            EXPECT_EQ(sub->accel->occluded(ray), got.valid()) << "ray " << r;
            std::vector<Hit> batch(1);
            sub->accel->intersect(std::span<const Ray>(&ray, 1), batch);
            EXPECT_EQ(sub->id(batch[0]), want_id) << "ray " << r << " (batch)";
        }
        (best.valid() ? hits : misses)++;
    }
    // Both answers occur often: the rays do test the edges.
    EXPECT_GT(hits, 1000);
    EXPECT_GT(misses, 100);
}

}  // namespace
}  // namespace vitrail::geometry
