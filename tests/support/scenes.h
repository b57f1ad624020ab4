#pragma once
// Scene builders for tests: meshes made in code and scene JSON around them.
#include <string>

#include "vitrail/core/image.h"
#include "vitrail/geometry/mesh.h"
#include "vitrail/scene/scene.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail::test {

// An axis-aligned box; inward = true makes the normals face the inside (a room).
geometry::TriangleMesh box_mesh(Vec3f lo, Vec3f hi, bool inward, const std::string& material);
// A quad p0, p0+u, p0+u+v, p0+v (normal = u x v).
geometry::TriangleMesh quad_mesh(Vec3f p0, Vec3f u, Vec3f v, const std::string& material);
// A UV sphere of radius r at c (outward normals), nu x nv facets.
geometry::TriangleMesh sphere_mesh(Vec3f c, float r, int nu, int nv, const std::string& material);
// Concatenates meshes (material names merged).
geometry::TriangleMesh merge(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b);

// Scene from JSON with meshes given in memory ("meshes": [{"file": NAME}] refers to them).
scene::Scene scene_from(const Json& json, const scene::MeshMap& meshes);

// A diffuse sphere on a diffuse plane under a sun of 20 degrees' disc (a soft shadow: next-event
// estimation is noisy in the penumbra, indirect light between the two everywhere), seen at
// 48 x 32 with the horizon across the image: above it the black sky has no noise at all. Path
// tracing, 4 spp, max depth 6 (tests of the noise estimate and the denoiser).
scene::Scene sunlit_sphere_on_plane();

// Mean of one channel over an image.
double channel_mean(const ImageF& img, int channel);

}  // namespace vitrail::test
