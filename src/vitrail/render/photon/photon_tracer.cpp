#include "vitrail/render/photon/photon_tracer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vitrail/core/rng.h"
#include "vitrail/render/integrators/continue_path.h"
#include "vitrail/render/path_state.h"
#include "vitrail/render/stats.h"

namespace vitrail::render::photon {
namespace {

using geometry::offset_ray_origin;

// Random dimensions of a photon path: emission, then 8 per scattering vertex.
enum EmitDim : uint32_t { kDimSource = 0, kDimPick, kDimPos1, kDimPos2, kDimDir1, kDimDir2, kDimSide, kDimCount };
constexpr uint32_t vertex_dim(uint32_t v) { return kDimCount + 8 * v; }
enum VertexDim : uint32_t { kDimLobe = 0, kDimBsdf1, kDimBsdf2, kDimRoulette };

constexpr uint64_t kPhotonSalt = 0x70686f746f6e0000ull;  // "photon"

uint64_t photon_stream(uint64_t seed, uint32_t pass, uint64_t index) {
    return KeyedRng::make_stream(seed ^ (kPhotonSalt + pass), index, 0x9e37u);
}

Vec3f cosine_hemisphere(float u1, float u2) {
    const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), safe_sqrt(1.0f - u1)};
}
Vec3f uniform_sphere(float u1, float u2) {
    const float z = 1.0f - 2.0f * u1;
    const float r = safe_sqrt(1.0f - z * z);
    const float phi = 2.0f * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}
Vec2f concentric_disk(float u1, float u2) {
    const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi)};
}

// ∫ s(λ) dλ over the render's wavelength range (64-point midpoint rule): for photon shares.
double integrate(const spectral::DenseSpectrum& s, const spectral::WavelengthRange& r) {
    double sum = 0;
    for (int i = 0; i < 64; ++i) sum += s(r.min_nm + (i + 0.5f) * r.width() / 64);
    return sum * r.width() / 64;
}

size_t count_triangles(const scene::Scene& scene) {
    size_t n = 0;
    for (const auto& m : scene.meshes) n += m.triangle_count();
    return n;
}

size_t pick_cdf(const std::vector<float>& cdf, float u) {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
    return std::min<size_t>(static_cast<size_t>(it - cdf.begin()), cdf.size() - 1);
}

}  // namespace

float group_lambda_u(uint64_t seed, uint32_t pass, int group) {
    const float xi = sample_1d(KeyedRng::make_stream(seed ^ kPhotonSalt, pass, 0x1a3bu), 0);
    const float u = std::min((static_cast<float>(group) + xi) / (4.0f * kWavelengthGroups), 0.25f - 1e-7f);
    // Which of the group's 4 wavelengths is the hero (the one that survives a dispersive
    // refraction) rotates over groups and passes: a hero always in the first quarter of the
    // range made everything seen or lit through dispersive glass blue. A camera sample's group
    // is (hash(pixel) + sample) mod G (map_kernels.h), so q = (g + pass / 4) mod 4 gives every
    // pixel all four quarters in any 4 consecutive samples or passes ((g + pass) mod 4 gave a
    // pixel only two: a fixed colour cast per pixel).
    const int quarter = static_cast<int>((static_cast<uint32_t>(group) + pass / 4u) % 4u);
    return std::min(u + 0.25f * static_cast<float>(quarter), 0x1.fffffep-1f);
}

double non_specular_area_m2(const scene::Scene& scene) {
    double area = 0;
    for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi)
        for (uint32_t t = 0; t < scene.meshes[mi].triangle_count(); ++t)
            if (!scene.materials[scene.meshes[mi].material[t]].is_specular()) area += scene.triangle_area(mi, t);
    return area;
}

