#include "vitrail/scene/nave.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"
#include "vitrail/io/obj_writer.h"

namespace vitrail::scene {
namespace {

using geometry::TriangleMesh;
constexpr Vec3f kUp{0, 0, 1};

// ---------------------------------------------------------------------------------------
// Mesh building: vertices are shared only inside one patch (a grid or a flat face), so
// accumulated area-weighted normals are smooth inside a patch and creases stay sharp.
class MeshBuilder {
public:
    explicit MeshBuilder(TriangleMesh& mesh) : m_mesh(mesh) {}

    uint32_t material(const std::string& name) {
        for (size_t i = 0; i < m_mesh.material_names.size(); ++i)
            if (m_mesh.material_names[i] == name) return static_cast<uint32_t>(i);
        m_mesh.material_names.push_back(name);
        return static_cast<uint32_t>(m_mesh.material_names.size() - 1);
    }
    uint32_t vertex(Vec3f p) {
        m_mesh.positions.push_back(p);
        m_mesh.normals.push_back({0, 0, 0});
        return static_cast<uint32_t>(m_mesh.positions.size() - 1);
    }
    // Adds triangle (a, b, c), wound so that its normal faces `facing`; skips slivers.
    void triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t mat, Vec3f facing) {
        const Vec3f& pa = m_mesh.positions[a];
        Vec3f n = cross(m_mesh.positions[b] - pa, m_mesh.positions[c] - pa);
        // area > 1e-8 m^2: anything smaller is a numerical sliver, not geometry.
        if (!(dot(n, n) > 4e-16f)) return;
        if (dot(n, facing) < 0) {
            std::swap(b, c);
            n = -n;
        }
        m_mesh.indices.insert(m_mesh.indices.end(), {a, b, c});
        m_mesh.material.push_back(mat);
        m_mesh.normals[a] += n;
        m_mesh.normals[b] += n;
        m_mesh.normals[c] += n;
    }
    void triangle(Vec3f a, Vec3f b, Vec3f c, uint32_t mat, Vec3f facing) {
        triangle(vertex(a), vertex(b), vertex(c), mat, facing);
    }
    // A planar (or nearly planar) quad a-b-c-d in order around its boundary.
    void quad(Vec3f a, Vec3f b, Vec3f c, Vec3f d, uint32_t mat, Vec3f facing) {
        const uint32_t ia = vertex(a), ib = vertex(b), ic = vertex(c), id = vertex(d);
        triangle(ia, ib, ic, mat, facing);
        triangle(ia, ic, id, mat, facing);
    }
    // A (rows+1) x (cols+1) vertex grid pos(i, j); facing(p) gives the visible side.
    template <typename Pos, typename Facing>
    void grid(int rows, int cols, Pos&& pos, uint32_t mat, Facing&& facing) {
        const uint32_t base = static_cast<uint32_t>(m_mesh.positions.size());
        for (int i = 0; i <= rows; ++i)
            for (int j = 0; j <= cols; ++j) vertex(pos(i, j));
        auto id = [&](int i, int j) { return base + static_cast<uint32_t>(i * (cols + 1) + j); };
        for (int i = 0; i < rows; ++i)
            for (int j = 0; j < cols; ++j) {
                const Vec3f f = facing((m_mesh.positions[id(i, j)] + m_mesh.positions[id(i + 1, j + 1)]) * 0.5f);
                triangle(id(i, j), id(i + 1, j), id(i + 1, j + 1), mat, f);
                triangle(id(i, j), id(i + 1, j + 1), id(i, j + 1), mat, f);
            }
    }
    void box(Vec3f lo, Vec3f hi, uint32_t mat) {
        auto p = [&](int i, int j, int k) { return Vec3f{i ? hi.x : lo.x, j ? hi.y : lo.y, k ? hi.z : lo.z}; };
        quad(p(0, 0, 0), p(0, 1, 0), p(0, 1, 1), p(0, 0, 1), mat, {-1, 0, 0});
        quad(p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1), mat, {1, 0, 0});
        quad(p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1), mat, {0, -1, 0});
        quad(p(0, 1, 0), p(1, 1, 0), p(1, 1, 1), p(0, 1, 1), mat, {0, 1, 0});
        quad(p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), mat, {0, 0, -1});
        quad(p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1), mat, {0, 0, 1});
    }
    // Side of a vertical frustum (cylinder when r0 == r1) over angles [a0, a1].
    void frustum(Vec3f base, float r0, float r1, float height, float a0, float a1, int around, int rows, uint32_t mat) {
        grid(
            rows, around,
            [&](int i, int j) {
                const float t = static_cast<float>(i) / rows;
                const float a = a0 + (a1 - a0) * static_cast<float>(j) / around;
                const float r = lerp(t, r0, r1);
                return Vec3f{base.x + r * std::cos(a), base.y + r * std::sin(a), base.z + t * height};
            },
            mat,
            [&](Vec3f p) {
                return Vec3f{p.x - base.x, p.y - base.y, 0.0f};
            });
    }
    void finish() {
        for (auto& n : m_mesh.normals) {
            const float l = length(n);
            n = l > 0 && std::isfinite(l) ? n / l : Vec3f{0, 0, 1};
        }
    }

private:
    TriangleMesh& m_mesh;
};

// ---------------------------------------------------------------------------------------
// Arches. arch_rise(x, a, h): height above the springing line, at distance x from the centre
// line, of an arch of half-span a and rise h. h >= a gives a pointed (two-centred) arch with
// radius r = (a^2 + h^2) / (2a) centred on the springing line; h < a a segmental arch.
float arch_rise(float x, float a, float h) {
    x = std::fabs(x);
    if (x >= a) return 0.0f;
    if (h >= a) {
        const float r = (a * a + h * h) / (2 * a);
        const float d = x + r - a;
        return std::min(h, safe_sqrt(r * r - d * d));
    }
    const float r = (a * a + h * h) / (2 * h);
    return std::max(0.0f, safe_sqrt(r * r - x * x) - (r - h));
}

