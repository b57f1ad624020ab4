// Grid sensors over a mesh (scene/sensors.h).
#include "vitrail/scene/sensors.h"

#include <cmath>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/scene/scene.h"

namespace vitrail::scene {

std::vector<Sensor> grid_sensors(const Scene& scene, const std::string& name, const std::string& mesh,
                                 const std::string& material, double spacing_m, const std::string& what,
                                 size_t max_sensors) {
    if (!(spacing_m > 0) || !std::isfinite(spacing_m))
        input_error("{}: spacing_m must be a positive number of metres", what);
    const SceneMesh* m = nullptr;
    std::string known;
    for (const auto& sm : scene.meshes) {
        if (sm.name == mesh) m = &sm;
        known += (known.empty() ? "'" : ", '") + sm.name + "'";
    }
    if (!m) input_error("{}: unknown mesh '{}' (the scene's meshes: {})", what, mesh, known);
    uint32_t mat = UINT32_MAX;
    if (!material.empty()) {
        for (size_t i = 0; i < scene.materials.size(); ++i)
            if (scene.materials[i].name == material) mat = static_cast<uint32_t>(i);
        if (mat == UINT32_MAX) input_error("{}: unknown material '{}'", what, material);
    }
    std::vector<Sensor> out;
    // Lattice points taken: indices, projection axis, height along it (0.1 mm).
    std::set<std::tuple<long, long, int, long long>> seen;
    const double d = spacing_m;
    for (size_t t = 0; t < m->triangle_count(); ++t) {
        if (mat != UINT32_MAX && m->material[t] != mat) continue;
        const Vec3f a = m->vertex(m->indices[3 * t]), b = m->vertex(m->indices[3 * t + 1]),
                    c = m->vertex(m->indices[3 * t + 2]);
        const Vec3f n = cross(b - a, c - a);
        const float len = length(n);
        if (!(len > 0)) continue;
        const Vec3f nn = n / len;
        // Project on the plane of the two axes the normal is least along (k: the dropped axis).
        const float ax = std::fabs(nn.x), ay = std::fabs(nn.y), az = std::fabs(nn.z);
        const int k = (az >= ax && az >= ay) ? 2 : (ay >= ax ? 1 : 0);
        const int i0 = (k + 1) % 3, i1 = (k + 2) % 3;
        const double pa[2] = {a[i0], a[i1]}, pb[2] = {b[i0], b[i1]}, pc[2] = {c[i0], c[i1]};
        const double area2 = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pc[0] - pa[0]) * (pb[1] - pa[1]);
        if (area2 == 0) continue;
        const double lo0 = std::min({pa[0], pb[0], pc[0]}), hi0 = std::max({pa[0], pb[0], pc[0]});
        const double lo1 = std::min({pa[1], pb[1], pc[1]}), hi1 = std::max({pa[1], pb[1], pc[1]});
        // Lattice points (i + 1/2) d, (j + 1/2) d.
        const long j_lo = static_cast<long>(std::ceil(lo1 / d - 0.5)),
                   j_hi = static_cast<long>(std::floor(hi1 / d - 0.5));
        const long i_lo = static_cast<long>(std::ceil(lo0 / d - 0.5)),
                   i_hi = static_cast<long>(std::floor(hi0 / d - 0.5));
        if (double(i_hi - i_lo + 1) * double(j_hi - j_lo + 1) > double(max_sensors) * 4)
            input_error("{}: spacing_m {} gives more than {} sensors", what, spacing_m, max_sensors);
        for (long j = j_lo; j <= j_hi; ++j)
            for (long i = i_lo; i <= i_hi; ++i) {
                const double q0 = (i + 0.5) * d, q1 = (j + 0.5) * d;
                // Barycentrics in the projected plane.
                const double w1 = ((q0 - pa[0]) * (pc[1] - pa[1]) - (pc[0] - pa[0]) * (q1 - pa[1])) / area2;
                const double w2 = ((pb[0] - pa[0]) * (q1 - pa[1]) - (q0 - pa[0]) * (pb[1] - pa[1])) / area2;
                const double w0 = 1.0 - w1 - w2;
                if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                const Vec3f q = a * float(w0) + b * float(w1) + c * float(w2);
                // A lattice point on an edge two triangles share belongs to the first one.
                if (!seen.insert({i, j, k, std::llround(double(q[k]) * 1e4)}).second) continue;
                Sensor s;
                s.name = fmt::format("{}/{}", name, out.size());
                s.position = q;
                s.normal = nn;
                out.push_back(s);
                if (out.size() > max_sensors)
                    input_error("{}: spacing_m {} gives more than {} sensors", what, spacing_m, max_sensors);
            }
    }
    if (out.empty()) input_error("{}: no sensor fits on mesh '{}' at spacing_m {}", what, mesh, spacing_m);
    return out;
}

std::vector<Sensor> parse_sensors(const Scene& scene, const Json& list, const std::string& file,
                                  const std::string& pointer, bool expand_grids) {
    if (!list.is_array()) input_error("{}: {}: expected an array of sensors", file, pointer);
    std::vector<Sensor> out;
    std::set<std::string> names;
    for (size_t i = 0; i < list.size(); ++i) {
        JsonObject o(list[i], file, fmt::format("{}/{}", pointer, i));
        const std::string name = o.string("name");
        if (name.empty()) o.fail("name", "must not be empty");
        if (o.has("grid")) {
            if (o.has("position") || o.has("normal")) o.fail("grid", "give either grid or position and normal");
            JsonObject g = o.object("grid");
            const std::string mesh = g.string("mesh");
            const double spacing = g.number_in("spacing_m", 0, 1e-4, 1e6);
            const std::string material = g.string("material", "");
            g.finish();
            if (expand_grids)
                for (auto& s : grid_sensors(scene, name, mesh, material, spacing, g.where("mesh"))) {
                    if (!names.insert(s.name).second) o.fail("name", fmt::format("duplicate sensor name '{}'", s.name));
                    out.push_back(std::move(s));
                }
        } else {
            Sensor s;
            s.name = name;
            s.position = o.vec3("position");
            s.normal = o.vec3("normal");
            if (!is_finite(s.position)) o.fail("position", "must be finite");
            if (!(length(s.normal) > 0) || !is_finite(s.normal)) o.fail("normal", "must be a non-zero vector");
            s.normal = normalize(s.normal);
            if (!names.insert(name).second) o.fail("name", fmt::format("duplicate sensor name '{}'", name));
            out.push_back(std::move(s));
        }
        o.finish();
    }
    return out;
}

}  // namespace vitrail::scene