PhotonEmitter::PhotonEmitter(const scene::Scene& scene, std::span<const uint32_t> traced_prims, bool outside_lines)
    : m_scene(scene), m_traced_prim(traced_prims) {
    if (!traced_prims.empty() && traced_prims.size() != count_triangles(scene))
        throw std::logic_error("PhotonEmitter: one traced primitive id per triangle of the scene");
    const auto& range = scene.settings.wavelengths;
    Bounds3f b = scene.bounds;
    if (b.empty()) b.extend(Vec3f{0, 0, 0});
    m_center = b.center();
    m_radius = std::max(0.5f * length(b.diagonal()), 1e-3f) * 1.01f;
    m_far = 4.0f * m_radius;

    // The openings: every triangle shadow rays pass through.
    for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const auto& m = scene.meshes[mi];
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            if (!scene.materials[m.material[t]].passes_shadow_rays()) continue;
            const Vec3f a = m.vertex(m.indices[3 * t]), bb = m.vertex(m.indices[3 * t + 1]),
                        c = m.vertex(m.indices[3 * t + 2]);
            const Vec3f n = cross(bb - a, c - a);
            const float len = length(n);
            if (!(len > 0)) continue;
            m_glass.push_back({mi, t, traced_prim(m.prim_offset + t), 0.5f * len, n / len});
        }
    }
    double acc = 0;
    for (const auto& g : m_glass) {
        acc += g.area;
        m_glass_area_cdf.push_back(static_cast<float>(acc));
    }
    m_glass_area = acc;
    for (float& c : m_glass_area_cdf) c = static_cast<float>(c / acc);

    for (int si = 0; si < static_cast<int>(scene.suns.size()); ++si) {
        const auto& sun = scene.suns[si];
        Source s;
        s.kind = Kind::Sun;
        s.index = si;
        if (!m_glass.empty()) {
            double w = 0;
            for (const auto& g : m_glass) {
                w += g.area * std::fabs(dot(g.normal, sun.to_sun));
                s.cdf.push_back(static_cast<float>(w));
            }
            for (float& c : s.cdf) c = static_cast<float>(c / w);
            s.weight_sum = w;
        } else {
            s.weight_sum = kPiD * m_radius * m_radius;
        }
        s.power = integrate(sun.irradiance, range) * s.weight_sum;
        if (!(s.power > 0)) continue;
        if (!m_glass.empty() && outside_lines) {
            // The lines whose first surface is not a pane (the roofs, the outer reveals and sills,
            // the walls outside): from the bounding disk, kept only when the first hit is not a
            // pane. The sunlit exterior reflects light into the windows (13 % of the built-in
            // nave's image); the pane-aimed photons never reach it. Its photon share: half the
            // panes' (docs/photon-mapping.md, "Photon tracing").
            Source o{Kind::Sun, si, kOutsideShare * s.power, kPiD * m_radius * m_radius, {}, true};
            m_sources.push_back(std::move(s));
            m_sources.push_back(std::move(o));
        } else {
            m_sources.push_back(std::move(s));
        }
    }
    if (!scene.area_lights.empty()) {
        double p = 0;
        for (const auto& t : scene.area_lights.triangles) {
            const auto& mat = scene.materials[scene.meshes[t.mesh].material[t.prim]];
            p += kPiD * t.area * integrate(mat.emission, range) * (mat.two_sided_emission ? 2 : 1);
        }
        if (p > 0) m_sources.push_back(Source{Kind::Area, 0, p, 0.0, {}});
    }
    for (int i = 0; i < static_cast<int>(scene.local_lights.points.size()); ++i) {
        const auto& pl = scene.local_lights.points[i];
        const double p = integrate(pl.intensity, range) * pl.power_per_intensity();
        if (p > 0) m_sources.push_back(Source{Kind::Point, i, p, 0.0, {}});
    }
    for (int i = 0; i < static_cast<int>(scene.local_lights.beams.size()); ++i) {
        const auto& bl = scene.local_lights.beams[i];
        const double p = integrate(bl.irradiance, range) * bl.cross_section;
        if (p > 0) m_sources.push_back(Source{Kind::Beam, i, p, 0.0, {}});
    }
    if (scene.environment.present && !scene.environment.camera_only) {  // a backdrop emits no photons
        const double geo = m_glass.empty() ? 4 * kPiD * kPiD * m_radius * m_radius : 2 * kPiD * m_glass_area;
        // Mean radiance over directions (a sky varies): 256 fixed directions, 8 wavelengths.
        // Only the photon shares depend on it, so a rough value is enough.
        double mean = 0;
        for (int i = 0; i < 256; ++i) {
            const Vec3f d = uniform_sphere((i + 0.5f) / 256, to_unit_float(mix64(i)));
            const auto w = SampledWavelengths::sample_uniform((i % 8 + 0.5f) / 32, range);
            mean += scene.environment.eval(d, w).average() / 256;
        }
        const double p = mean * range.width() * geo;
        if (p > 0) m_sources.push_back(Source{Kind::Environment, 0, p, 0.0, {}});
        // As for the sun: the sky's lines whose first surface is not a pane.
        if (p > 0 && !m_glass.empty() && outside_lines) m_sources.push_back(Source{Kind::Environment, 0, kOutsideShare * p, 0.0, {}, true});
    }
}