// Points of an arch from the right springing (u_c + a, v_s) over the apex to the left one.
std::vector<Vec2f> arch_points(float u_c, float a, float v_s, float h, int n_half) {
    std::vector<Vec2f> right;
    for (int k = 0; k <= n_half; ++k) {
        const float x = a * (1.0f - static_cast<float>(k) / n_half);
        right.push_back({u_c + x, v_s + arch_rise(x, a, h)});
    }
    // Resample by arc angle for a pointed arch: even steps in x crowd the springing.
    if (h >= a) {
        const float r = (a * a + h * h) / (2 * a);
        const float phi_max = std::atan2(h, r - a);
        const float cx = u_c + a - r;
        for (int k = 0; k <= n_half; ++k) {
            const float phi = phi_max * static_cast<float>(k) / n_half;
            right[k] = {cx + r * std::cos(phi), v_s + r * std::sin(phi)};
        }
        right[n_half] = {u_c, v_s + h};
    }
    std::vector<Vec2f> pts = right;
    for (int k = n_half - 1; k >= 0; --k) pts.push_back({2 * u_c - right[k].x, right[k].y});
    return pts;
}

// A lancet (or an arcade opening when sill == 0): vertical jambs at u_c +- half_w from sill
// to spring, a pointed head of the given rise. CCW in (u, v).
struct Lancet {
    float u_c = 0, half_w = 1, sill = 0, spring = 1, rise = 1;
    float apex() const { return spring + rise; }
};

std::vector<Vec2f> lancet_contour(const Lancet& l, int n_half) {
    std::vector<Vec2f> c{{l.u_c - l.half_w, l.sill}, {l.u_c + l.half_w, l.sill}};
    const auto head = arch_points(l.u_c, l.half_w, l.spring, l.rise, n_half);
    c.insert(c.end(), head.begin(), head.end());
    return c;
}

// ---------------------------------------------------------------------------------------
// Walls. A wall frame: face A (toward the interior) passes through `origin` with unit normal
// `normal`; u runs along `u_axis`, v is height; depth d goes from face A (0) to face B (t).
struct WallFrame {
    Vec3f origin;
    Vec3f u_axis;
    Vec3f normal;
    float thickness = 1;
    Vec3f at(float u, float v, float d) const { return origin + u_axis * u + kUp * v - normal * d; }
    Vec3f at(Vec2f p, float d) const { return at(p.x, p.y, d); }
};

struct Rect {
    float u0, v0, u1, v1;
};

struct Opening {
    std::vector<Vec2f> contour;  // convex, true size (faces B and the glass)
    Vec2f center;
    float splay = 1.0f;        // scale of the contour about `center` on face A (splayed reveal)
    float glass_depth = -1;    // < 0: open (arcade)
    bool open_bottom = false;  // reaches the floor: no reveal along v = rect v0
    bool stained = false;
};

struct GlassMaterials {
    uint32_t clear, red, blue;
};

// Distance along the ray c + t d (d unit, c inside) to the boundary of a convex polygon.
float exit_distance(const std::vector<Vec2f>& poly, Vec2f c, Vec2f d) {
    float best = kInfinity;
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
        const Vec2f a = poly[i], b = poly[(i + 1) % n];
        // Outward normal of a CCW edge.
        const float mx = b.y - a.y, my = -(b.x - a.x);
        const float den = mx * d.x + my * d.y;
        if (den <= 1e-12f) continue;
        const float t = (mx * (a.x - c.x) + my * (a.y - c.y)) / den;
        if (t >= 0) best = std::min(best, t);
    }
    return best;
}

std::vector<Vec2f> rect_poly(const Rect& r) { return {{r.u0, r.v0}, {r.u1, r.v0}, {r.u1, r.v1}, {r.u0, r.v1}}; }

// Clips a convex polygon to lo <= v <= hi.
std::vector<Vec2f> clip_band(const std::vector<Vec2f>& poly, float lo, float hi) {
    auto clip = [](const std::vector<Vec2f>& in, float level, bool keep_above) {
        std::vector<Vec2f> out;
        const size_t n = in.size();
        for (size_t i = 0; i < n; ++i) {
            const Vec2f a = in[i], b = in[(i + 1) % n];
            const bool ina = keep_above ? a.y >= level : a.y <= level;
            const bool inb = keep_above ? b.y >= level : b.y <= level;
            if (ina) out.push_back(a);
            if (ina != inb) {
                const float t = (level - a.y) / (b.y - a.y);
                out.push_back({a.x + t * (b.x - a.x), level});
            }
        }
        return out;
    };
    return clip(clip(poly, lo, true), hi, false);
}

