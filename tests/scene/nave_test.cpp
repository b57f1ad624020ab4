// Tests of the procedural nave (scene/nave.h) and the OBJ writer (io/obj_writer.h): size,
// validity, closure (rays from inside always hit something), camera placement, sun patches
// reaching the floor through the windows, the scene JSON and the files written.
#include "vitrail/scene/nave.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/paths.h"
#include "vitrail/scene/scene_loader.h"
#include "vitrail/core/error.h"
#include "vitrail/core/rng.h"
#include "vitrail/io/mesh_import.h"
#include "vitrail/io/obj_writer.h"

using namespace vitrail;
using vitrail::geometry::TriangleMesh;

namespace {

// A small median-split BVH over the mesh's triangles: a brute-force reference would make the
// closure test take minutes.
class Bvh {
public:
    explicit Bvh(const TriangleMesh& m) : m_mesh(m) {
        const size_t n = m.triangle_count();
        m_tris.resize(n);
        m_centroid.resize(n);
        for (size_t i = 0; i < n; ++i) {
            m_tris[i] = static_cast<uint32_t>(i);
            m_centroid[i] = (p(i, 0) + p(i, 1) + p(i, 2)) / 3.0f;
        }
        m_nodes.reserve(n / 2 + 1);
        m_nodes.resize(1);
        build_into(0, 0, n);
    }

    struct Hit {
        float t = kInfinity;
        int64_t tri = -1;
    };
    // Closest hit along o + t d for t in (t_min, t_max).
    Hit intersect(Vec3f o, Vec3f d, float t_min = 1e-4f, float t_max = kInfinity) const {
        Hit hit;
        hit.t = t_max;
        // 1/0 would give 0 * inf = NaN in the slab test for an origin on a box face.
        auto rcp = [](float v) { return v == 0.0f ? 1e30f : 1.0f / v; };
        const Vec3f inv{rcp(d.x), rcp(d.y), rcp(d.z)};
        uint32_t stack[128];
        int sp = 0;
        stack[sp++] = 0;
        while (sp) {
            const Node& nd = m_nodes[stack[--sp]];
            if (!box_hit(nd.box, o, inv, t_min, hit.t)) continue;
            if (nd.count) {
                for (uint32_t k = nd.first; k < nd.first + nd.count; ++k) {
                    const float t = tri_hit(m_tris[k], o, d);
                    if (t > t_min && t < hit.t) hit = {t, m_tris[k]};
                }
            } else {
                stack[sp++] = nd.first;
                stack[sp++] = nd.first + 1;
            }
        }
        return hit;
    }

private:
    struct Node {
        Bounds3f box;
        uint32_t first = 0, count = 0;  // leaf: triangles [first, first+count); inner: children first, first+1
    };
    Vec3f p(size_t tri, int k) const { return m_mesh.positions[m_mesh.indices[3 * tri + k]]; }

    // Builds the subtree for [lo, hi) with its root at index `slot`.
    void build_into(uint32_t slot, size_t lo, size_t hi) {
        if (m_nodes.size() <= slot) m_nodes.resize(slot + 1);
        Bounds3f box, cbox;
        for (size_t i = lo; i < hi; ++i) {
            for (int k = 0; k < 3; ++k) box.extend(p(m_tris[i], k));
            cbox.extend(m_centroid[m_tris[i]]);
        }
        m_nodes[slot].box = box;
        if (hi - lo <= 4) {
            m_nodes[slot].first = static_cast<uint32_t>(lo);
            m_nodes[slot].count = static_cast<uint32_t>(hi - lo);
            return;
        }
        const Vec3f ext = cbox.diagonal();
        const int axis = ext.x > ext.y && ext.x > ext.z ? 0 : (ext.y > ext.z ? 1 : 2);
        const size_t mid = (lo + hi) / 2;
        std::nth_element(m_tris.begin() + lo, m_tris.begin() + mid, m_tris.begin() + hi,
                         [&](uint32_t a, uint32_t b) { return m_centroid[a][axis] < m_centroid[b][axis]; });
        const uint32_t left = static_cast<uint32_t>(m_nodes.size());
        m_nodes.resize(left + 2);
        m_nodes[slot].first = left;
        m_nodes[slot].count = 0;
        build_into(left, lo, mid);
        build_into(left + 1, mid, hi);
    }

