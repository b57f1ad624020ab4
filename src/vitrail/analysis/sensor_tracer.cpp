// Sensor rays: irradiance, illuminance and UV at points of a scene (analysis/sensor_tracer.h).
#include "vitrail/analysis/sensor_tracer.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "vitrail/optics/lambertian.h"
#include "vitrail/render/integrators/camera_vertex.h"
#include "vitrail/render/lights/light_sampler.h"
#include "vitrail/spectral/observer.h"

namespace vitrail::analysis {

using render::lights::LightSample;
using render::lights::LightSampler;
using render::lights::VertexRandom;
using spectral::SampledSpectrum;
using spectral::SampledWavelengths;
namespace ig = render::integrators;

namespace {
// Samples summed together before the blocks are added in order (determinism, see the header).
constexpr int kBlock = 64;
constexpr uint64_t kSensorSeedTag = 0x53454e534f52ull;  // "SENSOR": sensor streams differ from camera ones
constexpr int kMaxHops = 256;                           // panes a shadow ray may cross

// CIE 1931 ybar at lambda (linear between the 1 nm table entries; 0 outside 360-830 nm).
double ybar(float lambda) {
    using spectral::Observer;
    const float x = lambda - Observer::kFirstNm;
    if (!(x >= 0) || x > Observer::kCount - 1) return 0.0;
    const auto& t = Observer::cie1931().table();
    const int i = std::min(static_cast<int>(x), Observer::kCount - 2);
    const float f = x - i;
    return t[i][1] + f * (t[i + 1][1] - t[i][1]);
}
}  // namespace

spectral::WavelengthRange sensor_wavelengths(const spectral::WavelengthRange& r) {
    return {std::min(r.min_nm, kUvMinNm), std::max(r.max_nm, kUvMaxNm)};
}

SensorSettings sensor_settings(const scene::Scene& scene, int samples, int threads) {
    SensorSettings s;
    s.samples = samples;
    s.threads = threads;
    s.seed = scene.settings.seed;
    s.max_depth = scene.settings.max_depth;
    s.rr_start_depth = scene.settings.rr_start_depth;
    return s;
}

TransportBins::TransportBins(const spectral::WavelengthRange& r) : min_nm(r.min_nm) {
    count = std::max(1, static_cast<int>(std::ceil((r.max_nm - r.min_nm) / kWidthNm)));
}

int TransportBins::bin(float lambda) const {
    return std::clamp(static_cast<int>((lambda - min_nm) / kWidthNm), 0, count - 1);
}

// One path's state and what it adds to.
struct SensorTracer::Path {
    Vec3f p, n;
    uint64_t stream = 0;
    float lambda_u = 0;
    double scale = 1;  // 1 / samples
    // Reading mode:
    double ev = 0, euv = 0;
    // Transport mode (non-null):
    const SkyPatches* patches = nullptr;
    const TransportBins* bins = nullptr;
    SkyTransport* transport = nullptr;
    bool keep_vertices = false;  // this path's scattering vertices go to transport->sun_vertices
    double vertex_scale = 0;     // 1 / (paths kept)
    uint64_t rays = 0;

