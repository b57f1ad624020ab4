#pragma once
// The one wrapper around Embree 3 (every rtc* call of vitrail is in accel.cpp).
// The caller keeps the meshes alive and unchanged while the Accel exists (the test reads them). Closest-hit and
// occlusion queries, one ray or a batch.
//
// Hits do not depend on the BVH (docs/ddm.md, determinism): Embree traverses its BVH over
// slightly enlarged copies of the triangles, and every triangle it reports is decided by one
// watertight test (Woop, Benthin & Wald 2013) of the ray and the original three vertex floats,
// which also gives t, u, v; occluded(r) == intersect(r).valid(). A hit needs t in
// [t_lo, t_hi]. Of the triangles a ray meets at the same smallest t (coplanar, overlapping
// faces: a block standing on a floor; a ray through a shared edge), the one with the lowest
// global primitive id wins, whatever order the traversal meets them in. The copies cost
// 84 bytes per triangle (the enlarged one Embree builds on, 48, and the original vertices
// per triangle the filters read, 36; counted in memory_bytes()). A mesh may carry an alpha
// cut-out (AlphaMask): its triangles are absent where the mask says so, for every query; and
// its materials a Visibility: a triangle seen only by rays from the camera, or by all but those.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "vitrail/geometry/ray.h"

namespace vitrail::geometry {

// An alpha cut-out (docs/scene-format.md, "Alpha cut-outs"): a mask over a mesh's uvs, already
// thresholded, that makes the surface absent where a texel is 0. The filters below apply it to
// every triangle the watertight test accepts, at the test's own barycentrics, so a cut-out hit
// is decided by the ray and the triangle alone, like every other hit (no BVH dependence).
// Texel (x, y) covers uv [x/W, (x+1)/W) x (1 - (y+1)/H, 1 - y/H] (row 0 at the top, v = 1: the
// textures' orientation, docs/materials.md "Textures"); nearest texel, uvs wrap (repeat).
struct AlphaMask {
    int width = 0, height = 0;
    std::vector<uint8_t> present;  // width * height, row 0 first: 1 = the surface is there

    bool at(float u, float v) const {
        const float fx = std::floor(u * static_cast<float>(width)),
                    fy = std::floor((1.0f - v) * static_cast<float>(height));
        if (!(std::fabs(fx) < 0x1p40f && std::fabs(fy) < 0x1p40f)) return true;  // no texel: keep the surface
        const int64_t x = static_cast<int64_t>(fx) % width, y = static_cast<int64_t>(fy) % height;
        return present[static_cast<size_t>((y < 0 ? y + height : y) * width + (x < 0 ? x + width : x))] != 0;
    }
};

// Which rays see a material's surfaces (docs/scene-format.md, "visibility"): every ray; only
// the rays from the camera (Ray::from_camera: a camera ray and the specular chain after it), a
// shape seen but casting no shadow and lighting nothing, as Virtuelium's lamp geometry; or every
// ray but those, an emitter the camera does not see. Decided in the filters, per triangle, so it
// holds for every query and in every sub-model.
enum class Visibility : uint8_t { All = 0, CameraOnly = 1, HiddenFromCamera = 2 };

// Triangle data as Embree reads it: positions with one float of padding at the end of the
// array (Embree reads vertex buffers with 16-byte loads), 3 indices per triangle.
struct AccelMeshView {
    const float* positions = nullptr;  // 3 floats per vertex, array padded by >= 1 float
    size_t vertex_count = 0;
    const uint32_t* indices = nullptr;
    size_t triangle_count = 0;
    // Global primitive ids: global_prim[i] when given, otherwise prim_offset + i.
    const uint32_t* global_prim = nullptr;
    uint32_t prim_offset = 0;
    // Per-triangle material index, read by shadow() against its table of pane materials
    // (null: no triangle of this mesh is a pane).
    const uint32_t* material = nullptr;
    // An alpha cut-out over the per-vertex uvs (both set, or neither: a mesh without one pays
    // nothing, its triangles get the filters without the mask test).
    const AlphaMask* alpha = nullptr;
    const Vec2f* uvs = nullptr;
    // Visibility by material index (with `material`; null: every triangle is seen by every ray).
    const Visibility* material_visibility = nullptr;
};

// A thin pane a shadow ray crosses (Accel::shadow): its hit, and its global primitive id.
struct PaneHit {
    Hit hit;
    uint32_t global = kInvalidId;
};

// What one shadow query found. The panes are those with t in [pane_lo, pane_hi) (each
// triangle once), the first kMaxPanes of them in (t, global id) order: an order of the ray,
// whatever order the traversal met them in, so what is computed from them in this order does
// not depend on the BVH (docs/architecture.md, "Shadow rays").
struct ShadowHits {
    static constexpr int kMaxPanes = 8;
    bool blocked = false;  // a triangle that is not a pane lies on the ray (t in [t_lo, t_hi])
    bool more = false;     // more panes than kMaxPanes: query again from past the last one
    int count = 0;
    PaneHit panes[kMaxPanes];
};

// Embree's build quality: High (spatial splits: the best BVH, the slowest build) for what is
// built once; Medium (binned SAH: builds several times faster) for sub-models loaded again and
// again out of core. The hits do not depend on it (see above).
enum class BuildQuality { Medium, High };

class Accel {
public:
    explicit Accel(BuildQuality quality = BuildQuality::High);
    ~Accel();
    Accel(const Accel&) = delete;
    Accel& operator=(const Accel&) = delete;

