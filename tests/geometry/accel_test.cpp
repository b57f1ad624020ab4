// The Embree wrapper's closest hits: the nearest surface, and among coincident surfaces at the
// same t the lowest global primitive id whatever the order the meshes were added in (so a
// sub-domain's BVH and the whole scene's pick the same face of a block standing on a floor).
#include <gtest/gtest.h>

#include <vector>

#include "vitrail/geometry/accel.h"

namespace vitrail::geometry {
namespace {

// A unit square in the plane z = h, as two triangles (padded positions).
struct Quad {
    std::vector<float> positions;
    std::vector<uint32_t> indices{0, 1, 2, 0, 2, 3};
    explicit Quad(float h, float shift = 0) {
        positions = {shift, 0, h, 1 + shift, 0, h, 1 + shift, 1, h, shift, 1, h, 0};
    }
    AccelMeshView view(uint32_t offset, const uint32_t* global = nullptr) const {
        return {positions.data(), 4, indices.data(), 2, global, offset};
    }
};

std::vector<Ray> rays_down() {
    std::vector<Ray> rays;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j)
            rays.push_back({{(i + 0.5f) / 16, (j + 0.5f) / 16, 2.0f}, {0, 0, -1}, 0.0f, 1e30f});
    return rays;
}

// Global id of a hit given each mesh's first global id.
uint32_t global_of(const Hit& h, const std::vector<uint32_t>& offsets) { return offsets[h.mesh] + h.prim; }

TEST(Accel, CoincidentFacesResolveToTheLowestGlobalIdInAnyOrder) {
    const Quad floor(0.0f), block(0.0f);  // the same square twice
    const std::vector<Ray> rays = rays_down();
    for (int order = 0; order < 2; ++order) {
        // Floor: global ids 10, 11; block bottom: 3, 4 (added first or second).
        Accel a;
        std::vector<uint32_t> offsets;
        if (order == 0) {
            a.add_mesh(floor.view(10));
            a.add_mesh(block.view(3));
            offsets = {10, 3};
        } else {
            a.add_mesh(block.view(3));
            a.add_mesh(floor.view(10));
            offsets = {3, 10};
        }
        a.commit();
        std::vector<Hit> hits(rays.size());
        a.intersect(rays, hits);
        for (size_t i = 0; i < rays.size(); ++i) {
            ASSERT_TRUE(hits[i].valid());
            EXPECT_FLOAT_EQ(hits[i].t, 2.0f);
            const uint32_t g = global_of(hits[i], offsets);
            EXPECT_TRUE(g == 3 || g == 4) << "order " << order << " ray " << i << " global " << g;
            const Hit one = a.intersect(rays[i]);
            EXPECT_EQ(global_of(one, offsets), g);
        }
    }
}

TEST(Accel, PerTriangleGlobalIdsAndNearerFacesWin) {
    // Sub-model style ids (a table per triangle); a face 1 cm above the coincident pair wins
    // over both, whatever their ids.
    const Quad a0(0.0f), b0(0.0f), top(0.01f);
    const uint32_t ga[2] = {7, 2}, gb[2] = {5, 9}, gt[2] = {100, 101};
    Accel acc;
    acc.add_mesh(a0.view(0, ga));
    acc.add_mesh(b0.view(0, gb));
    acc.commit();
    const std::vector<Ray> rays = rays_down();
    std::vector<Hit> hits(rays.size());
    acc.intersect(rays, hits);
    for (size_t i = 0; i < rays.size(); ++i) {
        ASSERT_TRUE(hits[i].valid());
        const uint32_t g = (hits[i].mesh == 0 ? ga : gb)[hits[i].prim];
        // Triangle 0 of each quad covers x > y, triangle 1 x < y: the lower id of the two there
        // (on the diagonal all four meet: 2).
        const bool upper_left = rays[i].org.x <= rays[i].org.y;
        EXPECT_EQ(g, upper_left ? 2u : 5u) << "ray " << i;
    }
    Accel acc2;
    acc2.add_mesh(a0.view(0, ga));
    acc2.add_mesh(top.view(0, gt));
    acc2.add_mesh(b0.view(0, gb));
    acc2.commit();
    acc2.intersect(rays, hits);
    for (const Hit& h : hits) {
        ASSERT_TRUE(h.valid());
        EXPECT_EQ(h.mesh, 1u);
        EXPECT_NEAR(h.t, 1.99f, 1e-5f);
    }
}

// Visibility by material (docs/scene-format.md, "visibility"): a camera_only surface is seen by
// rays from the camera only, and blocks nothing else; a hidden_from_camera surface is seen by
// every ray but those, and never wins a tie against them.
TEST(Accel, VisibilityByMaterialDecidesWhichRaysSeeASurface) {
    const Quad floor(0.0f), lamp(1.0f), ghost(0.0f);  // ghost: coincident with the floor, lower ids
    const uint32_t floor_mat[2] = {0, 0}, lamp_mat[2] = {1, 1}, ghost_mat[2] = {2, 2};
    // Materials 0: all, 1: camera_only, 2: hidden_from_camera.
    const Visibility vis[3] = {Visibility::All, Visibility::CameraOnly, Visibility::HiddenFromCamera};
    Accel a;
    AccelMeshView f = floor.view(10), l = lamp.view(20), g = ghost.view(0);
    f.material = floor_mat, l.material = lamp_mat, g.material = ghost_mat;
    f.material_visibility = l.material_visibility = g.material_visibility = vis;
    a.add_mesh(f);
    a.add_mesh(l);
    a.add_mesh(g);
    a.commit();
    for (Ray r : rays_down()) {
        r.from_camera = true;
        Hit h = a.intersect(r);
        ASSERT_TRUE(h.valid());
        EXPECT_EQ(h.mesh, 1u);  // the camera sees the lamp at z = 1
        EXPECT_FLOAT_EQ(h.t, 1.0f);
        r.t_lo = 1.5f;  // below the lamp: the floor, not the hidden face that ties with it
        h = a.intersect(r);
        ASSERT_TRUE(h.valid());
        EXPECT_EQ(h.mesh, 0u);
        r.from_camera = false;
        r.t_lo = 0.0f;
        h = a.intersect(r);  // any other ray: through the lamp, onto the hidden face (lower ids win the tie)
        ASSERT_TRUE(h.valid());
        EXPECT_EQ(h.mesh, 2u);
        EXPECT_FLOAT_EQ(h.t, 2.0f);
        r.t_hi = 1.5f;  // a shadow ray from above to below the lamp: the lamp does not block it
        EXPECT_FALSE(a.occluded(r));
        ShadowHits sh;
        const uint8_t panes[3] = {0, 0, 0};
        a.shadow(r, 0.0f, 1.5f, panes, sh);
        EXPECT_FALSE(sh.blocked);
    }
    // Without the table every surface is seen by every ray.
    Accel b;
    f.material_visibility = l.material_visibility = g.material_visibility = nullptr;
    b.add_mesh(f);
    b.add_mesh(l);
    b.add_mesh(g);
    b.commit();
    Ray r = rays_down()[37];
    EXPECT_EQ(b.intersect(r).mesh, 1u);
    r.t_hi = 1.5f;
    EXPECT_TRUE(b.occluded(r));
}

}  // namespace
}  // namespace vitrail::geometry