    static bool box_hit(const Bounds3f& b, Vec3f o, Vec3f inv, float t0, float t1) {
        for (int a = 0; a < 3; ++a) {
            float ta = (b.lo[a] - o[a]) * inv[a], tb = (b.hi[a] - o[a]) * inv[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb * 1.0000004f);
            if (t0 > t1) return false;
        }
        return true;
    }
    // Möller-Trumbore (double precision, so a tested "gap" is a real one, not rounding).
    float tri_hit(uint32_t tri, Vec3f o, Vec3f d) const {
        const Vec3f a = p(tri, 0), b = p(tri, 1), c = p(tri, 2);
        const double e1[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
        const double e2[3] = {double(c.x) - a.x, double(c.y) - a.y, double(c.z) - a.z};
        const double dd[3] = {d.x, d.y, d.z};
        const double pv[3] = {dd[1] * e2[2] - dd[2] * e2[1], dd[2] * e2[0] - dd[0] * e2[2],
                              dd[0] * e2[1] - dd[1] * e2[0]};
        const double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (std::fabs(det) < 1e-18) return kInfinity;
        const double inv = 1.0 / det;
        const double tv[3] = {double(o.x) - a.x, double(o.y) - a.y, double(o.z) - a.z};
        const double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
        if (u < -1e-9 || u > 1 + 1e-9) return kInfinity;
        const double q[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2],
                             tv[0] * e1[1] - tv[1] * e1[0]};
        const double v = (dd[0] * q[0] + dd[1] * q[1] + dd[2] * q[2]) * inv;
        if (v < -1e-9 || u + v > 1 + 1e-9) return kInfinity;
        return static_cast<float>((e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv);
    }

    const TriangleMesh& m_mesh;
    std::vector<uint32_t> m_tris;
    std::vector<Vec3f> m_centroid;
    std::vector<Node> m_nodes;
};

bool is_glass(const TriangleMesh& m, int64_t tri) {
    return m.material_names[m.material[static_cast<size_t>(tri)]].find("glass") != std::string::npos;
}

// True when a ray from `o` toward the sun leaves the building crossing only glass.
bool sunlit(const Bvh& bvh, const TriangleMesh& m, Vec3f o, Vec3f sun, int* glass_crossings) {
    float t = 1e-3f;
    *glass_crossings = 0;
    for (int k = 0; k < 16; ++k) {
        const auto h = bvh.intersect(o, sun, t);
        if (h.tri < 0) return *glass_crossings > 0;
        if (!is_glass(m, h.tri)) return false;
        ++*glass_crossings;
        t = h.t + 1e-3f;
    }
    return false;
}

Vec3f uniform_sphere(float u1, float u2) {
    const float z = 1 - 2 * u1, r = safe_sqrt(1 - z * z), phi = 2 * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

float hash01(uint32_t i, uint32_t k) {
    uint64_t x = (uint64_t{i} << 32) ^ (k * 0x9E3779B97F4A7C15ull);
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return static_cast<float>(x >> 40) / static_cast<float>(1u << 24);
}

const scene::GeneratedNave& default_nave() {
    static const scene::GeneratedNave nave = scene::generate_nave(scene::NaveParams{});
    return nave;
}

std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST(Nave, TriangleCountIsLinearInBays) {
    // With stained glass every other south aisle window is banded (more triangles): compare
    // pairs of bays.
    scene::NaveParams p;
    p.stained_glass = true;
    std::vector<size_t> counts;
    for (int bays : {2, 4, 6, 12}) {
        p.bays = bays;
        counts.push_back(scene::generate_nave(p).mesh.triangle_count());
    }
    const double per_two_bays = double(counts[1]) - double(counts[0]);
    EXPECT_GT(per_two_bays, 2000);
    EXPECT_EQ(double(counts[2]) - double(counts[1]), per_two_bays);
    EXPECT_EQ(double(counts[3]) - double(counts[2]), 3 * per_two_bays);
    // Tens of thousands of triangles at the default size.
    EXPECT_GT(counts[2], 20000u);
    EXPECT_LT(counts[2], 200000u);
    p.stained_glass = false;
    p.bays = 3;
    const double three = double(scene::generate_nave(p).mesh.triangle_count());
    p.bays = 4;
    const double four = double(scene::generate_nave(p).mesh.triangle_count());
    p.bays = 5;
    EXPECT_EQ(double(scene::generate_nave(p).mesh.triangle_count()) - four, four - three);
}

TEST(Nave, SegmentsScaleTessellation) {
    scene::NaveParams p;
    p.bays = 2;
    p.segments = 6;
    const size_t coarse = scene::generate_nave(p).mesh.triangle_count();
    p.segments = 24;
    const size_t fine = scene::generate_nave(p).mesh.triangle_count();
    EXPECT_GT(fine, 5 * coarse);  // vaults grow as segments^2
}

TEST(Nave, TrianglesAreValid) {
    const TriangleMesh& m = default_nave().mesh;
    ASSERT_EQ(m.indices.size() % 3, 0u);
    ASSERT_EQ(m.material.size(), m.triangle_count());
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (const char* name :
         {"stone_floor", "stone_wall", "stone_pier", "stone_vault", "glass", "stained_glass_red", "stained_glass_blue"})
        EXPECT_NE(std::find(m.material_names.begin(), m.material_names.end(), name), m.material_names.end()) << name;
    size_t degenerate = 0, bad_normals = 0, flipped = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        const Vec3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                    c = m.positions[m.indices[3 * t + 2]];
        const Vec3f n = cross(b - a, c - a);
        if (!(0.5f * length(n) > 1e-8f) || !is_finite(n)) ++degenerate;
        for (int k = 0; k < 3; ++k) {
            const Vec3f vn = m.normals[m.indices[3 * t + k]];
            if (!is_finite(vn) || std::fabs(length(vn) - 1) > 1e-3f) ++bad_normals;
            // Shading normals agree with the winding (smoothing never flips a face).
            if (dot(vn, n) < 0) ++flipped;
        }
        ASSERT_LT(m.material[t], m.material_names.size());
    }
    EXPECT_EQ(degenerate, 0u);
    EXPECT_EQ(bad_normals, 0u);
    EXPECT_EQ(flipped, 0u);
    for (const auto& p : m.positions) ASSERT_TRUE(is_finite(p));
}

TEST(Nave, FollowsTheWorldFrameAndParameters) {
    const scene::NaveParams p;
    const auto& nave = default_nave();
    const Bounds3f b = nave.mesh.bounds();
    // West wall inner face at x = 0, chevet at bays * bay_length, walls outside of that.
    EXPECT_NEAR(b.lo.x, -p.wall_thickness_m - 0.4f, 1e-3f);  // roof overhang
    EXPECT_NEAR(b.hi.x, p.bays * p.bay_length_m + p.wall_thickness_m + 0.4f, 1e-3f);
    EXPECT_NEAR(b.lo.z, 0.0f, 1e-6f);
    EXPECT_GT(b.hi.z, p.height_m);        // the roof is above the vault
    EXPECT_NEAR(b.lo.y, -b.hi.y, 1e-4f);  // symmetric about the axis
    // The vault's ridge is at height_m on the axis: a ray straight up beside a transverse
    // rib (clear of the diagonal ribs that meet at the crown) hits the web there.
    Bvh bvh(nave.mesh);
    const Vec3f o{1.0f * p.bay_length_m + 0.8f, 0, 1};
    const auto h = bvh.intersect(o, {0, 0, 1});
    ASSERT_GE(h.tri, 0);
    EXPECT_NEAR(1 + h.t, p.height_m, 0.05f);
    EXPECT_EQ(nave.mesh.material_names[nave.mesh.material[h.tri]], "stone_vault");
    // And the floor is at z = 0.
    const auto f = bvh.intersect(o, {0, 0, -1});
    ASSERT_GE(f.tri, 0);
    EXPECT_NEAR(f.t, 1.0f, 1e-4f);
    EXPECT_EQ(nave.mesh.material_names[nave.mesh.material[f.tri]], "stone_floor");
}

TEST(Nave, RaysFromInsideAlwaysHitSomething) {
    for (bool aisles : {true, false}) {
        scene::NaveParams p;
        p.aisles = aisles;
        p.bays = 4;
        const auto nave = scene::generate_nave(p);
        Bvh bvh(nave.mesh);
        const float L = p.bays * p.bay_length_m;
        const std::vector<Vec3f> points = {nave.camera_eye,
                                           {0.5f * L, 0.0f, 8.0f},
                                           {0.3f * L, 3.0f, 15.0f},
                                           {L - 1.0f, -2.0f, 1.0f},
                                           {aisles ? 0.6f * L : 0.4f * L, aisles ? -8.0f : -4.0f, 2.0f}};
        size_t misses = 0, total = 0, glass = 0, back = 0;
        const auto& m = nave.mesh;
        for (size_t k = 0; k < points.size(); ++k)
            for (uint32_t i = 0; i < 2000; ++i) {
                const Vec3f d = uniform_sphere(hash01(i, 2 * k), hash01(i, 2 * k + 1));
                const auto h = bvh.intersect(points[k], d);
                ++total;
                if (h.tri < 0) {
                    ++misses;
                } else if (is_glass(m, h.tri)) {
                    ++glass;
                } else {
                    // Stone seen from the air is front-facing (normals face the interior): a
                    // back face would be the inside of a wall seen through a gap.
                    const Vec3f a = m.positions[m.indices[3 * h.tri]], b = m.positions[m.indices[3 * h.tri + 1]],
                                c = m.positions[m.indices[3 * h.tri + 2]];
                    if (dot(cross(b - a, c - a), d) > 0) ++back;
                }
            }
        EXPECT_LE(double(misses), 0.001 * total) << "aisles=" << aisles << ": " << misses << " of " << total;
        EXPECT_LE(double(back), 0.001 * total) << "aisles=" << aisles << ": " << back << " back faces";
        std::printf("[ nave ] aisles=%d: %zu rays, %zu misses, %zu back faces, %zu on glass\n", int(aisles), total,
                    misses, back, glass);
        EXPECT_GT(glass, 0u);  // the windows are seen from inside
    }
}

TEST(Nave, CameraIsInsideLookingEastAtEyeHeight) {
    const auto& nave = default_nave();
    const scene::NaveParams p;
    EXPECT_NEAR(nave.camera_eye.z, 1.6f, 1e-6f);
    EXPECT_NEAR(nave.camera_eye.y, 0.0f, 1e-6f);
    EXPECT_GT(nave.camera_eye.x, 0.0f);
    EXPECT_LT(nave.camera_eye.x, 0.25f * p.bays * p.bay_length_m);
    const Vec3f dir = normalize(nave.camera_look_at - nave.camera_eye);
    EXPECT_GT(dir.x, 0.9f);  // east, down the nave
    EXPECT_GT(dir.z, 0.0f);  // tilted up toward the vault
    EXPECT_NEAR(nave.camera_fov_deg, 60.0f, 1e-6f);
    // Inside: every axis direction from the eye hits the building close by, and the way to
    // the sky is through glass or not at all.
    Bvh bvh(nave.mesh);
    for (Vec3f d :
         {Vec3f{1, 0, 0}, Vec3f{-1, 0, 0}, Vec3f{0, 1, 0}, Vec3f{0, -1, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, -1}}) {
        const auto h = bvh.intersect(nave.camera_eye, d);
        ASSERT_GE(h.tri, 0);
        EXPECT_LT(h.t, p.bays * p.bay_length_m + 1);
    }
    EXPECT_EQ(bvh.intersect(nave.camera_eye, {-1, 0, 0}).t, nave.camera_eye.x);  // west wall at x = 0
}

TEST(Nave, SunFromTheSouthWestAboveTheHorizon) {
    const auto& nave = default_nave();
    const Vec3f s = nave.sun_direction;
    EXPECT_NEAR(length(s), 1.0f, 1e-5f);
    const float elevation_deg = std::asin(s.z) * 180 / kPi;
    EXPECT_GE(elevation_deg, 35.0f);
    EXPECT_LE(elevation_deg, 45.0f);
    EXPECT_LT(s.y, 0.0f);  // south
    EXPECT_LT(s.x, 0.0f);  // west: afternoon
}

TEST(Nave, SunPatchesReachTheVisibleFloorThroughWindows) {
    const auto& nave = default_nave();
    const TriangleMesh& m = nave.mesh;
    Bvh bvh(m);
    // Pinhole camera of the scene JSON (960 x 540, vertical fov).
    const Vec3f fwd = normalize(nave.camera_look_at - nave.camera_eye);
    const Vec3f right = normalize(cross(fwd, {0, 0, 1}));
    const Vec3f up = cross(right, fwd);
    const float tan_half = std::tan(degrees_to_radians(nave.camera_fov_deg) * 0.5f);
    const float aspect = 960.0f / 540.0f;
    int floor_pixels = 0, lit_floor = 0, lit_pier_or_wall = 0, coloured = 0;
    for (int j = 0; j < 54; ++j)
        for (int i = 0; i < 96; ++i) {
            const float sx = (2 * (i + 0.5f) / 96 - 1) * tan_half * aspect;
            const float sy = (1 - 2 * (j + 0.5f) / 54) * tan_half;
            const Vec3f d = normalize(fwd + right * sx + up * sy);
            const auto h = bvh.intersect(nave.camera_eye, d);
            ASSERT_GE(h.tri, 0);
            const std::string& mat = m.material_names[m.material[h.tri]];
            const Vec3f p = nave.camera_eye + d * h.t;
            int crossings = 0;
            const bool lit = sunlit(bvh, m, p + Vec3f{0, 0, 1e-3f}, nave.sun_direction, &crossings);
            if (mat == "stone_floor") {
                ++floor_pixels;
                if (lit) ++lit_floor;
            } else if (lit && (mat == "stone_pier" || mat == "stone_wall")) {
                ++lit_pier_or_wall;
            }
            if (lit && mat == "stone_floor") {
                // Was the patch coloured? Cross again and look at the glass material.
                const auto g = bvh.intersect(p, nave.sun_direction, 1e-3f);
                if (m.material_names[m.material[g.tri]] != "glass") ++coloured;
            }
        }
    EXPECT_GT(floor_pixels, 500);  // the floor fills a good part of the view
    EXPECT_GE(lit_floor, 20) << "sun patches on the floor in view: " << lit_floor << " of " << floor_pixels;
    EXPECT_LT(lit_floor, floor_pixels / 2);  // patches, not an open roof
    EXPECT_GT(lit_pier_or_wall, 0);
    EXPECT_EQ(coloured, 0);  // the default nave has clear glass only (docs/nave.md, "Glass")
    RecordProperty("lit_floor_pixels", lit_floor);
}

TEST(Nave, WindowQuadsFrameTheGlass) {
    const auto& nave = default_nave();
    const scene::NaveParams p;
    // 2 clerestory + 2 aisle windows per bay, a triplet and two aisle lancets per end wall.
    EXPECT_EQ(nave.window_quads.size(), size_t(4 * p.bays + 10));
    Bvh bvh(nave.mesh);
    for (const auto& q : nave.window_quads) {
        const Vec3f n = q[3];
        EXPECT_NEAR(length(n), 1.0f, 1e-5f);
        EXPECT_NEAR(dot(n, q[1]), 0.0f, 1e-4f);
        EXPECT_NEAR(dot(n, q[2]), 0.0f, 1e-4f);
        EXPECT_GT(q[2].z, 1.0f);  // windows are taller than 1 m
        // Outward: the normal points away from the nave axis or its ends.
        const Vec3f centre = q[0] + q[1] * 0.5f + q[2] * 0.4f;
        const Vec3f to_axis{centre.x - 0.5f * p.bays * p.bay_length_m, centre.y, 0};
        EXPECT_GT(dot(n, to_axis), 0.0f);
        // A ray from inside toward the quad's centre ends on glass.
        const auto h = bvh.intersect(centre + n * 0.5f, -n);
        ASSERT_GE(h.tri, 0);
        EXPECT_NEAR(h.t, 0.5f, 1e-3f);
        EXPECT_TRUE(is_glass(nave.mesh, h.tri));
    }
}

TEST(Nave, OtherProportionsStayClosed) {
    // Royaumont's own proportions (8 bays, ~28 m vault), a coarse and a wide variant.
    std::vector<scene::NaveParams> variants(3);
    variants[0].bays = 8;
    variants[0].height_m = 28;
    variants[0].aisle_height_m = 14;
    variants[0].span_m = 12;
    variants[1].segments = 3;
    variants[1].bays = 3;
    variants[1].stained_glass = true;
    variants[2].span_m = 16;
    variants[2].bay_length_m = 5;
    variants[2].bays = 3;
    variants[2].stained_glass = false;
    for (const auto& p : variants) {
        const auto nave = scene::generate_nave(p);
        Bvh bvh(nave.mesh);
        size_t misses = 0;
        for (uint32_t i = 0; i < 2000; ++i) {
            const Vec3f d = uniform_sphere(hash01(i, 7), hash01(i, 8));
            if (bvh.intersect(nave.camera_eye + Vec3f{p.bay_length_m, 1.0f, 4.0f}, d).tri < 0) ++misses;
        }
        EXPECT_LE(misses, 2u) << "height_m=" << p.height_m << " segments=" << p.segments << " span_m=" << p.span_m;
        EXPECT_EQ(nave.window_quads.size(), size_t(4 * p.bays + 10));
        EXPECT_GT(nave.mesh.bounds().hi.z, p.height_m);
    }
}

TEST(Nave, InvalidParametersAreInputErrors) {
    scene::NaveParams p;
    p.bays = 0;
    EXPECT_THROW(scene::generate_nave(p), InputError);
    p = {};
    p.segments = 1;
    EXPECT_THROW(scene::generate_nave(p), InputError);
    p = {};
    p.height_m = 11.5f;  // no room for a clerestory above 11 m aisles
    try {
        scene::generate_nave(p);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("nave:"), std::string::npos) << e.what();
    }
}

TEST(Nave, SceneJsonHasTheFormatV1Keys) {
    const scene::NaveParams p;
    const auto& nave = default_nave();
    const auto j = scene::nave_scene_json(nave, p, "nave.obj");
    EXPECT_EQ(j.at("vitrail"), 1);
    for (const char* k : {"eye", "look_at", "up", "fov_deg", "width", "height"})
        EXPECT_TRUE(j.at("camera").contains(k)) << k;
    EXPECT_EQ(j["camera"]["up"], nlohmann::json::array({0, 0, 1}));
    EXPECT_EQ(j["camera"]["width"], 960);
    EXPECT_EQ(j["camera"]["height"], 540);
    EXPECT_EQ(j["render"]["integrator"], "path");
    EXPECT_EQ(j["render"]["spp"], 40);  // 3 % RMSE at 8x8 blocks at 960x540 (README, "The first picture")
    EXPECT_EQ(j["render"]["max_depth"], 6);
    for (const auto& name : nave.mesh.material_names) EXPECT_TRUE(j["materials"].contains(name)) << name;
    EXPECT_EQ(j["materials"]["glass"]["type"], "thin_glass");
    EXPECT_EQ(j["materials"]["stone_wall"]["type"], "diffuse");
    EXPECT_EQ(j["materials"]["stone_wall"]["reflectance"].size(), 3u);
    EXPECT_EQ(j["meshes"][0]["file"], "nave.obj");
    EXPECT_EQ(static_cast<float>(j["camera"]["look_at"][0].get<double>()), nave.camera_look_at.x);  // round trip
    const auto& sun = j["sun"];
    EXPECT_NEAR(sun["latitude"].get<double>(), 49.1686, 1e-9);
    EXPECT_NEAR(sun["longitude"].get<double>(), 2.3487, 1e-9);
    EXPECT_EQ(sun["time"], "1250-04-10T14:45:00+00:09");
    EXPECT_EQ(j["camera"]["eye"][2].get<double>(), 1.6);  // shortest decimal form of the float
}

TEST(ObjWriter, RoundTripsASmallMesh) {
    TriangleMesh m;
    m.name = "quad";
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0.1f, 1, 0}};
    m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = {0, 1};
    m.material_names = {"stone", "glass"};
    const std::string dir = test::temp_dir() + "/obj_writer";
    std::filesystem::create_directories(dir);
    io::write_obj(dir + "/q.obj", m, "q.mtl");
    const std::string obj = slurp(dir + "/q.obj"), mtl = slurp(dir + "/q.mtl");
    EXPECT_NE(obj.find("mtllib q.mtl\n"), std::string::npos);
    EXPECT_NE(obj.find("v 0.1 1 0\n"), std::string::npos);  // shortest round-trip floats
    EXPECT_NE(obj.find("vn 0 0 1\n"), std::string::npos);
    EXPECT_NE(obj.find("usemtl stone\nf 1//1 2//2 3//3\nusemtl glass\nf 1//1 3//3 4//4\n"), std::string::npos) << obj;
    EXPECT_NE(mtl.find("newmtl stone\nKd 0.5 0.5 0.5"), std::string::npos);
    EXPECT_NE(mtl.find("newmtl glass\n"), std::string::npos);
    // Nothing but the two files (no temporaries left behind).
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 2u);
    m.indices.push_back(7);
    EXPECT_THROW(io::write_obj(dir + "/bad.obj", m, "bad.mtl"), std::invalid_argument);
}