    void deposit(const SampledSpectrum& L, const SampledWavelengths& w) {
        if (!L.is_finite()) return;
        for (int j = 0; j < spectral::kSpectrumSamples; ++j) {
            if (!(w.pdf[j] > 0) || L[j] == 0.0f) continue;
            const double v = L[j] / (spectral::kSpectrumSamples * double(w.pdf[j])) * scale;
            ev += spectral::kMaxLuminousEfficacy * ybar(w.lambda[j]) * v;
            if (w.lambda[j] >= kUvMinNm && w.lambda[j] <= kUvMaxNm) euv += v;
        }
    }
    void deposit_sky(const SampledSpectrum& beta, const SampledWavelengths& w, Vec3f dir, bool scattered) {
        if (!(dir.z > 0) || !beta.is_finite()) return;
        const size_t base = static_cast<size_t>(patches->index(dir)) * bins->count;
        auto& out = scattered ? transport->scattered : transport->direct;
        for (int j = 0; j < spectral::kSpectrumSamples; ++j) {
            if (!(w.pdf[j] > 0)) continue;
            out[base + bins->bin(w.lambda[j])] +=
                static_cast<float>(beta[j] / (spectral::kSpectrumSamples * double(w.pdf[j])) * scale);
        }
    }
};

SensorTracer::SensorTracer(const scene::Scene& scene, const SensorSettings& settings)
    : m_scene(scene), m_settings(settings), m_range(sensor_wavelengths(scene.settings.wavelengths)) {}

namespace {
// A shadow ray toward a light sample, through pass-through sheets: the contribution times the
// panes' transmittance and the MIS weight (as render/kernels.cpp's shadow_step and
// shadow_arrive do for camera paths), or zero when blocked.
SampledSpectrum shadow(const scene::Scene& scene, const LightSampler& lights, Vec3f org, const LightSample& ls,
                       SampledSpectrum contrib, float bsdf_pdf, const SampledWavelengths& w, uint64_t& rays) {
    float light_pdf = ls.pdf, t_lo = 0.0f;
    for (int hop = 0; hop < kMaxHops; ++hop) {
        const geometry::Ray r{org, ls.wi, t_lo, ls.t_max};
        const geometry::Hit hit = scene.accel().intersect(r);
        ++rays;
        if (!hit.valid()) break;
        const scene::SurfacePoint sp = scene.surface(r, hit);
        const scene::Material& mat = scene.materials[sp.material];
        if (!mat.passes_shadow_rays()) return SampledSpectrum(0.0f);
        const float cos_t = std::fabs(dot(ls.wi, sp.ng));
        contrib *= mat.shadow_transmittance(cos_t, w, sp.uv);
        if (contrib.is_black()) return contrib;
        bsdf_pdf *= mat.pass_through_probability(cos_t, w, sp.uv);
        if (ls.sky() && cos_t > 0 && lights.has_portals()) light_pdf += lights.portal_pdf(hit.t, cos_t);
        t_lo = render::t_past(hit.t);
        if (t_lo >= ls.t_max) break;
    }
    if (ls.sky()) {
        if (!(light_pdf > 0)) return SampledSpectrum(0.0f);
        const float wgt = bsdf_pdf > 0 ? ig::power_heuristic(light_pdf, bsdf_pdf) : 1.0f;
        return contrib * (wgt / light_pdf);
    }
    const float wgt = (light_pdf > 0 && bsdf_pdf > 0) ? ig::power_heuristic(light_pdf, bsdf_pdf) : 1.0f;
    return contrib * wgt;
}
}  // namespace

void SensorTracer::trace(Path& path) const {
    const scene::Scene& scene = m_scene;
    const LightSampler lights(scene);
    const bool transport = path.transport != nullptr;
    SampledWavelengths w = SampledWavelengths::sample_uniform(path.lambda_u, m_range);

    // The sensor's vertex: a cosine "BSDF" (E = Int L cos dw; f cos / pdf = pi for a cosine sample).
    const Frame frame(path.n);
    const VertexRandom u0{path.stream, ig::vertex_dim(0)};
    Vec3f org = geometry::offset_ray_origin(path.p, path.n);
    if (!transport) {
        lights.sample_all(path.p, u0, [&](LightSample& ls) {
            const float cos = dot(ls.wi, path.n);
            if (cos <= 0) return;
            const SampledSpectrum Le = lights.evaluate(ls, w);
            if (Le.is_black()) return;
            path.deposit(shadow(scene, lights, org, ls, Le * (cos / ls.divisor), cos * kInvPi, w, path.rays), w);
        });
    }
    const Vec3f local = optics::sample_cosine_hemisphere({u0(ig::kDimBsdfU1), u0(ig::kDimBsdfU2)});
    if (!(local.z > 0)) return;
    Vec3f dir = frame.to_world(local);
    SampledSpectrum beta(kPi);
    float bsdf_pdf = local.z * kInvPi, portal_pdf = 0.0f, seg_dist = 0.0f;
    bool specular = false, scattered = false;
    uint16_t medium = render::kNoMedium;
    uint32_t depth = 0;
    const auto weight = [&](auto&& pdf) {
        if (specular) return 1.0f;
        const float lp = pdf();
        return lp > 0 ? ig::power_heuristic(bsdf_pdf, lp) : 1.0f;
    };
    for (;;) {
        const geometry::Ray r{org, dir, 0.0f, kInfinity};
        const geometry::Hit hit = scene.accel().intersect(r);
        ++path.rays;
        if (!hit.valid()) {
            if (transport)
                path.deposit_sky(beta, w, dir, scattered);
            else
                path.deposit(beta * lights.escaped(dir, w, portal_pdf, weight), w);
            return;
        }
        const scene::SurfacePoint sp = scene.surface(r, hit);
        const scene::Material& mat = scene.materials[sp.material];
        if (medium != render::kNoMedium) beta *= scene.materials[medium].medium_transmittance(hit.t, w);
        const uint32_t vertex = depth + 1;
        const bool beyond = vertex > static_cast<uint32_t>(m_settings.max_depth);
        const render::ShadingFrame v(sp, dir);
        if (!transport) {
            SampledSpectrum Le;
            float light_pdf = 0;
            if (lights.emission(sp, -dir, seg_dist + hit.t, w, Le, light_pdf))
                path.deposit(beta * Le * weight([&] { return light_pdf; }), w);
        }
        if (beyond && !mat.passes_shadow_rays()) return;
        const VertexRandom u{path.stream, ig::vertex_dim(vertex)};
        if (transport && path.keep_vertices && !mat.is_specular()) {
            SunVertex sv;
            sv.p = sp.p;
            sv.frame = v.frame;
            sv.ng = v.ng;
            sv.wo = v.wo;
            sv.uv = sp.uv;
            sv.material = sp.material;
            sv.front = v.front;
            sv.beta = beta * static_cast<float>(path.vertex_scale);
            sv.w = w;
            path.transport->sun_vertices.push_back(sv);
        }
        if (!transport && !mat.is_specular()) {
            // Lights on the far side only through a diffusely transmitting sheet (as camera_vertex.cpp).
            const bool both_sides = mat.transmits_diffusely();
            lights.sample_all(sp.p, u, [&](LightSample& ls) {
                const bool front_side = dot(ls.wi, v.ng) > 0;
                if (!both_sides && !front_side) return;
                const Vec3f o = geometry::offset_ray_origin(sp.p, front_side ? v.ng : -v.ng);
                const Vec3f wl = v.frame.to_local(ls.wi);
                const SampledSpectrum f = mat.eval(v.wo, wl, w, sp.uv, v.front);
                if (f.is_black()) return;
                const SampledSpectrum Le = lights.evaluate(ls, w);
                if (Le.is_black()) return;
                const SampledSpectrum c = beta * f * Le * (std::fabs(wl.z) / ls.divisor);
                path.deposit(shadow(scene, lights, o, ls, c, mat.pdf(v.wo, wl, w, sp.uv, v.front), w, path.rays), w);
            });
        }
        const optics::BsdfSample bs =
            mat.sample(v.wo, u(ig::kDimBsdfLobe), {u(ig::kDimBsdfU1), u(ig::kDimBsdfU2)}, w, sp.uv, v.front);
        render::Continuation c;
        if (!render::continue_path(v, bs, beta, c)) return;
        const bool pass = render::passes_straight_through(mat, bs);
        if (pass) {
            // As render/integrators/camera_vertex.cpp: a sheet passed straight through is no vertex for MIS.
            bsdf_pdf *= bs.pdf;
            seg_dist += hit.t;
            const float cos_p = std::fabs(dot(dir, sp.ng));
            if (lights.has_portals() && cos_p > 0) portal_pdf += lights.portal_pdf(seg_dist, cos_p);
        } else {
            bsdf_pdf = bs.pdf;
            seg_dist = 0.0f;
            portal_pdf = 0.0f;
            specular = bs.is_specular();
            scattered = true;
            medium = render::medium_after(mat, v, c, sp.material, medium);
            if (c.transmit && mat.transmission_changes_medium()) specular = true;
        }
        if (bs.flags & optics::kBsdfDispersive) w.terminate_secondary();
        if (vertex >= static_cast<uint32_t>(m_settings.rr_start_depth) &&
            !render::survives_roulette(c.beta, std::min(1.0f, c.beta.max_value()), u(ig::kDimRoulette)))
            return;
        if (beyond && !pass) return;
        org = geometry::offset_ray_origin(sp.p, c.transmit ? -v.ng : v.ng);
        dir = c.wi;
        beta = c.beta;
        depth = std::min<uint32_t>(vertex, 255);
    }
}

namespace {
// Path i of `samples` for stream key `key`: its random stream and stratified hero wavelength.
void start_path(uint64_t seed, uint64_t key, int i, int samples, uint64_t& stream, float& lambda_u) {
    stream = KeyedRng::make_stream(seed ^ kSensorSeedTag, key, static_cast<uint64_t>(i));
    lambda_u = std::min((static_cast<float>(i) + render::sample_1d(stream, ig::kDimLambda)) / samples, 0x1.fffffep-1f);
}
}  // namespace

Reading SensorTracer::measure(Vec3f p, Vec3f n, uint64_t key, int samples, uint64_t* rays) const {
    Reading out;
    uint64_t r = 0;
    for (int b0 = 0; b0 < samples; b0 += kBlock) {
        Path path;
        path.p = p;
        path.n = normalize(n);
        path.scale = 1.0 / samples;
        for (int i = b0; i < std::min(samples, b0 + kBlock); ++i) {
            start_path(m_settings.seed, key, i, samples, path.stream, path.lambda_u);
            trace(path);
        }
        out.illuminance_lux += path.ev;
        out.uv_irradiance_W_m2 += path.euv;
        r += path.rays;
    }
    if (rays) *rays += r;
    return out;
}

SkyTransport SensorTracer::measure_transport(Vec3f p, Vec3f n, uint64_t key, int samples, const SkyPatches& patches,
                                             int sun_paths, uint64_t* rays) const {
    const TransportBins bins(m_range);
    SkyTransport t;
    t.direct.assign(static_cast<size_t>(patches.count()) * bins.count, 0.0f);
    t.scattered = t.direct;
    Path path;
    path.p = p;
    path.n = normalize(n);
    path.scale = 1.0 / samples;
    path.patches = &patches;
    path.bins = &bins;
    path.transport = &t;
    // The kept paths are every (samples / sun_paths)-th: their wavelengths stratify the range too.
    const int keep = std::clamp(sun_paths, 0, samples);
    path.vertex_scale = keep > 0 ? 1.0 / keep : 0.0;
    for (int i = 0; i < samples; ++i) {
        start_path(m_settings.seed, key, i, samples, path.stream, path.lambda_u);
        path.keep_vertices = keep > 0 && (static_cast<int64_t>(i) * keep) % samples < keep;
        trace(path);
    }
    if (rays) *rays += path.rays;
    return t;
}

Reading SensorTracer::sun_at_vertex(const SunVertex& v, Vec3f to_sun, const spectral::DenseSpectrum& E,
                                    uint64_t* rays) const {
    // The sun on the far side counts only through a diffusely transmitting sheet (as the
    // vertex's other lights, trace() above, and render/integrators/camera_vertex.cpp).
    const scene::Material& mat = m_scene.materials[v.material];
    const bool front_side = dot(to_sun, v.ng) > 0;
    if (!front_side && !mat.transmits_diffusely()) return {};
    const Vec3f wl = v.frame.to_local(to_sun);
    const SampledSpectrum f = mat.eval(v.wo, wl, v.w, v.uv, v.front);
    if (f.is_black()) return {};
    const Vec3f org = geometry::offset_ray_origin(v.p, front_side ? v.ng : -v.ng);
    const SampledSpectrum T = transmittance_to_sky(org, to_sun, v.w, rays);
    if (T.is_black()) return {};
    Path path;
    path.deposit(v.beta * f * E.sample(v.w) * T * std::fabs(wl.z), v.w);
    return {path.ev, path.euv};
}

SampledSpectrum SensorTracer::transmittance_to_sky(Vec3f p, Vec3f dir, const SampledWavelengths& w,
                                                   uint64_t* rays) const {
    SampledSpectrum T(1.0f);
    float t_lo = 0.0f;
    for (int hop = 0; hop < kMaxHops; ++hop) {
        const geometry::Ray r{p, dir, t_lo, kInfinity};
        const geometry::Hit hit = m_scene.accel().intersect(r);
        if (rays) ++*rays;
        if (!hit.valid()) return T;
        const scene::SurfacePoint sp = m_scene.surface(r, hit);
        const scene::Material& mat = m_scene.materials[sp.material];
        if (!mat.passes_shadow_rays()) return SampledSpectrum(0.0f);
        T *= mat.shadow_transmittance(std::fabs(dot(dir, sp.ng)), w, sp.uv);
        if (T.is_black()) return T;
        t_lo = render::t_past(hit.t);
    }
    return SampledSpectrum(0.0f);
}

std::vector<Reading> measure_sensors(const scene::Scene& scene, const std::vector<scene::Sensor>& sensors,
                                     const SensorSettings& settings, uint64_t* rays) {
    const SensorTracer tracer(scene, settings);
    const int samples = std::max(1, settings.samples);
    const size_t blocks = static_cast<size_t>((samples + kBlock - 1) / kBlock);
    std::vector<Reading> partial(sensors.size() * blocks);
    std::vector<uint64_t> partial_rays(partial.size(), 0);
    tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), partial.size(), [&](size_t item) {
            const size_t k = item / blocks, b = item % blocks;
            SensorTracer::Path path;
            path.p = sensors[k].position;
            path.n = normalize(sensors[k].normal);
            path.scale = 1.0 / samples;
            const int b0 = static_cast<int>(b) * kBlock;
            for (int i = b0; i < std::min(samples, b0 + kBlock); ++i) {
                start_path(settings.seed, k, i, samples, path.stream, path.lambda_u);
                tracer.trace(path);
            }
            partial[item] = {path.ev, path.euv};
            partial_rays[item] = path.rays;
        });
    });
    std::vector<Reading> out(sensors.size());
    uint64_t r = 0;
    for (size_t item = 0; item < partial.size(); ++item) {
        out[item / blocks].illuminance_lux += partial[item].illuminance_lux;
        out[item / blocks].uv_irradiance_W_m2 += partial[item].uv_irradiance_W_m2;
        r += partial_rays[item];
    }
    if (rays) *rays = r;
    return out;
}

}  // namespace vitrail::analysis