namespace vitrail::geometry {
namespace {

// A 4 x 1 mask over the unit square (uv = xy): present in columns 1 and 3 (x in [0.25, 0.5) and
// [0.75, 1)), absent elsewhere.
AlphaMask stripes() {
    AlphaMask m;
    m.width = 4;
    m.height = 1;
    m.present = {0, 1, 0, 1};
    return m;
}
bool present_at(float x) { return (static_cast<int>(x * 4) % 2) == 1; }

}  // namespace

TEST(AccelAlpha, CutOutTrianglesAreAbsentForEveryQueryAndNeverWinATie) {
    // The cut-out square (global ids 0, 1: it would win every tie) over a plain floor at the same
    // z (ids 10, 11), and a plain floor below (ids 20, 21).
    const Quad cut(1.0f), same(1.0f), below(0.0f);
    const std::vector<Vec2f> uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    const AlphaMask mask = stripes();
    std::vector<Ray> rays;
    for (int i = 0; i < 64; ++i)
        for (int j = 0; j < 8; ++j) rays.push_back({{(i + 0.5f) / 64, (j + 0.5f) / 8, 2.0f}, {0, 0, -1}, 0.0f, 1e30f});
    for (const BuildQuality q : {BuildQuality::High, BuildQuality::Medium}) {
        for (const bool with_same : {false, true}) {
            Accel a(q);
            AccelMeshView v = cut.view(0);
            v.alpha = &mask;
            v.uvs = uvs.data();
            a.add_mesh(v);
            a.add_mesh(with_same ? same.view(10) : below.view(20));
            a.commit();
            std::vector<Hit> hits(rays.size());
            a.intersect(rays, hits);
            for (size_t i = 0; i < rays.size(); ++i) {
                const bool here = present_at(rays[i].org.x);
                ASSERT_TRUE(hits[i].valid());
                // Present: the cut-out square (lowest id at t = 1). Absent: the face behind it,
                // at the same t (the tie goes to the other face) or at t = 2.
                EXPECT_EQ(hits[i].mesh, here ? 0u : 1u) << i;
                EXPECT_FLOAT_EQ(hits[i].t, here || with_same ? 1.0f : 2.0f) << i;
                // Occlusion over [0, 1.5]: blocked exactly where something lies within it.
                Ray r = rays[i];
                r.t_hi = 1.5f;
                EXPECT_EQ(a.occluded(r), here || with_same) << i;
                EXPECT_EQ(a.occluded(r), a.intersect(r).valid()) << i;
                ShadowHits sh;
                const uint8_t no_panes[1] = {0};
                a.shadow(r, 0.0f, 1.5f, no_panes, sh);
                EXPECT_EQ(sh.blocked, here || with_same) << i;
            }
        }
    }
}

}  // namespace vitrail::geometry