TEST(Nave, WriteNaveWritesFilesThatReopen) {
    scene::NaveParams p;
    p.bays = 2;
    p.segments = 6;
    const std::string dir = test::temp_dir() + "/nave_out/sub";
    std::filesystem::remove_all(test::temp_dir() + "/nave_out");
    scene::write_nave(dir, p);
    for (const char* f : {"nave.json", "nave.obj", "nave.mtl"})
        EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
    const auto j = nlohmann::json::parse(slurp(dir + "/nave.json"));
    EXPECT_EQ(j["vitrail"], 1);
    EXPECT_EQ(j["meshes"][0]["file"], "nave.obj");
    // Count the OBJ's records and check the faces index existing vertices.
    const auto nave = scene::generate_nave(p);
    std::ifstream in(dir + "/nave.obj");
    std::string line;
    size_t v = 0, vn = 0, f = 0, max_index = 0;
    std::set<std::string> used;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) == 0)
            ++v;
        else if (line.rfind("vn ", 0) == 0)
            ++vn;
        else if (line.rfind("usemtl ", 0) == 0)
            used.insert(line.substr(7));
        else if (line.rfind("f ", 0) == 0) {
            ++f;
            std::istringstream ss(line.substr(2));
            std::string tok;
            while (ss >> tok) max_index = std::max(max_index, size_t(std::stoul(tok.substr(0, tok.find('/')))));
        }
    }
    EXPECT_EQ(v, nave.mesh.positions.size());
    EXPECT_EQ(vn, v);
    EXPECT_EQ(f, nave.mesh.triangle_count());
    EXPECT_EQ(max_index, v);
    for (const auto& name : used) EXPECT_TRUE(j["materials"].contains(name)) << name;
    const std::string mtl = slurp(dir + "/nave.mtl");
    for (const auto& name : nave.mesh.material_names) EXPECT_NE(mtl.find("newmtl " + name + "\n"), std::string::npos);
    // And through the importer the scene loader uses (Assimp): same triangles, same names,
    // bit-identical positions (shortest round-trip floats).
    const auto model = io::import_model(dir + "/nave.obj");
    EXPECT_EQ(model.mesh.triangle_count(), nave.mesh.triangle_count());
    EXPECT_EQ(model.degenerate_triangles, 0u);
    for (const auto& name : nave.mesh.material_names)
        EXPECT_NE(std::find(model.mesh.material_names.begin(), model.mesh.material_names.end(), name),
                  model.mesh.material_names.end())
            << name;
    const Bounds3f b0 = nave.mesh.bounds(), b1 = model.mesh.bounds();
    EXPECT_EQ(b0.lo, b1.lo);
    EXPECT_EQ(b0.hi, b1.hi);
    // Invalid parameters write nothing.
    p.bays = -1;
    EXPECT_THROW(scene::write_nave(test::temp_dir() + "/nave_out/bad", p), InputError);
    EXPECT_FALSE(std::filesystem::exists(test::temp_dir() + "/nave_out/bad/nave.json"));
}

