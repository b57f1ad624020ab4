#include "vitrail/scene/scene.h"
#include "vitrail/scene/normal_map.h"

#include "vitrail/spectral/observer.h"

namespace vitrail::scene {

const char* to_string(IntegratorKind k) {
    switch (k) {
        case IntegratorKind::Direct: return "direct";
        case IntegratorKind::Path: return "path";
        case IntegratorKind::Photon: return "photon";
        case IntegratorKind::Sppm: return "sppm";
    }
    return "?";
}

bool integrator_from_string(const std::string& name, IntegratorKind& out) {
    for (IntegratorKind k :
         {IntegratorKind::Direct, IntegratorKind::Path, IntegratorKind::Photon, IntegratorKind::Sppm})
        if (name == to_string(k)) {
            out = k;
            return true;
        }
    return false;
}

Scene::Scene() : m_accel(std::make_unique<geometry::Accel>()) {}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

void Scene::add_mesh(SceneMesh mesh) {
    mesh.prim_offset = static_cast<uint32_t>(stats.triangles);
    if (mesh.positions.size() % 3 == 0) mesh.positions.push_back(0.0f);  // Embree padding
    for (size_t i = 0; i < mesh.vertex_count(); ++i) bounds.extend(mesh.vertex(static_cast<uint32_t>(i)));
    stats.triangles += mesh.triangle_count();
    stats.vertices += mesh.vertex_count();
    stats.mesh_bytes += static_cast<int64_t>(mesh.positions.size() * 4 + mesh.normals.size() * 12 +
                                             mesh.uvs.size() * 8 + mesh.indices.size() * 4 + mesh.material.size() * 4);
    meshes.push_back(std::move(mesh));
}

void Scene::finalize() {
    material_visibility.clear();
    for (const Material& m : materials) material_visibility.push_back(m.visibility);
    m_accel = geometry::build_accel(meshes, geometry::BuildQuality::High, material_visibility.data());

    // Emissive triangles, picked in proportion to area x peak radiance.
    area_lights = {};
    double total = 0;
    for (uint32_t mi = 0; mi < meshes.size(); ++mi) {
        const auto& m = meshes[mi];
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            const Material& mat = materials[m.material[t]];
            if (!mat.emissive || mat.visibility == geometry::Visibility::CameraOnly) continue;  // seen, not a light
            const float a = triangle_area(mi, t);
            area_lights.triangles.push_back({mi, t, a});
            total += a * mat.emission.max_value();
            area_lights.cdf.push_back(static_cast<float>(total));
        }
    }
    stats.emissive_triangles = area_lights.triangles.size();
    area_lights.total_power = total;
    area_lights.pick_pdf.resize(area_lights.triangles.size());
    double prev = 0;
    for (size_t i = 0; i < area_lights.cdf.size(); ++i) {
        const double c = area_lights.cdf[i];
        area_lights.pick_pdf[i] = static_cast<float>((c - prev) / total);
        prev = c;
        area_lights.cdf[i] = static_cast<float>(c / total);
    }
    if (!area_lights.cdf.empty()) area_lights.cdf.back() = 1.0f;
    // Portals: every pass-through (thin glass) triangle, picked by area.
    portals = {};
    std::vector<double> areas;
    for (uint32_t mi = 0; mi < meshes.size(); ++mi) {
        const auto& m = meshes[mi];
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            if (!materials[m.material[t]].passes_shadow_rays()) continue;
            const float a = triangle_area(mi, t);
            portals.triangles.push_back({mi, t, a});
            areas.push_back(a);
            portals.total_area += a;
        }
    }
    if (!areas.empty()) portals.pick = AliasTable(areas);
    if (sun_input) set_sun_time(sun_input->time);
    for (auto& s : suns) s.prepare();
}

void Scene::set_sun_time(const sun::CivilTime& time) {
    sun_input->time = time;
    sun_state = sun::compute_sun(*sun_input);
    SunLight s;
    s.to_sun = sun_state.position.direction_enu;
    s.half_angle_rad = static_cast<float>(sun_state.angular_radius_deg * kPiD / 180.0);
    s.irradiance = sun_state.above_horizon ? sun_state.direct_normal_dense : DenseSpectrum(0.0f);
    s.prepare();
    if (suns.empty())
        suns.push_back(s);
    else
        suns[0] = s;
    if (sun_sky) environment.set_sky(sun_state.sky);
}

float Scene::triangle_area(uint32_t mesh, uint32_t prim) const {
    const auto& m = meshes[mesh];
    const Vec3f a = m.vertex(m.indices[3 * prim]), b = m.vertex(m.indices[3 * prim + 1]),
                c = m.vertex(m.indices[3 * prim + 2]);
    return 0.5f * length(cross(b - a, c - a));
}

Vec3f Scene::sample_triangle(uint32_t mesh, uint32_t prim, float u1, float u2, Vec3f* normal) const {
    const auto& m = meshes[mesh];
    const Vec3f a = m.vertex(m.indices[3 * prim]), b = m.vertex(m.indices[3 * prim + 1]),
                c = m.vertex(m.indices[3 * prim + 2]);
    // Uniform barycentrics (Turk 1990 / pbrt's square-root map).
    const float su = std::sqrt(u1);
    const float b0 = 1.0f - su, b1 = u2 * su;
    if (normal) *normal = normalize(cross(b - a, c - a));
    return a * b0 + b * b1 + c * (1.0f - b0 - b1);
}