// One wall panel: face A over rect_a, face B over rect_b, an optional convex opening through
// both with its reveal (splayed from face A to the glass plane, straight to face B) and its
// glass. Faces are triangulated as a strip between the opening and the rectangle along rays
// from the opening's centre, which is exact for a convex opening in a rectangle.
void wall_panel(MeshBuilder& mb, const WallFrame& f, const Rect& ra, const Rect& rb, const Opening* op, uint32_t stone,
                const GlassMaterials& gm) {
    const Vec3f na = f.normal, nb = -f.normal;
    if (!op) {
        mb.quad(f.at(ra.u0, ra.v0, 0), f.at(ra.u1, ra.v0, 0), f.at(ra.u1, ra.v1, 0), f.at(ra.u0, ra.v1, 0), stone, na);
        mb.quad(f.at(rb.u0, rb.v0, f.thickness), f.at(rb.u1, rb.v0, f.thickness), f.at(rb.u1, rb.v1, f.thickness),
                f.at(rb.u0, rb.v1, f.thickness), stone, nb);
        return;
    }
    const Vec2f c = op->center;
    std::vector<float> angles;
    auto add_angle = [&](Vec2f p) { angles.push_back(std::atan2(p.y - c.y, p.x - c.x)); };
    for (const auto& p : op->contour) add_angle(p);
    for (const auto& p : rect_poly(ra)) add_angle(p);
    for (const auto& p : rect_poly(rb)) add_angle(p);
    std::sort(angles.begin(), angles.end());
    std::vector<float> uniq;
    for (float a : angles)
        if (uniq.empty() || a - uniq.back() > 1e-5f) uniq.push_back(a);
    if (uniq.size() > 1 && uniq.front() + 2 * kPi - uniq.back() <= 1e-5f) uniq.pop_back();

    const auto pa = rect_poly(ra), pb = rect_poly(rb);
    const size_t n = uniq.size();
    std::vector<Vec2f> hole(n), hole_a(n), rim_a(n), rim_b(n);
    for (size_t i = 0; i < n; ++i) {
        const Vec2f d{std::cos(uniq[i]), std::sin(uniq[i])};
        const float th = exit_distance(op->contour, c, d);
        const float ta = exit_distance(pa, c, d), tb = exit_distance(pb, c, d);
        if (!(th * op->splay <= ta + 1e-4f && th <= tb + 1e-4f))
            input_error("nave: a window or arch does not fit in its wall (parameters too extreme)");
        hole[i] = {c.x + d.x * th, c.y + d.y * th};
        hole_a[i] = {c.x + d.x * th * op->splay, c.y + d.y * th * op->splay};
        rim_a[i] = {c.x + d.x * ta, c.y + d.y * ta};
        rim_b[i] = {c.x + d.x * tb, c.y + d.y * tb};
    }
    // Faces A and B.
    auto face = [&](const std::vector<Vec2f>& inner, const std::vector<Vec2f>& outer, float depth, Vec3f nrm) {
        std::vector<uint32_t> vi(n), vo(n);
        for (size_t i = 0; i < n; ++i) {
            vi[i] = mb.vertex(f.at(inner[i], depth));
            vo[i] = mb.vertex(f.at(outer[i], depth));
        }
        auto close = [](Vec2f p, Vec2f q) { return std::fabs(p.x - q.x) + std::fabs(p.y - q.y) < 1e-4f; };
        for (size_t i = 0; i < n; ++i) {
            const size_t j = (i + 1) % n;
            // Where the opening meets the rectangle (an arcade on the floor) the strip is empty.
            if (!close(inner[i], outer[i]) && !close(outer[i], outer[j])) mb.triangle(vi[i], vo[i], vo[j], stone, nrm);
            if (!close(inner[j], outer[j]) && !close(inner[i], inner[j])) mb.triangle(vi[i], vo[j], vi[j], stone, nrm);
        }
    };
    face(hole_a, rim_a, 0.0f, na);
    face(hole, rim_b, f.thickness, nb);
    // Reveal (jambs, sill, head): flat quads facing the opening's axis.
    const float g = op->glass_depth >= 0 ? op->glass_depth : f.thickness;
    for (size_t i = 0; i < n; ++i) {
        const size_t j = (i + 1) % n;
        if (op->open_bottom && hole[i].y <= ra.v0 + 1e-4f && hole[j].y <= ra.v0 + 1e-4f) continue;
        const Vec2f mid{(hole[i].x + hole[j].x) * 0.5f, (hole[i].y + hole[j].y) * 0.5f};
        const Vec3f inward = f.at(c, 0) - f.at(mid, 0);
        mb.quad(f.at(hole_a[i], 0), f.at(hole_a[j], 0), f.at(hole[j], g), f.at(hole[i], g), stone, inward);
        if (g < f.thickness)
            mb.quad(f.at(hole[i], g), f.at(hole[j], g), f.at(hole[j], f.thickness), f.at(hole[i], f.thickness), stone,
                    inward);
    }
    if (op->glass_depth < 0) return;
    // Glass: one sheet, facing outward; stained windows in horizontal bands, blue with every third band red.
    float vlo = kInfinity, vhi = -kInfinity;
    for (const auto& p : hole) vlo = std::min(vlo, p.y), vhi = std::max(vhi, p.y);
    const int bands = op->stained ? std::max(1, static_cast<int>(std::round((vhi - vlo) / 0.7f))) : 1;
    for (int k = 0; k < bands; ++k) {
        const float lo = k == 0 ? vlo - 1 : vlo + (vhi - vlo) * k / bands;
        const float hi = k == bands - 1 ? vhi + 1 : vlo + (vhi - vlo) * (k + 1) / bands;
        std::vector<Vec2f> poly;
        for (const Vec2f& q : bands == 1 ? hole : clip_band(hole, lo, hi))
            if (poly.empty() || std::fabs(q.x - poly.back().x) + std::fabs(q.y - poly.back().y) > 1e-4f)
                poly.push_back(q);
        while (poly.size() > 1 && std::fabs(poly[0].x - poly.back().x) + std::fabs(poly[0].y - poly.back().y) <= 1e-4f)
            poly.pop_back();
        if (poly.size() < 3) continue;
        const uint32_t mat = !op->stained ? gm.clear : (k % 3 == 1 ? gm.red : gm.blue);
        std::vector<uint32_t> v(poly.size());
        for (size_t i = 0; i < poly.size(); ++i) v[i] = mb.vertex(f.at(poly[i], g));
        if (bands == 1) {
            const uint32_t vc = mb.vertex(f.at(c, g));
            for (size_t i = 0; i < v.size(); ++i) mb.triangle(vc, v[i], v[(i + 1) % v.size()], mat, nb);
        } else {
            for (size_t i = 1; i + 1 < v.size(); ++i) mb.triangle(v[0], v[i], v[i + 1], mat, nb);
        }
    }
}

// The tallest equilateral-headed lancet of half-width <= max_half_w centred at u_c with its
// sill at `sill` whose splayed inner outline stays below ceiling(u) - margin.
template <typename Ceiling>
Lancet fit_lancet(float u_c, float max_half_w, float sill, float splay_of_w_per_m, float margin, Ceiling&& ceiling,
                  int n_half, float* splay_out) {
    for (float w = max_half_w; w > 0.15f; w *= 0.9f) {
        const float rise = w * std::sqrt(3.0f);
        const float splay = 1.0f + splay_of_w_per_m / w;
        for (float spring = ceiling(u_c) - margin - rise; spring > sill + 0.5f; spring -= 0.05f) {
            const Lancet l{u_c, w, sill, spring, rise};
            const auto cont = lancet_contour(l, n_half);
            const Vec2f c{u_c, 0.5f * (sill + l.apex())};
            bool ok = true;
            for (size_t i = 0; i < cont.size() && ok; ++i) {
                const Vec2f a = cont[i], b = cont[(i + 1) % cont.size()];
                for (int s = 0; s < 4 && ok; ++s) {
                    const float t = s / 4.0f;
                    const Vec2f p{a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t};
                    const Vec2f q{c.x + (p.x - c.x) * splay, c.y + (p.y - c.y) * splay};
                    ok = q.y <= ceiling(q.x) - margin && p.y <= ceiling(p.x) - margin;
                }
            }
            if (ok) {
                *splay_out = splay;
                return l;
            }
        }
    }
    input_error("nave: no room for a window under a vault (height_m, aisle_height_m or bay_length_m too small)");
}

