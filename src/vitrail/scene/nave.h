#pragma once
// The built-in scene of `vitrail generate nave`: a procedural Cistercian Gothic nave after the
// abbey church of Royaumont (1228-1235): aisled nave of `bays` bays on cylindrical piers,
// pointed arcades, lancet windows in the aisle walls and the clerestory, quadripartite rib
// vaults, a flat chevet with a triplet of lancets, a west wall, lean-to and gable roofs.
// The building is closed: daylight enters only through the glass (one-sided sheets set in
// the window reveals). See docs/nave.md for the section and the sources of the dimensions.
//
// World frame: metres, Z up, +X east, +Y north. The altar (east end) is toward +X; the west
// wall's inner face is the plane x = 0; the nave axis is y = 0; the floor is z = 0.
//
// NaveParams (all lengths in metres):
//   key                     default  meaning
//   bays                    6        number of bays (linear in the triangle count)
//   bay_length_m            6.5      pier axis to pier axis along the nave
//   span_m                  11.0     nave width between the pier axes
//   height_m                21.0     nave vault crown above the floor
//   segments                12       tessellation of curves (arches, vaults, piers)
//   aisles                  true     side aisles behind the arcades (else single-cell nave)
//   aisle_width_m           5.0      pier axis to the inner face of the aisle wall
//   aisle_height_m          11.0     aisle vault crown
//   pier_diameter_m         1.3      cylindrical piers
//   wall_thickness_m        1.2      outer walls (aisle walls, west wall, chevet)
//   upper_wall_thickness_m  0.9      wall carried by the arcades (clerestory wall)
//   stained_glass           false    chevet triplet and every other south aisle window get
//                                    red/blue bands (`generate nave --stained-glass`); else
//                                    every window is clear, slightly green glass (Cistercian)
//   sun_azimuth_deg         235      direction toward the sun, clockwise from north
//   sun_elevation_deg       38       its elevation above the horizon
#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vitrail/core/math.h"
#include "vitrail/geometry/mesh.h"

namespace vitrail::scene {

struct NaveParams {
    int bays = 6;
    float bay_length_m = 6.5f;
    float span_m = 11.0f;    // nave width between pier axes
    float height_m = 21.0f;  // vault crown
    int segments = 12;       // curve tessellation
    bool aisles = true;
    float aisle_width_m = 5.0f;
    float aisle_height_m = 11.0f;
    float pier_diameter_m = 1.3f;
    float wall_thickness_m = 1.2f;
    float upper_wall_thickness_m = 0.9f;
    bool stained_glass = false;
    float sun_azimuth_deg = 235.0f;
    float sun_elevation_deg = 38.0f;
    // The scene's "sun" entry: this local time (Paris mean time, UTC+00:09) at Royaumont puts the
    // sun at about sun_azimuth_deg / sun_elevation_deg (Julian calendar date).
    std::string sun_time = "1250-04-10T14:45:00+00:09";
};

// Material names used by the generated mesh (bound by the OBJ's usemtl names).
inline constexpr const char* kStoneFloor = "stone_floor";
inline constexpr const char* kStoneWall = "stone_wall";
inline constexpr const char* kStonePier = "stone_pier";
inline constexpr const char* kStoneVault = "stone_vault";
inline constexpr const char* kGlass = "glass";
inline constexpr const char* kStainedGlassRed = "stained_glass_red";
inline constexpr const char* kStainedGlassBlue = "stained_glass_blue";

// Throws InputError naming the first out-of-range parameter ("nave: bays must be ...").
void validate(const NaveParams& params);

struct GeneratedNave {
    geometry::TriangleMesh mesh;
    Vec3f camera_eye;
    Vec3f camera_look_at;
    float camera_fov_deg = 60.0f;  // vertical
    Vec3f sun_direction;           // unit vector pointing toward the sun
    // World-space bounding parallelogram of each window's glass: origin (lower corner), edge
    // u (horizontal), edge v (vertical), unit outward normal (toward the sky).
    std::vector<std::array<Vec3f, 4>> window_quads;
};

// Validates `params` and builds the nave. Deterministic: same parameters, same bits.
GeneratedNave generate_nave(const NaveParams& params);

// The scene description (format v1, docs/scene-format.md) referring to `mesh_file`.
nlohmann::json nave_scene_json(const GeneratedNave& nave, const NaveParams& params,
                               const std::string& mesh_file = "nave.obj");

// Writes dir/nave.obj, dir/nave.mtl and dir/nave.json (each atomically), creating dir.
void write_nave(const std::string& dir, const NaveParams& params);

}  // namespace vitrail::scene