SurfacePoint interpolate_surface(const float* pos, const Vec3f* normals, const Vec2f* uvs, uint32_t i0, uint32_t i1,
                                 uint32_t i2, float u, float v) {
    auto vtx = [&](uint32_t i) { return Vec3f{pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]}; };
    const Vec3f a = vtx(i0), b = vtx(i1), c = vtx(i2);
    const float w = 1.0f - u - v;
    SurfacePoint sp;
    // The point from barycentrics is more accurate than o + t d (Wächter & Binder 2019).
    sp.p = a * w + b * u + c * v;
    const Vec3f n = cross(b - a, c - a);
    const float n_len = length(n);
    sp.ng = n / n_len;
    sp.area = 0.5f * n_len;
    sp.ns = sp.ng;
    if (normals) {
        const Vec3f sn = normals[i0] * w + normals[i1] * u + normals[i2] * v;
        const float len = length(sn);
        if (len > 0 && std::isfinite(len)) {
            sp.ns = sn / len;
            if (dot(sp.ns, sp.ng) < 0) sp.ns = -sp.ns;
        }
    }
    if (uvs) {
        const Vec2f ua = uvs[i0], ub = uvs[i1], uc = uvs[i2];
        sp.uv = {ua.x * w + ub.x * u + uc.x * v, ua.y * w + ub.y * u + uc.y * v};
    }
    return sp;
}

// The mesh's normal map at sp (docs/scene-format.md, "Normal maps"): the triangle's dp/du and
// dp/dv from its uvs (Pharr et al., PBRT 3rd ed., eq. 3.12; zero without uvs).
static void apply_normal_map(const SceneMesh& m, uint32_t prim, SurfacePoint& sp) {
    Vec3f dpdu, dpdv;
    if (!m.uvs.empty()) {
        const uint32_t i0 = m.indices[3 * prim], i1 = m.indices[3 * prim + 1], i2 = m.indices[3 * prim + 2];
        const Vec3f e1 = m.vertex(i1) - m.vertex(i0), e2 = m.vertex(i2) - m.vertex(i0);
        const float du1 = m.uvs[i1].x - m.uvs[i0].x, dv1 = m.uvs[i1].y - m.uvs[i0].y;
        const float du2 = m.uvs[i2].x - m.uvs[i0].x, dv2 = m.uvs[i2].y - m.uvs[i0].y;
        const float det = du1 * dv2 - dv1 * du2;
        if (det != 0 && std::isfinite(1.0f / det)) {
            const float r = 1.0f / det;
            dpdu = (e1 * dv2 - e2 * dv1) * r;
            dpdv = (e2 * du1 - e1 * du2) * r;
        }
    }
    m.normal_map->apply(sp, dpdu, dpdv);
}

SurfacePoint Scene::surface(const geometry::Ray&, const geometry::Hit& hit) const {
    const auto& m = meshes[hit.mesh];
    SurfacePoint sp = interpolate_surface(m.positions.data(), m.normals.empty() ? nullptr : m.normals.data(),
                                          m.uvs.empty() ? nullptr : m.uvs.data(), m.indices[3 * hit.prim],
                                          m.indices[3 * hit.prim + 1], m.indices[3 * hit.prim + 2], hit.u, hit.v);
    sp.material = m.material[hit.prim];
    sp.global_prim = m.prim_offset + hit.prim;
    if (m.normal_map) [[unlikely]]
        apply_normal_map(m, hit.prim, sp);
    return sp;
}

static double luminance_of(const DenseSpectrum& s) {
    const auto& obs = spectral::Observer::cie1931();
    double y = 0;
    for (int l = spectral::Observer::kFirstNm; l <= spectral::Observer::kLastNm; ++l)
        y += s(static_cast<float>(l)) * obs.table()[l - spectral::Observer::kFirstNm][1];
    return spectral::kMaxLuminousEfficacy * y;
}

double Scene::reference_luminance() const {
    double ref = 0;
    for (const auto& s : suns) ref = std::max(ref, luminance_of(s.irradiance) / kPiD);
    for (const auto& m : materials)
        if (m.emissive) ref = std::max(ref, luminance_of(m.emission));
    if (environment.present) ref = std::max(ref, environment.horizontal_illuminance_lux() / kPiD);
    ref = std::max(ref, local_lights.reference_luminance(bounds));
    return ref > 0 ? ref : 1.0;
}

int64_t Scene::memory_bytes() const { return stats.mesh_bytes + m_accel->memory_bytes(); }

std::optional<spectral::PiecewiseLinearSpectrum> Scene::dominant_illuminant() const {
    auto tab = [](const spectral::DenseSpectrum& d) {
        std::vector<float> l, v;
        for (int nm = 360; nm <= 830; ++nm) {
            l.push_back(float(nm));
            v.push_back(d(float(nm)));
        }
        return spectral::PiecewiseLinearSpectrum(l, v);
    };
    for (const auto& sun : suns)
        if (sun.irradiance.max_value() > 0) return tab(sun.irradiance);
    const Material* best = nullptr;
    for (const auto& m : materials)
        if (m.emissive && (!best || m.emission.max_value() > best->emission.max_value())) best = &m;
    if (best) return tab(best->emission);
    if (const DenseSpectrum* l = local_lights.dominant()) return tab(*l);
    if (environment.present) return tab(environment.is_sky ? environment.sky.diffuse_horizontal() : environment.radiance);
    return std::nullopt;
}

}  // namespace vitrail::scene