    // Returns the mesh id (Embree geometry id), consecutive from 0.
    uint32_t add_mesh(const AccelMeshView& mesh);
    void commit();

    Hit intersect(const Ray& ray) const;
    bool occluded(const Ray& ray) const;
    // A shadow ray through thin panes as one occlusion query (rtcOccluded1): any triangle on
    // [t_lo, t_hi] whose material m has pane_material[m] == 0 blocks it; the panes (material
    // flagged) do not, and those with t in [pane_lo, pane_hi) are collected in `out`.
    // pane_material is indexed by the meshes' material indices (AccelMeshView::material).
    void shadow(const Ray& ray, float pane_lo, float pane_hi, const uint8_t* pane_material, ShadowHits& out) const;
    // The batch form, through Embree's stream API (rtcIntersect1M): hits[i] for rays[i], the
    // one-ray answer whatever the coherence (the filters decide every hit). Coherence::Coherent
    // lets Embree trace neighbouring rays of the batch as packets
    // (RTC_INTERSECT_CONTEXT_FLAG_COHERENT): worth it for a camera tile's primary rays, a loss
    // for scattered ones (docs/architecture.md, "Performance").
    enum class Coherence { Incoherent, Coherent };
    void intersect(std::span<const Ray> rays, std::span<Hit> hits, Coherence c = Coherence::Incoherent) const;

    // Bytes Embree has allocated (device memory monitor).
    int64_t memory_bytes() const;
    size_t mesh_count() const { return m_mesh_count; }

    struct Impl;

private:
    std::unique_ptr<Impl> m_impl;
    size_t m_mesh_count = 0;
};

// An Accel over meshes that expose positions (padded float array), indices, vertex_count() and
// triangle_count(): the whole scene's meshes and a sub-domain's sub-meshes alike.
// material_visibility: by material index (null: all visible).
template <typename Meshes>
std::unique_ptr<Accel> build_accel(const Meshes& meshes, BuildQuality quality = BuildQuality::High,
                                   const Visibility* material_visibility = nullptr) {
    auto accel = std::make_unique<Accel>(quality);
    for (const auto& m : meshes) {
        AccelMeshView v;
        v.positions = m.positions.data();
        v.vertex_count = m.vertex_count();
        v.indices = m.indices.data();
        v.triangle_count = m.triangle_count();
        if constexpr (requires { m.global_prim; })
            v.global_prim = m.global_prim.data();
        else
            v.prim_offset = m.prim_offset;
        if constexpr (requires { m.material; })
            if (m.material.size() == m.triangle_count()) {
                v.material = m.material.data();
                v.material_visibility = material_visibility;
            }
        if constexpr (requires { m.alpha; })
            if (m.alpha && m.uvs.size() == m.vertex_count()) {
                v.alpha = m.alpha.get();
                v.uvs = m.uvs.data();
            }
        accel->add_mesh(v);
    }
    accel->commit();
    return accel;
}

}  // namespace vitrail::geometry