TEST(Nave, SizesForBenchmarks) {
    // Informational (no timing assertion): triangle counts at benchmark sizes.
    scene::NaveParams p;
    p.bays = 200;
    const auto t0 = std::chrono::steady_clock::now();
    const auto big = scene::generate_nave(p);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(big.mesh.triangle_count(), 1000000u);
    std::printf("[ nave ] bays=200: %zu triangles, %zu vertices, generated in %.2f s\n", big.mesh.triangle_count(),
                big.mesh.positions.size(), s);
}

TEST(Nave, SceneSunAtItsDateMatchesTheLayoutSun) {
    // The "sun" entry's date and hour at Royaumont must put the sun where the windows and the
    // camera were laid out for (sun_azimuth_deg, sun_elevation_deg): within 3 degrees.
    const auto s = vitrail::scene::load_builtin_nave(2);
    ASSERT_FALSE(s.suns.empty());
    const vitrail::scene::NaveParams p;
    const auto nave = vitrail::scene::generate_nave(p);
    const float angle = std::acos(std::min(1.0f, dot(s.suns[0].to_sun, nave.sun_direction))) * 180.0f / vitrail::kPi;
    EXPECT_LT(angle, 3.0f);
    EXPECT_TRUE(s.environment.is_sky);
    EXPECT_FALSE(s.portals.empty()) << "the glass panes are the sky portals";
}