// ---------------------------------------------------------------------------------------
// Quadripartite vaults. The bay [x0,x1] x [y0,y1] is cut by its diagonals into four cells.
// In each cell, w in [0,1] is the normalised distance from the crown toward the cell's edge
// and t in [-1,1] the position across. Along a diagonal the height is the diagonal rib D(w)
// (a pointed arch over the half-diagonal); across a cell it follows the profile of the
// cell's edge arch (transverse arch or formeret), scaled between D(w) and the ridge R(w).
struct VaultBay {
    float x0, x1, y0, y1, z_spring, z_crown, dip;
    float ax() const { return 0.5f * (x1 - x0); }
    float ay() const { return 0.5f * (y1 - y0); }
    float xc() const { return 0.5f * (x0 + x1); }
    float yc() const { return 0.5f * (y0 + y1); }
    float h() const { return z_crown - z_spring; }
    float diagonal(float w) const {
        return z_spring + arch_rise(w * std::hypot(ax(), ay()), std::hypot(ax(), ay()), h());
    }
    // end cell: toward x0/x1 (under a transverse arch); else a side cell (under a formeret).
    float cell_z(bool end_cell, float w, float t) const {
        const float d = diagonal(w);
        if (end_cell) return d + (z_crown - d) * arch_rise(t * ay(), ay(), h()) / h();
        const float hf = h() - dip;
        return d + (z_crown - dip * w - d) * arch_rise(t * ax(), ax(), hf) / hf;
    }
    float z_at(float x, float y) const {
        const float u = clamp((x - xc()) / ax(), -1.0f, 1.0f), v = clamp((y - yc()) / ay(), -1.0f, 1.0f);
        const float w = std::max(std::fabs(u), std::fabs(v));
        if (w <= 0) return z_crown;
        return std::fabs(u) >= std::fabs(v) ? cell_z(true, w, v / w) : cell_z(false, w, u / w);
    }
};

// A row of identical vault bays between x_edges (bays + 1 values).
struct VaultRow {
    std::vector<float> x_edges;
    float y0, y1, z_spring, z_crown, dip;
    VaultBay bay(size_t i) const { return {x_edges[i], x_edges[i + 1], y0, y1, z_spring, z_crown, dip}; }
    float z_at(float x, float y) const {
        const float l = x_edges[1] - x_edges[0];
        const int n = static_cast<int>(x_edges.size()) - 1;
        const int i = clamp(static_cast<int>(std::floor((x - x_edges[0]) / l)), 0, n - 1);
        return bay(i).z_at(x, y);
    }
};

void vault_bay(MeshBuilder& mb, const VaultBay& b, int seg, uint32_t mat) {
    const int nw = seg, nt = 2 * seg;
    const Vec3f below{b.xc(), b.yc(), b.z_spring - b.h()};
    for (int cell = 0; cell < 4; ++cell) {
        const bool end_cell = cell < 2;
        const float sign = (cell % 2 == 0) ? -1.0f : 1.0f;
        mb.grid(
            nw, nt,
            [&](int i, int j) {
                const float w = static_cast<float>(i) / nw;
                const float t = -1.0f + 2.0f * static_cast<float>(j) / nt;
                float x, y;
                if (end_cell) {
                    x = i == nw ? (sign < 0 ? b.x0 : b.x1) : b.xc() + sign * b.ax() * w;
                    y = b.yc() + b.ay() * w * t;
                    if (i == nw && j == 0) y = b.y0;
                    if (i == nw && j == nt) y = b.y1;
                } else {
                    y = i == nw ? (sign < 0 ? b.y0 : b.y1) : b.yc() + sign * b.ay() * w;
                    x = b.xc() + b.ax() * w * t;
                    if (i == nw && j == 0) x = b.x0;
                    if (i == nw && j == nt) x = b.x1;
                }
                return Vec3f{x, y, b.cell_z(end_cell, w, t)};
            },
            mat, [&](Vec3f p) { return below - p; });
    }
}

// The intrados of a rib of depth rd under the arch (a, h): the concentric arch, whose
// half-span and rise are returned.
Vec2f intrados(float a, float h, float rd) {
    if (h >= a) {
        const float r = (a * a + h * h) / (2 * a), off = r - a;
        return {a - rd, safe_sqrt((r - rd) * (r - rd) - off * off)};
    }
    const float r = (a * a + h * h) / (2 * h), below = r - h;
    return {safe_sqrt((r - rd) * (r - rd) - below * below), h - rd};
}

// A rib of width rw and depth rd under an arch of half-span a and rise h springing at z_s,
// whose plan is the line centre + dir * x, x in [-a, a]. Its sides rise to meet the vault
// surface vault_z(x, y); its soffit is the concentric arch (no fold at a pointed crown).
template <typename VaultZ>
void rib(MeshBuilder& mb, int samples, Vec2f centre, Vec2f dir, float a, float h, float z_s, VaultZ&& vault_z, float rw,
         float rd, uint32_t mat) {
    const Vec3f lat{-dir.y, dir.x, 0};
    const Vec2f in = intrados(a, h, rd);
    std::vector<Vec3f> tl(samples + 1), tr(samples + 1), bl(samples + 1), br(samples + 1);
    for (int k = 0; k <= samples; ++k) {
        const float s = -1.0f + 2.0f * k / samples;
        const float x = s * a, xi = s * in.x;
        const Vec3f c{centre.x + dir.x * x, centre.y + dir.y * x, z_s + arch_rise(x, a, h)};
        const Vec3f ci{centre.x + dir.x * xi, centre.y + dir.y * xi, z_s + arch_rise(xi, in.x, in.y)};
        const Vec3f l = lat * (0.5f * rw);
        const Vec3f pl = c + l, pr = c - l;
        tl[k] = {pl.x, pl.y, std::max(vault_z(pl.x, pl.y), c.z) + 0.03f};
        tr[k] = {pr.x, pr.y, std::max(vault_z(pr.x, pr.y), c.z) + 0.03f};
        bl[k] = ci + l;
        br[k] = ci - l;
    }
    const Vec3f below{centre.x, centre.y, z_s - h};
    auto strip = [&](const std::vector<Vec3f>& p, const std::vector<Vec3f>& q, auto facing) {
        mb.grid(
            samples, 1, [&](int i, int j) { return j == 0 ? p[i] : q[i]; }, mat, facing);
    };
    strip(tl, bl, [&](Vec3f) { return lat; });
    strip(tr, br, [&](Vec3f) { return -lat; });
    strip(bl, br, [&](Vec3f p) { return below - p; });
    const Vec3f d3{dir.x, dir.y, 0};
    mb.quad(tl[0], bl[0], br[0], tr[0], mat, -d3);
    mb.quad(tl[samples], bl[samples], br[samples], tr[samples], mat, d3);
}

