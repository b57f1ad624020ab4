// Accel::shadow, a shadow ray through thin panes as one occlusion query: the panes it crosses
// come back each once, in (t, global id) order, the same bit for bit whatever the BVH (the
// order and grouping of the triangles); anything else on the ray blocks it; past
// ShadowHits::kMaxPanes panes the query says so and a second one from past the last finds the rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

#include "vitrail/geometry/accel.h"

namespace vitrail::geometry {
namespace {

constexpr uint32_t kOpaque = 0, kPane = 1;
const uint8_t kPaneTable[2] = {0, 1};

// Horizontal unit squares (two triangles each, sharing the diagonal x = y) at heights z with
// a material each, as one soup of triangles with global ids 2 i, 2 i + 1.
struct Sheets {
    std::vector<float> z;
    std::vector<uint32_t> mat;
};

// An Accel over the triangles `tris` (global ids) of the sheets, one mesh per group of
// `per_mesh` triangles, in the given order.
struct SheetAccel {
    struct Mesh {
        std::vector<float> positions;
        std::vector<uint32_t> indices, global, material;
    };
    std::vector<Mesh> meshes;
    std::unique_ptr<Accel> accel;
    SheetAccel(const Sheets& s, const std::vector<uint32_t>& tris, size_t per_mesh) {
        for (size_t b = 0; b < tris.size(); b += per_mesh) {
            Mesh m;
            for (size_t k = b; k < std::min(tris.size(), b + per_mesh); ++k) {
                const uint32_t g = tris[k], sheet = g / 2;
                const float h = s.z[sheet];
                const float v[2][9] = {{0, 0, h, 1, 0, h, 1, 1, h}, {0, 0, h, 1, 1, h, 0, 1, h}};
                m.positions.insert(m.positions.end(), v[g % 2], v[g % 2] + 9);
                for (int i = 0; i < 3; ++i) m.indices.push_back(static_cast<uint32_t>(m.indices.size()));
                m.global.push_back(g);
                m.material.push_back(s.mat[sheet]);
            }
            m.positions.push_back(0.0f);
            meshes.push_back(std::move(m));
        }
        accel = std::make_unique<Accel>();
        for (const auto& m : meshes) {
            AccelMeshView v{m.positions.data(), m.indices.size(), m.indices.data(),
                            m.global.size(),    m.global.data(),  0};
            v.material = m.material.data();
            accel->add_mesh(v);
        }
        accel->commit();
    }
    ShadowHits shadow(const Ray& r, float lo = 0.0f, float hi = kInfinity) const {
        ShadowHits h;
        accel->shadow(r, lo, hi, kPaneTable, h);
        return h;
    }
};

uint32_t bits(float f) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}

std::vector<uint32_t> all_of(size_t n) {
    std::vector<uint32_t> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint32_t>(i);
    return v;
}

// Straight down through (x, y).
Ray down(float x, float y) { return {{x, y, 10.0f}, {0, 0, -1}, 0.0f, kInfinity}; }

TEST(AccelShadow, PanesComeBackOnceInRayOrderAndAnOpaqueSheetBlocks) {
    const Sheets s{{5, 3, 7, 1}, {kPane, kPane, kPane, kOpaque}};
    const SheetAccel a(s, all_of(8), 8);
    // Above the opaque sheet (t < 9): three panes, nearest first (z = 7, 5, 3: t = 3, 5, 7).
    Ray r = down(0.3f, 0.6f);
    r.t_hi = 8.0f;
    ShadowHits h = a.shadow(r);
    EXPECT_FALSE(h.blocked);
    EXPECT_FALSE(h.more);
    ASSERT_EQ(h.count, 3);
    EXPECT_FLOAT_EQ(h.panes[0].hit.t, 3.0f);
    EXPECT_FLOAT_EQ(h.panes[1].hit.t, 5.0f);
    EXPECT_FLOAT_EQ(h.panes[2].hit.t, 7.0f);
    EXPECT_EQ(h.panes[0].global, 5u);  // sheet 2 (z = 7), the triangle above the diagonal (y > x)
    EXPECT_EQ(h.panes[2].global, 3u);
    // On to the floor: blocked.
    r.t_hi = kInfinity;
    EXPECT_TRUE(a.shadow(r).blocked);
    // A pane window: only the panes in [4, 6) are collected; the floor still blocks.
    h = a.shadow(r, 4.0f, 6.0f);
    EXPECT_TRUE(h.blocked);
    r.t_hi = 8.0f;
    h = a.shadow(r, 4.0f, 6.0f);
    EXPECT_FALSE(h.blocked);
    ASSERT_EQ(h.count, 1);
    EXPECT_FLOAT_EQ(h.panes[0].hit.t, 5.0f);
}

TEST(AccelShadow, ARayThroughASharedEdgeAndCoincidentPanesGiveEveryTriangleOnceByGlobalId) {
    // Sheets 0 and 1 coincide (z = 5); a ray down the shared diagonal meets all four
    // triangles at the same t: each once, lowest global id first, in any BVH.
    const Sheets s{{5, 5}, {kPane, kPane}};
    const SheetAccel a(s, all_of(4), 4), b(s, {3, 1, 2, 0}, 1);
    for (const SheetAccel* acc : {&a, &b}) {
        const ShadowHits h = acc->shadow(down(0.5f, 0.5f));
        EXPECT_FALSE(h.blocked);
        ASSERT_EQ(h.count, 4);
        for (int i = 0; i < 4; ++i) EXPECT_EQ(h.panes[i].global, uint32_t(i));
    }
}

TEST(AccelShadow, SameHitsBitForBitWhateverTheBvh) {
    Sheets s;
    for (int i = 0; i < 6; ++i) {
        s.z.push_back(0.37f + 1.3f * i);
        s.mat.push_back(kPane);
    }
    std::vector<uint32_t> rev = all_of(12);
    std::reverse(rev.begin(), rev.end());
    const SheetAccel one(s, all_of(12), 12), apart(s, rev, 1), pairs(s, {4, 9, 0, 11, 2, 7, 5, 1, 10, 3, 8, 6}, 2);
    for (int i = 0; i < 64; ++i) {
        const Ray r{{0.1f + 0.013f * i, 0.9f - 0.011f * i, 9.0f},
                    normalize(Vec3f{0.01f * (i % 7), -0.02f, -1.0f}),
                    0.0f,
                    kInfinity};
        const ShadowHits h0 = one.shadow(r);
        for (const SheetAccel* other : {&apart, &pairs}) {
            const ShadowHits h = other->shadow(r);
            ASSERT_EQ(h.count, h0.count);
            EXPECT_EQ(h.blocked, h0.blocked);
            for (int k = 0; k < h.count; ++k) {
                EXPECT_EQ(h.panes[k].global, h0.panes[k].global);
                EXPECT_EQ(bits(h.panes[k].hit.t), bits(h0.panes[k].hit.t));
                EXPECT_EQ(bits(h.panes[k].hit.u), bits(h0.panes[k].hit.u));
                EXPECT_EQ(bits(h.panes[k].hit.v), bits(h0.panes[k].hit.v));
            }
        }
    }
}

TEST(AccelShadow, MorePanesThanTheListHoldsAreFoundByASecondQuery) {
    Sheets s;
    const int n = ShadowHits::kMaxPanes + 4;
    for (int i = 0; i < n; ++i) {
        s.z.push_back(float(i));
        s.mat.push_back(kPane);
    }
    const SheetAccel a(s, all_of(2 * n), 3);
    const Ray r{{0.7f, 0.2f, float(n + 1)}, {0, 0, -1}, 0.0f, kInfinity};  // sheet z at t = n + 1 - z
    ShadowHits h = a.shadow(r);
    EXPECT_TRUE(h.more);
    ASSERT_EQ(h.count, ShadowHits::kMaxPanes);
    for (int k = 0; k < h.count; ++k) EXPECT_FLOAT_EQ(h.panes[k].hit.t, float(k + 2));
    const float past = h.panes[h.count - 1].hit.t * 1.0001f;
    h = a.shadow(r, past);
    EXPECT_FALSE(h.more);
    ASSERT_EQ(h.count, 4);
    EXPECT_FLOAT_EQ(h.panes[0].hit.t, float(ShadowHits::kMaxPanes + 2));
}

TEST(AccelShadow, WithoutPaneMaterialsEveryTriangleBlocksAsOccludedSays) {
    const Sheets s{{5}, {kPane}};
    SheetAccel a(s, all_of(2), 2);
    const uint8_t none[2] = {0, 0};
    ShadowHits h;
    a.accel->shadow(down(0.2f, 0.7f), 0.0f, kInfinity, none, h);
    EXPECT_TRUE(h.blocked);
    EXPECT_EQ(h.count, 0);
    EXPECT_TRUE(a.accel->occluded(down(0.2f, 0.7f)));
    EXPECT_FALSE(a.accel->occluded(down(1.2f, 0.7f)));
    a.accel->shadow(down(1.2f, 0.7f), 0.0f, kInfinity, kPaneTable, h);
    EXPECT_FALSE(h.blocked);
    EXPECT_EQ(h.count, 0);
}

}  // namespace
}  // namespace vitrail::geometry
