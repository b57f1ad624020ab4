#pragma once
// A triangle mesh as loaded (Assimp) or generated (the built-in nave), before it is given to
// the acceleration structure. Units: metres.
#include <cstdint>
#include <string>
#include <vector>

#include "vitrail/core/math.h"

namespace vitrail::geometry {

struct TriangleMesh {
    std::string name;
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;      // per vertex, optional (empty: geometric normals)
    std::vector<Vec2f> uvs;          // per vertex, optional
    std::vector<uint32_t> indices;   // 3 per triangle
    std::vector<uint32_t> material;  // per triangle: index into material_names
    std::vector<std::string> material_names;

    size_t triangle_count() const { return indices.size() / 3; }
    Bounds3f bounds() const {
        Bounds3f b;
        for (const auto& p : positions) b.extend(p);
        return b;
    }
};

}  // namespace vitrail::geometry