// Plan and section of the building (y: half-widths from the axis, z: heights).
struct Layout {
    int bays, seg;
    float L;         // bay length
    float b;         // pier axes
    float b_v;       // nave face of the side walls
    float y_up;      // outer face of the side (upper) walls
    float y_out;     // inner face of the aisle walls
    float t_w, t_u;  // outer wall and upper wall thickness
    float r_pier;
    bool aisles;
    float z_as;      // arcade and aisle vault springing
    float z_ac;      // arcade crown
    float z_cl0;     // top of the arcade storey (the wall panels split there)
    float z_aw_top;  // aisle wall head (eaves of the lean-to roof)
    float z_lt_top;  // lean-to roof against the upper wall
    float z_vs;      // nave vault springing
    float z_wt;      // upper wall head (eaves of the nave roof)
    float H, H_a;    // nave and aisle vault crowns
    float roof_overhang = 0.4f, tan_lean_to, tan_gable;
    std::vector<float> x;  // pier axes along the nave, bays + 1 values from 0
};

}  // namespace

void validate(const NaveParams& p) {
    auto positive = [](const char* key, float v, float lo, float hi) {
        if (!(v >= lo && v <= hi)) input_error("nave: {} must be in [{}, {}], got {}", key, lo, hi, v);
    };
    if (p.bays < 1 || p.bays > 100000) input_error("nave: bays must be in [1, 100000], got {}", p.bays);
    if (p.segments < 2 || p.segments > 512) input_error("nave: segments must be in [2, 512], got {}", p.segments);
    positive("bay_length_m", p.bay_length_m, 2.0f, 30.0f);
    positive("span_m", p.span_m, 3.0f, 40.0f);
    positive("height_m", p.height_m, 6.0f, 100.0f);
    positive("pier_diameter_m", p.pier_diameter_m, 0.3f, 0.6f * p.bay_length_m);
    positive("wall_thickness_m", p.wall_thickness_m, 0.2f, 5.0f);
    positive("upper_wall_thickness_m", p.upper_wall_thickness_m, 0.2f, std::min(3.0f, p.pier_diameter_m));
    positive("sun_elevation_deg", p.sun_elevation_deg, 1.0f, 90.0f);
    positive("sun_azimuth_deg", p.sun_azimuth_deg, -360.0f, 360.0f);
    if (p.aisles) {
        positive("aisle_width_m", p.aisle_width_m, 2.0f, 30.0f);
        positive("aisle_height_m", p.aisle_height_m, 4.0f, 0.8f * p.height_m);
    }
}

