#pragma once
// Normal maps (docs/scene-format.md, "Normal maps"): a mesh's image of unit normals that replaces
// the shading normal at each surface point. A texel c (3 channels in [0, 1]) is the normal
// 2c - 1, either in tangent space (x along dp/du, y along dp/dv, z along the interpolated
// shading normal) or in the mesh file's object space (then carried by the mesh's transform).
// Applied once where a hit becomes a SurfacePoint (Scene::surface); a mesh without a map pays
// one null-pointer test.
#include <cstdint>
#include <string>
#include <vector>

#include "vitrail/core/math.h"

namespace vitrail::scene {

struct SurfacePoint;

class NormalMap {
public:
    enum class Space : uint8_t { kTangent, kObject };

    // Reads an 8-bit PNG or JPEG (values not sRGB-decoded: a normal map is data) or an EXR (R, G, B).
    // object_to_world: the 3x3 matrix (row-major) that carries object-space normals to the
    // scene (the inverse transpose of the mesh's transform; used by kObject). InputError
    // naming the file when it cannot be read or holds no usable normal.
    static NormalMap load(const std::string& path, Space space, const float object_to_world[9]);
    // From texels directly (row 0 is the top of the image, v = 1), for tests.
    static NormalMap from_texels(int width, int height, std::vector<Vec3f> normals, Space space,
                                 const float object_to_world[9], std::string source);

    // Replaces sp.ns by the mapped normal at sp.uv; dpdu and dpdv are the triangle's position
    // derivatives (tangent space; zero without uvs: any frame around ns is used).
    void apply(SurfacePoint& sp, Vec3f dpdu, Vec3f dpdv) const;
    // The decoded normal (not normalised) at uv: bilinear, wrapping (repeat).
    Vec3f lookup(Vec2f uv) const;

    Space space() const { return m_space; }
    const std::string& source() const { return m_source; }

private:
    int m_width = 0, m_height = 0;
    std::vector<Vec3f> m_normals;  // 2c - 1, row-major, row 0 at the top
    Space m_space = Space::kTangent;
    float m_object_to_world[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::string m_source;
};

}  // namespace vitrail::scene
