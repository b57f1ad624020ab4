#pragma once
// Light sensors of a scene (scene key "sensors", docs/scene-format.md): points with a normal
// at which src/vitrail/analysis/ measures illuminance and UV irradiance by dedicated sensor
// rays (docs/light-analysis.md). A grid entry is expanded at load time into point sensors
// over the triangles of a named mesh.
#include <string>
#include <vector>

#include "vitrail/core/math.h"
#include "vitrail/core/params.h"

namespace vitrail::scene {

class Scene;

struct Sensor {
    std::string name;
    Vec3f position;
    Vec3f normal;  // unit: the side the sensor faces
};

// Point sensors `spacing_m` apart over the triangles of mesh `mesh` (a scene mesh's name: its
// "file" entry) whose material is `material` (empty: any): on each triangle, the points of a
// square lattice of that spacing in the plane of the two axes its normal is least along,
// lifted onto the triangle, facing its geometric normal (a floor's lattice is a square grid in
// x, y); a point on an edge that triangles share is taken once. Named "NAME/0", "NAME/1", ... in mesh order. InputError (naming `what`) for an
// unknown mesh or material, a bad spacing, or more than max_sensors points.
std::vector<Sensor> grid_sensors(const Scene& scene, const std::string& name, const std::string& mesh,
                                 const std::string& material, double spacing_m, const std::string& what,
                                 size_t max_sensors = 1000000);

// The sensors of a "sensors" list (its meshes already in `scene`): [{"name", "position",
// "normal"} | {"name", "grid": {"mesh", "spacing_m"[, "material"]}}], names unique. InputError
// naming file and pointer for a bad entry. expand_grids false: grid entries are checked but
// give no sensor.
std::vector<Sensor> parse_sensors(const Scene& scene, const Json& list, const std::string& file,
                                  const std::string& pointer, bool expand_grids = true);

}  // namespace vitrail::scene