GeneratedNave generate_nave(const NaveParams& p) {
    validate(p);
    GeneratedNave out;
    TriangleMesh& mesh = out.mesh;
    mesh.name = "nave";
    MeshBuilder mb(mesh);
    const uint32_t m_floor = mb.material(kStoneFloor), m_wall = mb.material(kStoneWall),
                   m_pier = mb.material(kStonePier), m_vault = mb.material(kStoneVault);
    const GlassMaterials gm{mb.material(kGlass), mb.material(kStainedGlassRed), mb.material(kStainedGlassBlue)};
    const int seg = p.segments;

    // --- Layout (derived heights are proportions of the Royaumont elevation; docs/nave.md).
    Layout g;
    g.bays = p.bays;
    g.seg = seg;
    g.L = p.bay_length_m;
    g.aisles = p.aisles;
    g.H = p.height_m;
    g.t_w = p.wall_thickness_m;
    g.t_u = p.aisles ? p.upper_wall_thickness_m : p.wall_thickness_m;
    g.b = 0.5f * p.span_m;
    g.b_v = g.b - 0.5f * g.t_u;   // nave face of the side walls
    g.y_up = g.b + 0.5f * g.t_u;  // outer face of the upper walls
    g.r_pier = 0.5f * p.pier_diameter_m;
    g.tan_lean_to = std::tan(degrees_to_radians(20.0f));
    g.tan_gable = std::tan(degrees_to_radians(55.0f));
    for (int i = 0; i <= p.bays; ++i) g.x.push_back(g.L * static_cast<float>(i));
    const float L_total = g.x.back();
    g.z_vs = 0.6f * g.H;
    g.z_wt = g.H + 0.8f;
    if (p.aisles) {
        g.H_a = p.aisle_height_m;
        g.y_out = g.b + p.aisle_width_m;
        g.z_as = 0.55f * g.H_a;
        g.z_ac = g.H_a - 0.9f;
        g.z_cl0 = g.z_ac + 0.5f;
        g.z_aw_top = g.H_a + 0.6f;
        g.z_lt_top = g.z_aw_top + (g.y_out + g.t_w - g.y_up) * g.tan_lean_to;
        if (g.z_lt_top + 1.5f > g.H - 0.03f * g.H)
            input_error("nave: height_m {} leaves no clerestory above the aisle roofs (aisle_height_m {})", g.H,
                        p.aisle_height_m);
        if (g.z_cl0 > g.z_vs) g.z_vs = g.z_cl0 + 0.2f;
    } else {
        g.H_a = 0;
        g.y_out = g.b_v;
        g.y_up = g.b_v + g.t_w;
        g.z_as = 0;
        g.z_lt_top = 0;
    }
    const float t_w = g.t_w;
    const int n_half = std::max(2, seg);
    const float nave_dip = 0.03f * g.H;

    VaultRow nave_vault{g.x, -g.b_v, g.b_v, g.z_vs, g.H, nave_dip};
    VaultRow aisle_s{g.x, -g.y_out, -g.y_up, g.z_as, g.H_a, 0.04f * g.H_a};
    VaultRow aisle_n{g.x, g.y_up, g.y_out, g.z_as, g.H_a, 0.04f * g.H_a};

    // --- Floor, one quad per bay (long thin triangles make poor acceleration structures).
    for (int i = 0; i < p.bays; ++i)
        mb.quad({g.x[i], -g.y_out, 0}, {g.x[i + 1], -g.y_out, 0}, {g.x[i + 1], g.y_out, 0}, {g.x[i], g.y_out, 0},
                m_floor, kUp);

    // --- Vaults and ribs.
    auto vault_row = [&](const VaultRow& row, float rw, float rd) {
        for (int i = 0; i < p.bays; ++i) {
            const VaultBay b = row.bay(i);
            vault_bay(mb, b, seg, m_vault);
            const Vec3f inside{b.xc(), b.yc(), b.z_spring - b.h()};
            const auto vz = [&](float x, float y) { return row.z_at(x, y); };
            const float half_diag = std::hypot(b.ax(), b.ay());
            for (float sy : {-1.0f, 1.0f})
                rib(mb, 2 * seg, {b.xc(), b.yc()}, {b.ax() / half_diag, sy * b.ay() / half_diag}, half_diag, b.h(),
                    b.z_spring, vz, rw, rd, m_vault);
        }
        for (int i = 0; i <= p.bays; ++i) {
            const VaultBay b = row.bay(std::min(i, p.bays - 1));
            rib(
                mb, 2 * seg, {g.x[i], b.yc()}, {0, 1}, b.ay(), b.h(), b.z_spring,
                [&](float x, float y) { return row.z_at(clamp(x, g.x.front(), g.x.back()), y); }, rw * 1.3f, rd,
                m_vault);
        }
    };
    vault_row(nave_vault, 0.3f, 0.35f);
    if (p.aisles) {
        vault_row(aisle_s, 0.25f, 0.28f);
        vault_row(aisle_n, 0.25f, 0.28f);
    }

    // --- Side walls of the nave (arcade + clerestory, or solid walls without aisles).
    const float splay_per_m = 0.45f;  // lateral splay of the jambs per metre of depth
    for (float side : {-1.0f, 1.0f}) {
        const Vec3f nrm{0, -side, 0};  // toward the nave axis
        WallFrame wf{{0, side * g.b_v, 0}, {1, 0, 0}, nrm, g.t_u};
        for (int i = 0; i < p.bays; ++i) {
            const float x0 = g.x[i], x1 = g.x[i + 1], xc = 0.5f * (x0 + x1);
            const Rect up_a{x0, p.aisles ? g.z_cl0 : 0.0f, x1, g.z_wt};
            Rect up_b = up_a;
            if (i == 0) up_b.u0 -= t_w;
            if (i == p.bays - 1) up_b.u1 += t_w;
            // Clerestory (or single-cell) window under the formeret.
            const VaultBay vb = nave_vault.bay(i);
            const float sill = p.aisles ? std::max(g.z_lt_top + 0.35f, g.z_vs + 0.3f) : 0.35f * g.H;
            const float depth = 0.62f * g.t_u;
            float splay = 1;
            const Lancet l = fit_lancet(
                xc, 0.2f * g.L, sill, splay_per_m * depth, 0.25f,
                [&](float u) { return vb.z_spring + arch_rise(u - xc, vb.ax(), vb.h() - vb.dip); }, n_half, &splay);
            Opening op{lancet_contour(l, n_half), {xc, 0.5f * (l.sill + l.apex())}, splay, depth, false, false};
            wall_panel(mb, wf, up_a, up_b, &op, m_wall, gm);
            out.window_quads.push_back(
                {wf.at(xc - l.half_w, l.sill, depth), Vec3f{2 * l.half_w, 0, 0}, Vec3f{0, 0, l.apex() - l.sill}, -nrm});
            if (p.aisles) {
                // Arcade: the jambs meet the cylinder where it crosses the wall faces.
                const float r_j = safe_sqrt(g.r_pier * g.r_pier - 0.25f * g.t_u * g.t_u);
                const float half = 0.5f * (x1 - x0) - r_j;
                const Lancet arch{xc, half, 0.0f, g.z_as, g.z_ac - g.z_as};
                Opening ar{lancet_contour(arch, n_half), {xc, 0.5f * g.z_as}, 1.0f, -1.0f, true, false};
                const Rect lo{x0, 0.0f, x1, g.z_cl0};
                wall_panel(mb, wf, lo, lo, &ar, m_wall, gm);
            }
        }
    }

    // --- Piers, responds and wall shafts.
    const int around = std::max(8, 2 * seg);
    const float shaft_r = 0.2f;
    for (float side : {-1.0f, 1.0f}) {
        for (int i = 0; i <= p.bays; ++i) {
            const float xi = g.x[i];
            if (p.aisles) {
                const float r = g.r_pier, y = side * g.b;
                const float plinth = 0.35f, cap_h = 0.35f, bell = 0.6f;
                mb.box({xi - r - 0.15f, y - r - 0.15f, 0}, {xi + r + 0.15f, y + r + 0.15f, plinth}, m_pier);
                mb.frustum({xi, y, plinth}, r + 0.08f, r, 0.25f, 0, 2 * kPi, around, 1, m_pier);
                mb.frustum({xi, y, plinth + 0.25f}, r, r, g.z_as - cap_h - bell - plinth - 0.25f, 0, 2 * kPi, around, 4,
                           m_pier);
                mb.frustum({xi, y, g.z_as - cap_h - bell}, r, r + 0.22f, bell, 0, 2 * kPi, around, 2, m_pier);
                mb.box({xi - r - 0.3f, y - r - 0.3f, g.z_as - cap_h}, {xi + r + 0.3f, y + r + 0.3f, g.z_as}, m_pier);
                // Responds on the aisle walls.
                const float ya = side * g.y_out;
                const float a0 = side < 0 ? 0.0f : kPi;
                mb.frustum({xi, ya, 0}, 0.3f, 0.3f, g.z_as - 0.3f, a0, a0 + kPi, seg, 3, m_pier);
                mb.box({xi - 0.45f, ya - 0.45f, g.z_as - 0.3f}, {xi + 0.45f, ya + 0.45f, g.z_as}, m_pier);
            }
            // Wall shaft on the nave face, from the pier capital (or the floor) to the vault springing.
            const float ys = side * g.b_v;
            const float a0 = side < 0 ? 0.0f : kPi;
            const float z0 = p.aisles ? g.z_as : 0.0f;
            mb.frustum({xi, ys, z0}, shaft_r, shaft_r, g.z_vs - 0.3f - z0, a0, a0 + kPi, seg, 4, m_pier);
            mb.box({xi - 0.35f, ys - 0.35f, g.z_vs - 0.3f}, {xi + 0.35f, ys + 0.35f, g.z_vs}, m_pier);
        }
    }

    // --- Aisle walls.
    if (p.aisles) {
        for (float side : {-1.0f, 1.0f}) {
            const Vec3f nrm{0, -side, 0};
            WallFrame wf{{0, side * g.y_out, 0}, {1, 0, 0}, nrm, t_w};
            for (int i = 0; i < p.bays; ++i) {
                const float x0 = g.x[i], x1 = g.x[i + 1], xc = 0.5f * (x0 + x1);
                const Rect ra{x0, 0, x1, g.z_aw_top};
                Rect rb = ra;
                if (i == 0) rb.u0 -= t_w;
                if (i == p.bays - 1) rb.u1 += t_w;
                const VaultBay vb = aisle_s.bay(i);
                const float depth = 0.62f * t_w;
                float splay = 1;
                const Lancet l = fit_lancet(
                    xc, 0.17f * g.L, 0.5f * g.z_as, splay_per_m * depth, 0.2f,
                    [&](float u) { return vb.z_spring + arch_rise(u - xc, vb.ax(), vb.h() - vb.dip); }, n_half, &splay);
                const bool stained = p.stained_glass && side < 0 && i % 2 == 1;
                Opening op{lancet_contour(l, n_half), {xc, 0.5f * (l.sill + l.apex())}, splay, depth, false, stained};
                wall_panel(mb, wf, ra, rb, &op, m_wall, gm);
                out.window_quads.push_back({wf.at(xc - l.half_w, l.sill, depth), Vec3f{2 * l.half_w, 0, 0},
                                            Vec3f{0, 0, l.apex() - l.sill}, -nrm});
            }
        }
    }

    // --- West wall and flat chevet: a triplet of lancets under the nave vault, one lancet
    //     under each aisle vault.
    for (int end = 0; end < 2; ++end) {
        const bool east = end == 1;
        const float xw = east ? L_total : 0.0f;
        const Vec3f nrm{east ? -1.0f : 1.0f, 0, 0};
        WallFrame wf{{xw, 0, 0}, {0, 1, 0}, nrm, t_w};
        const float depth = 0.62f * t_w;
        const float hv = g.H - g.z_vs;
        auto nave_ceiling = [&](float u) { return g.z_vs + arch_rise(u, g.b_v, hv); };
        const float nave_edge = p.aisles ? g.b : g.b_v;
        const float third = nave_edge / 3.0f;
        for (int k = -1; k <= 1; ++k) {
            const float u0 = k == -1 ? -nave_edge : (k == 0 ? -third : third);
            const float u1 = k == -1 ? -third : (k == 0 ? third : nave_edge);
            const float uc = k == 0 ? 0.0f : 0.5f * (u0 + u1) * 0.9f;
            Rect ra{u0, 0, u1, g.z_wt};
            Rect rb = ra;
            if (!p.aisles && k == -1) rb.u0 -= t_w;
            if (!p.aisles && k == 1) rb.u1 += t_w;
            const float sill = (east ? 0.3f : 0.42f) * g.z_vs + (k == 0 ? 0.0f : 0.08f * g.H);
            float splay = 1;
            const Lancet l = fit_lancet(uc, (k == 0 ? 0.55f : 0.45f) * third, sill, splay_per_m * depth, 0.3f,
                                        nave_ceiling, n_half, &splay);
            Opening op{lancet_contour(l, n_half), {uc, 0.5f * (l.sill + l.apex())}, splay, depth, false,
                       east && p.stained_glass};
            wall_panel(mb, wf, ra, rb, &op, m_wall, gm);
            const Vec3f eu = Vec3f{0, 1, 0} * (2 * l.half_w);
            out.window_quads.push_back({wf.at(uc - l.half_w, l.sill, depth), eu, Vec3f{0, 0, l.apex() - l.sill}, -nrm});
        }
        if (p.aisles) {
            for (float side : {-1.0f, 1.0f}) {
                const float in = side * g.b, wall = side * g.y_out, outer = side * (g.y_out + t_w);
                Rect ra{std::min(in, wall), 0, std::max(in, wall), g.z_aw_top};
                Rect rb{std::min(in, outer), 0, std::max(in, outer), g.z_aw_top};
                const float a_half = 0.5f * (g.y_out - g.y_up);
                const float uc = side * 0.5f * (g.y_up + g.y_out);
                float splay = 1;
                const Lancet l = fit_lancet(
                    uc, 0.3f * a_half, 0.5f * g.z_as, splay_per_m * depth, 0.2f,
                    [&](float u) { return g.z_as + arch_rise(u - uc, a_half, g.H_a - g.z_as); }, n_half, &splay);
                Opening op{lancet_contour(l, n_half), {uc, 0.5f * (l.sill + l.apex())}, splay, depth, false, false};
                wall_panel(mb, wf, ra, rb, &op, m_wall, gm);
                out.window_quads.push_back({wf.at(uc - l.half_w, l.sill, depth), Vec3f{0, 2 * l.half_w, 0},
                                            Vec3f{0, 0, l.apex() - l.sill}, -nrm});
                // Outer face above the aisle wall: strip at the end of the upper wall, and the
                // triangle under the lean-to roof.
                const float xo = east ? L_total + t_w : -t_w;
                const float yi = side * g.b, yu = side * g.y_up, yo = side * (g.y_out + t_w);
                mb.quad({xo, yi, g.z_aw_top}, {xo, yu, g.z_aw_top}, {xo, yu, g.z_wt}, {xo, yi, g.z_wt}, m_wall, -nrm);
                mb.triangle(Vec3f{xo, yu, g.z_aw_top}, Vec3f{xo, yo, g.z_aw_top}, Vec3f{xo, yu, g.z_lt_top}, m_wall,
                            -nrm);
            }
        }
        // Gable of the nave roof.
        const float xo = east ? L_total + t_w : -t_w;
        mb.triangle(Vec3f{xo, -g.y_up, g.z_wt}, Vec3f{xo, g.y_up, g.z_wt}, Vec3f{xo, 0, g.z_wt + g.y_up * g.tan_gable},
                    m_wall, -nrm);
    }

    // --- Roofs (one sheet per bay; the end bays overhang the gables).
    for (int i = 0; i < p.bays; ++i) {
        const float x0 = i == 0 ? -t_w - g.roof_overhang : g.x[i];
        const float x1 = i == p.bays - 1 ? L_total + t_w + g.roof_overhang : g.x[i + 1];
        const float ye = g.y_up + g.roof_overhang, ze = g.z_wt - g.roof_overhang * g.tan_gable;
        const float zr = g.z_wt + g.y_up * g.tan_gable;
        for (float side : {-1.0f, 1.0f})
            mb.quad({x0, side * ye, ze}, {x1, side * ye, ze}, {x1, 0, zr}, {x0, 0, zr}, m_wall, Vec3f{0, side, 1});
        if (p.aisles) {
            const float yo = g.y_out + t_w + g.roof_overhang;
            const float zo = g.z_aw_top - g.roof_overhang * g.tan_lean_to;
            for (float side : {-1.0f, 1.0f})
                mb.quad({x0, side * yo, zo}, {x1, side * yo, zo}, {x1, side * g.y_up, g.z_lt_top},
                        {x0, side * g.y_up, g.z_lt_top}, m_wall, Vec3f{0, side, 1});
        }
    }
    mb.finish();

    // --- Camera: eye height near the west wall on the axis, looking east and a little up.
    const float eye_x = std::min(2.5f, 0.3f * L_total);
    out.camera_eye = {eye_x, 0.0f, 1.6f};
    const float pitch = degrees_to_radians(12.0f);
    const float dist = std::max(1.0f, std::min(L_total - eye_x, 20.0f));
    out.camera_look_at = out.camera_eye + Vec3f{std::cos(pitch), 0, std::sin(pitch)} * dist;
    out.camera_fov_deg = 60.0f;
    const float az = degrees_to_radians(p.sun_azimuth_deg), el = degrees_to_radians(p.sun_elevation_deg);
    out.sun_direction = normalize(Vec3f{std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)});
    return out;
}

