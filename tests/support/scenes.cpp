#include "support/scenes.h"

#include <cmath>
#include <map>

namespace vitrail::test {

geometry::TriangleMesh quad_mesh(Vec3f p0, Vec3f u, Vec3f v, const std::string& material) {
    geometry::TriangleMesh m;
    m.name = "quad";
    m.positions = {p0, p0 + u, p0 + u + v, p0 + v};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = {0, 0};
    m.material_names = {material};
    return m;
}

geometry::TriangleMesh sphere_mesh(Vec3f c, float r, int nu, int nv, const std::string& material) {
    geometry::TriangleMesh m;
    m.name = "sphere";
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            const float th = kPi * j / nv, ph = 2 * kPi * i / nu;
            const Vec3f n{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
            m.positions.push_back(c + n * r);
            m.normals.push_back(n);
        }
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const uint32_t a = j * (nu + 1) + i, b = a + 1, cc = a + nu + 1, d = cc + 1;
            if (j > 0) m.indices.insert(m.indices.end(), {a, cc, b});
            if (j < nv - 1) m.indices.insert(m.indices.end(), {b, cc, d});
        }
    m.material.assign(m.indices.size() / 3, 0);
    m.material_names = {material};
    return m;
}

geometry::TriangleMesh merge(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b) {
    geometry::TriangleMesh m = a;
    const uint32_t base = static_cast<uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    for (uint32_t i : b.indices) m.indices.push_back(base + i);
    for (uint32_t mi : b.material) {
        const std::string& name = b.material_names[mi];
        auto it = std::find(m.material_names.begin(), m.material_names.end(), name);
        uint32_t id = static_cast<uint32_t>(it - m.material_names.begin());
        if (it == m.material_names.end()) m.material_names.push_back(name);
        m.material.push_back(id);
    }
    return m;
}

geometry::TriangleMesh box_mesh(Vec3f lo, Vec3f hi, bool inward, const std::string& material) {
    const Vec3f d = hi - lo;
    const Vec3f ex{d.x, 0, 0}, ey{0, d.y, 0}, ez{0, 0, d.z};
    // Six outward quads (u x v points out).
    geometry::TriangleMesh m = quad_mesh(lo, ey, ex, material);  // z = lo (down)
    m = merge(m, quad_mesh(lo + ez, ex, ey, material));          // z = hi (up)
    m = merge(m, quad_mesh(lo, ex, ez, material));               // y = lo
    m = merge(m, quad_mesh(lo + ey, ez, ex, material));          // y = hi
    m = merge(m, quad_mesh(lo, ez, ey, material));               // x = lo
    m = merge(m, quad_mesh(lo + ex, ey, ez, material));          // x = hi
    if (inward)
        for (size_t t = 0; t < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
    return m;
}

scene::Scene scene_from(const Json& json, const scene::MeshMap& meshes) {
    return scene::load_scene_json(json, "test scene", ".", meshes);
}

scene::Scene sunlit_sphere_on_plane() {
    Json j;
    j["camera"] = {{"eye", {0, -7, 1.2}}, {"look_at", {0, 0, 1.2}}, {"up", {0, 0, 1}},
                   {"fov_deg", 40},       {"width", 48},           {"height", 32}};
    j["render"] = {{"spp", 4}, {"integrator", "path"}, {"max_depth", 6}};
    j["materials"] = {{"grey", {{"type", "diffuse"}, {"reflectance", 0.6}}}};
    j["meshes"] = Json::array({{{"file", "plane"}}, {{"file", "sphere"}}});
    j["lights"] = Json::array({{{"type", "sun"},
                                {"direction", {0.6, -0.3, 0.74}},
                                {"irradiance", 5.0},
                                {"angular_diameter_deg", 20}}});
    scene::MeshMap m;
    m["plane"] = quad_mesh({-50, -50, 0}, {100, 0, 0}, {0, 100, 0}, "grey");
    m["sphere"] = sphere_mesh({0, 0, 1}, 1.0f, 24, 12, "grey");
    return scene_from(j, m);
}

double channel_mean(const ImageF& img, int channel) {
    double s = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) s += img.pixel(x, y)[channel];
    return s / (double(img.width) * img.height);
}

}  // namespace vitrail::test