std::vector<uint64_t> PhotonEmitter::shares(uint64_t total) const {
    // Largest-remainder apportionment, at least one photon per source when possible.
    const size_t n = m_sources.size();
    std::vector<uint64_t> begin(n + 1, 0);
    if (n == 0) return begin;
    double sum = 0;
    for (const auto& s : m_sources) sum += s.power;
    std::vector<uint64_t> count(n);
    std::vector<std::pair<double, size_t>> rem(n);
    uint64_t used = 0;
    for (size_t i = 0; i < n; ++i) {
        const double exact = total * (m_sources[i].power / sum);
        count[i] = static_cast<uint64_t>(exact);
        if (count[i] == 0 && total >= n) count[i] = 1;
        used += count[i];
        rem[i] = {exact - std::floor(exact), i};
    }
    std::sort(rem.begin(), rem.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    for (size_t k = 0; used < total; k = (k + 1) % n, ++used) ++count[rem[k].second];
    while (used > total) {  // only when forcing ones overshot: take from the largest
        const size_t big = static_cast<size_t>(std::max_element(count.begin(), count.end()) - count.begin());
        --count[big];
        --used;
    }
    for (size_t i = 0; i < n; ++i) begin[i + 1] = begin[i] + count[i];
    return begin;
}

uint64_t PhotonEmitter::group_count(uint64_t begin, uint64_t end, int group) {
    // #{i in [begin, end): i mod G == group}
    auto upto = [&](uint64_t x) {
        return x / kWavelengthGroups + (static_cast<uint64_t>(group) < x % kWavelengthGroups ? 1 : 0);
    };
    return upto(end) - upto(begin);
}

EmittedPhoton PhotonEmitter::emit(uint32_t pass, uint64_t index, const std::vector<uint64_t>& begin) const {
    EmittedPhoton e;
    if (m_sources.empty() || begin.size() != m_sources.size() + 1 || index >= begin.back()) return e;
    const size_t si = static_cast<size_t>(std::upper_bound(begin.begin(), begin.end(), index) - begin.begin()) - 1;
    const Source& src = m_sources[si];
    e.group = static_cast<int>(index % kWavelengthGroups);
    const uint64_t n = group_count(begin[si], begin[si + 1], e.group);
    if (n == 0) return e;
    const auto& settings = m_scene.settings;
    const uint64_t stream = photon_stream(settings.seed, pass, index);
    auto u = [&](uint32_t d) { return sample_1d(stream, d); };
    e.wavelengths =
        SampledWavelengths::sample(group_lambda_u(settings.seed, pass, e.group), settings.wavelengths);
    const float inv_n = 1.0f / static_cast<float>(n);

    switch (src.kind) {
        case Kind::Sun: {
            const auto& sun = m_scene.suns[src.index];
            const Vec3f d = sun.sample_direction(u(kDimDir1), u(kDimDir2));  // toward the sun
            float factor;
            Vec3f through;
            if (!m_glass.empty() && !src.outside) {
                const auto& g = m_glass[pick_cdf(src.cdf, u(kDimPick))];
                Vec3f nrm;
                through = m_scene.sample_triangle(g.mesh, g.prim, u(kDimPos1), u(kDimPos2), &nrm);
                const float cos_c = std::fabs(dot(g.normal, sun.to_sun));
                if (!(cos_c > 0)) return e;
                factor = static_cast<float>(src.weight_sum) * std::fabs(dot(g.normal, d)) / cos_c;
                e.required_prim = g.global_prim;
            } else {
                const Vec2f q = concentric_disk(u(kDimPos1), u(kDimPos2));
                through = m_center + sun.frame.s * (q.x * m_radius) + sun.frame.t * (q.y * m_radius);
                factor = static_cast<float>(src.weight_sum) * std::max(0.0f, dot(d, sun.to_sun));
                if (src.outside) e.required_prim = kNotThroughGlass;
            }
            e.ray = {through + d * m_far, -d, 0.0f, kInfinity};
            e.power = sun.irradiance.sample(e.wavelengths) * (factor * inv_n);
            break;
        }
        case Kind::Area: {
            const auto& al = m_scene.area_lights;
            const size_t li = al.pick(u(kDimPick));
            const auto& tri = al.triangles[li];
            const auto& mat = m_scene.materials[m_scene.meshes[tri.mesh].material[tri.prim]];
            Vec3f nl;
            const Vec3f q = m_scene.sample_triangle(tri.mesh, tri.prim, u(kDimPos1), u(kDimPos2), &nl);
            float sides = 1.0f;
            if (mat.two_sided_emission) {
                sides = 2.0f;
                if (u(kDimSide) < 0.5f) nl = -nl;
            }
            const Vec3f dl = cosine_hemisphere(u(kDimDir1), u(kDimDir2));
            const Vec3f d = Frame(nl).to_world(dl);
            const float pick = al.pick_pdf[li];
            if (!(pick > 0)) return e;
            e.ray = {offset_ray_origin(q, nl), d, 0.0f, kInfinity};
            e.power = mat.emission.sample(e.wavelengths) * (kPi * tri.area * sides / pick * inv_n);
            e.source_prim = traced_prim(m_scene.meshes[tri.mesh].prim_offset + tri.prim);
            break;
        }
        case Kind::Environment: {
            Vec3f d, through;
            float factor;
            if (!m_glass.empty() && !src.outside) {
                const auto& g = m_glass[pick_cdf(m_glass_area_cdf, u(kDimPick))];
                Vec3f nrm;
                through = m_scene.sample_triangle(g.mesh, g.prim, u(kDimPos1), u(kDimPos2), &nrm);
                const Vec3f side = u(kDimSide) < 0.5f ? g.normal : -g.normal;
                d = Frame(side).to_world(cosine_hemisphere(u(kDimDir1), u(kDimDir2)));
                factor = static_cast<float>(2.0 * kPiD * m_glass_area);
                e.required_prim = g.global_prim;
            } else {
                d = uniform_sphere(u(kDimDir1), u(kDimDir2));
                const Frame f(d);
                const Vec2f q = concentric_disk(u(kDimPos1), u(kDimPos2));
                through = m_center + f.s * (q.x * m_radius) + f.t * (q.y * m_radius);
                factor = static_cast<float>(4.0 * kPiD * kPiD * m_radius * m_radius);
                if (src.outside) e.required_prim = kNotThroughGlass;
            }
            e.ray = {through + d * m_far, -d, 0.0f, kInfinity};
            e.power = m_scene.environment.eval(d, e.wavelengths) * (factor * inv_n);
            break;
        }
        case Kind::Point: {
            const auto& pl = m_scene.local_lights.points[src.index];
            Vec3f d;
            if (pl.spot) {  // uniform in the cone about the axis
                const float cos_t = 1.0f - u(kDimDir1) * (1.0f - pl.cos_outer);
                const float sin_t = safe_sqrt(1.0f - cos_t * cos_t), phi = 2.0f * kPi * u(kDimDir2);
                d = Frame(pl.axis).to_world({sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t});
            } else {
                d = uniform_sphere(u(kDimDir1), u(kDimDir2));
            }
            e.ray = {pl.position, d, 0.0f, kInfinity};
            e.power = pl.intensity.sample(e.wavelengths) * (pl.emit_solid_angle() * pl.falloff(d) * inv_n);
            break;
        }
        case Kind::Beam: {
            const auto& bl = m_scene.local_lights.beams[src.index];
            e.ray = {bl.corner + bl.u * u(kDimPos1) + bl.v * u(kDimPos2), bl.direction, 0.0f, kInfinity};
            e.power = bl.irradiance.sample(e.wavelengths) * (bl.cross_section * inv_n);
            break;
        }
    }
    e.valid = !e.power.is_black() && e.power.is_finite();
    return e;
}

PhotonKernels::PhotonKernels(const scene::Scene& scene, const PhotonEmitter& emitter, const PhotonTraceOptions& options)
    : m_scene(scene), m_emitter(emitter), m_opt(options), m_begin(emitter.shares(options.photons)) {
    m_opt.max_depth = std::max(1, m_opt.max_depth);
}

bool PhotonKernels::photon_path(uint64_t index, PathState& ps) const {
    const EmittedPhoton e = m_emitter.emit(m_opt.pass, index, m_begin);
    if (!e.valid) return false;
    ps = PathState{};
    ps.org = e.ray.org;
    ps.dir = e.ray.dir;
    ps.t_lo = e.ray.t_lo;
    ps.t_hi = e.ray.t_hi;
    ps.set_throughput(e.power);
    ps.set_photon_index(index);
    ps.set_required_first_prim(e.required_prim);
    ps.prev_prim = e.source_prim;
    ps.lambda_u = group_lambda_u(m_scene.settings.seed, m_opt.pass, e.group);
    ps.medium = kNoMedium;
    ps.kind = static_cast<uint8_t>(RayKind::Photon);
    ps.pass = m_opt.pass;
    return true;
}

void PhotonKernels::step(const PathState& ps, const scene::SurfacePoint* sp, float t_hit, std::vector<PathState>& next,
                         PhotonStore& store, PhotonCounters& c) const {
    ++c.rays;
    if (!sp) {
        ++c.escaped;
        return;
    }
    if (sp->global_prim == ps.prev_prim) {
        // Never re-hit the triangle just left (a flat triangle cannot be hit again).
        PathState again = ps;
        again.t_lo = t_past(t_hit);
        next.push_back(again);
        return;
    }
    const auto& settings = m_scene.settings;
    const uint32_t depth = ps.depth;
    const uint64_t index = ps.photon_index();
    SampledWavelengths w = ps.wavelengths(settings.wavelengths);
    SampledSpectrum beta = ps.throughput();
    if (ps.medium != kNoMedium) {
        // Beer-Lambert inside the dielectric (the origin never moves: t_hit is the length).
        beta *= m_scene.materials[ps.medium].medium_transmittance(t_hit, w);
        if (beta.is_black()) return;
    }
    const uint32_t required = depth == 0 ? ps.required_first_prim() : geometry::kInvalidId;
    if (required != geometry::kInvalidId &&
        (required == kNotThroughGlass ? m_scene.materials[sp->material].passes_shadow_rays()
                                      : sp->global_prim != required)) {
        ++c.rejected;
        return;
    }
    // The pane a photon was aimed through is crossed as the shadow rays of next-event
    // estimation cross it, free: it is not a scattering vertex, so a photon path holds as many
    // scattering vertices as a camera path (max_depth) and sppm's light paths are as long as
    // the path tracer's (docs/photon-mapping.md, "Agreement"). vertex: this hit's number among
    // the photon's scattering vertices (1 = the first; 0 = the entry pane itself).
    const bool entry = (ps.flags & kFlagPhotonEntry) || (required != geometry::kInvalidId && required != kNotThroughGlass);
    const int vertex = static_cast<int>(depth) + (entry ? 0 : 1);
    const scene::Material& mat = m_scene.materials[sp->material];
    const Vec3f wo_world = -ps.dir;
    const bool diffuse = ps.flags & kFlagDiffuse, specular = ps.flags & kFlagSpecular;
    if (!mat.is_specular()) {
        const uint8_t flags = diffuse ? kPhotonIndirect : (specular ? kPhotonCaustic : kPhotonDirect);
        const int global_depth = m_opt.global_max_depth > 0 ? m_opt.global_max_depth : m_opt.max_depth;
        const bool to_global = (flags & m_opt.global_flags) != 0 && vertex <= global_depth;
        const bool to_caustic = m_opt.caustic_map && flags == kPhotonCaustic;
        if (to_global || to_caustic) {
            Photon ph{};
            ph.p[0] = sp->p.x;
            ph.p[1] = sp->p.y;
            ph.p[2] = sp->p.z;
            for (int j = 0; j < 4; ++j) ph.power[j] = beta[j];
            ph.key = photon_key(m_opt.pass, index, depth);
            ph.wi_oct = encode_direction(wo_world);
            ph.n_oct = encode_normal(dot(sp->ng, wo_world) >= 0 ? sp->ng : -sp->ng);
            ph.group = static_cast<uint8_t>(index % kWavelengthGroups);
            ph.flags = flags | (w.secondary_terminated() ? kPhotonHeroOnly : 0);
            ph.vertex = static_cast<uint8_t>(std::min(vertex, 255));
            if (to_global) store.global.push_back(ph);
            if (to_caustic) store.caustic.push_back(ph);
        }
    }
    if (vertex >= m_opt.max_depth) return;
    const uint64_t stream = photon_stream(settings.seed, m_opt.pass, index);
    const uint32_t base = vertex_dim(depth);
    auto u = [&](uint32_t d) { return sample_1d(stream, base + d); };
    const ShadingFrame v(*sp, ps.dir);
    const optics::BsdfSample bs = mat.sample(v.wo, u(kDimLobe), {u(kDimBsdf1), u(kDimBsdf2)}, w, sp->uv, v.front,
                                             optics::TransportMode::kImportance);
    Continuation cont;
    if (!continue_path(v, bs, beta, cont)) return;
    SampledSpectrum& nbeta = cont.beta;
    PathState n = ps;
    if (entry) n.flags |= kFlagPhotonEntry;
    if ((bs.flags & optics::kBsdfDispersive) && !w.secondary_terminated()) {
        // Only the hero wavelength follows a dispersive refraction (Wilkie et al. 2014).
        for (int j = 1; j < 4; ++j) nbeta[j] = 0.0f;
        nbeta[0] *= 4.0f;
        n.flags |= kFlagSecondaryDropped;
    }
    const bool pass_through = passes_straight_through(mat, bs);
    if (!pass_through) n.flags |= bs.is_specular() ? kFlagSpecular : kFlagDiffuse;
    n.medium = medium_after(mat, v, cont, sp->material, ps.medium);
    // Keep the photon's power about constant: survive with the throughput ratio.
    if (vertex >= settings.rr_start_depth &&
        !survives_roulette(nbeta, std::min(1.0f, nbeta.max_value() / std::max(beta.max_value(), 1e-30f)),
                           u(kDimRoulette)))
        return;
    if (!nbeta.is_finite() || nbeta.is_black()) return;
    start_segment(n, *sp, v, cont, depth + 1);
    n.set_required_first_prim(geometry::kInvalidId);
    next.push_back(n);
}

PhotonTraceResult trace_photons(const scene::Scene& scene, const PhotonEmitter& emitter,
                                const PhotonTraceOptions& opt) {
    return trace_photons(scene, PhotonKernels(scene, emitter, opt));
}

PhotonTraceResult trace_photons(const scene::Scene& scene, const PhotonKernels& kernels) {
    const PhotonTraceOptions& opt = kernels.options();
    struct Local {
        PhotonStore store;
        PhotonCounters c;
        std::vector<PathState> cur, next;
        std::vector<geometry::Ray> rays;
        std::vector<geometry::Hit> hits;
    };
    tbb::enumerable_thread_specific<Local> locals;
    const double t0 = now_s();
    const auto& accel = scene.accel();
    tbb::parallel_for(tbb::blocked_range<uint64_t>(0, opt.photons, 1024), [&](const tbb::blocked_range<uint64_t>& r) {
        Local& L = locals.local();
        L.cur.clear();
        PathState ps;
        for (uint64_t i = r.begin(); i != r.end(); ++i)
            if (kernels.photon_path(i, ps)) L.cur.push_back(ps);
        while (!L.cur.empty()) {
            const size_t n = L.cur.size();
            L.rays.resize(n);
            L.hits.resize(n);
            for (size_t k = 0; k < n; ++k) L.rays[k] = L.cur[k].ray();
            accel.intersect(L.rays, L.hits);
            L.next.clear();
            for (size_t k = 0; k < n; ++k) {
                if (!L.hits[k].valid()) {
                    kernels.step(L.cur[k], nullptr, 0.0f, L.next, L.store, L.c);
                    continue;
                }
                const scene::SurfacePoint sp = scene.surface(L.rays[k], L.hits[k]);
                kernels.step(L.cur[k], &sp, L.hits[k].t, L.next, L.store, L.c);
            }
            std::swap(L.cur, L.next);
        }
    });
    PhotonTraceResult res;
    res.shot = opt.photons;
    size_t ng = 0, nc = 0;
    for (auto& L : locals) {
        ng += L.store.global.size();
        nc += L.store.caustic.size();
    }
    res.global.reserve(ng);
    res.caustic.reserve(nc);
    for (auto& L : locals) {
        res.global.insert(res.global.end(), L.store.global.begin(), L.store.global.end());
        res.caustic.insert(res.caustic.end(), L.store.caustic.begin(), L.store.caustic.end());
        res.rejected += L.c.rejected;
        res.escaped += L.c.escaped;
        res.rays += L.c.rays;
    }
    res.trace_s = now_s() - t0;
    return res;
}

}  // namespace vitrail::render::photon