nlohmann::json nave_scene_json(const GeneratedNave& nave, const NaveParams& params, const std::string& mesh_file) {
    using nlohmann::json;
    // Floats as their shortest decimal form (1.6, not 1.600000023841858).
    auto num = [](float f) { return std::stod(fmt::format("{}", f)); };
    auto v3 = [&](Vec3f v) { return json::array({num(v.x), num(v.y), num(v.z)}); };
    // Oise limestone (pale warm grey): sRGB-ish reflectances chosen by eye, not measured.
    json materials = {
        {kStoneWall, {{"type", "diffuse"}, {"reflectance", {0.62, 0.58, 0.50}}}},
        {kStoneFloor, {{"type", "diffuse"}, {"reflectance", {0.45, 0.42, 0.38}}}},
        {kStonePier, {{"type", "diffuse"}, {"reflectance", {0.65, 0.61, 0.53}}}},
        {kStoneVault, {{"type", "diffuse"}, {"reflectance", {0.70, 0.67, 0.60}}}},
        // Clear glass as the Cistercian statutes asked (no colour, no figures): a pane of Rubin's
        // (1985) green soda-lime window glass, 3 mm, the nearest measured n + i k to medieval
        // iron-tinted glass in data/materials (docs/nave.md, "Glass").
        {kGlass, {{"type", "thin_glass"}, {"material", "glass/soda-lime-green"}, {"thickness_mm", 3}}},
        {kStainedGlassRed, {{"type", "thin_glass"}, {"transmittance", {0.7, 0.08, 0.05}}}},
        {kStainedGlassBlue, {{"type", "thin_glass"}, {"transmittance", {0.06, 0.12, 0.65}}}},
    };
    (void)params;  // the scene is fully described by `nave`; kept for future render settings
    return json{
        {"vitrail", 1},
        {"camera",
         {{"eye", v3(nave.camera_eye)},
          {"look_at", v3(nave.camera_look_at)},
          {"up", {0, 0, 1}},
          {"fov_deg", num(nave.camera_fov_deg)},
          {"width", 960},
          {"height", 540}}},
        // 40 spp: about 3 % relative RMSE of luminance over 8x8-pixel blocks at 960 x 540
        // (bench/quality.sh; README, "The first picture").
        {"render", {{"spp", 40}, {"integrator", "path"}, {"max_depth", 6}}},
        {"materials", materials},
        {"meshes", json::array({{{"file", mesh_file}}})},
        // The sun of Royaumont abbey (49.1686 N, 2.3487 E, 40 m) at a date and hour whose
        // position (azimuth ~236 deg, elevation ~38 deg) matches params.sun_azimuth_deg and
        // sun_elevation_deg, for which the windows and the camera were laid out; with its sky.
        {"sun", {{"latitude", 49.1686}, {"longitude", 2.3487}, {"altitude_m", 40}, {"time", params.sun_time}}},
    };
}

void write_nave(const std::string& dir, const NaveParams& params) {
    namespace fs = std::filesystem;
    const GeneratedNave nave = generate_nave(params);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) input_error("{}: cannot create directory: {}", dir, ec.message());
    const fs::path d(dir);
    io::write_obj((d / "nave.obj").string(), nave.mesh, "nave.mtl");
    const std::string text = nave_scene_json(nave, params, "nave.obj").dump(2) + "\n";
    write_atomically(d / "nave.json", [&](const fs::path& tmp) {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        f.close();
        if (!f) input_error("{}: cannot write", (d / "nave.json").string());
    });
}

}  // namespace vitrail::scene
