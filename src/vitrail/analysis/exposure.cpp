// Daylight coefficients and exposure sums (analysis/exposure.h).
#include "vitrail/analysis/exposure.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "vitrail/spectral/observer.h"

namespace vitrail::analysis {

using spectral::SampledWavelengths;

DaylightCoefficients::DaylightCoefficients(const scene::Scene& scene, const std::vector<scene::Sensor>& sensors,
                                           const ExposureSettings& settings)
    : m_tracer(scene, sensor_settings(scene, settings.samples, settings.threads)),
      m_sensors(sensors),
      m_settings(settings),
      m_patches(settings.patch_subdivision),
      m_bins(m_tracer.range()) {
    m_transport.resize(sensors.size());
    std::vector<uint64_t> rays(sensors.size(), 0);
    tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), sensors.size(), [&](size_t k) {
            m_transport[k] =
                m_tracer.measure_transport(sensors[k].position, sensors[k].normal, k, std::max(1, settings.samples),
                                           m_patches, settings.sun_paths, &rays[k]);
        });
    });
    for (uint64_t r : rays) m_setup_rays += r;
}

namespace {
// Bin averages of w(lambda) s(lambda) for the photopic (683 ybar) and UV (300-400 nm) weights,
// from 1 nm midpoints.
void bin_weights(const spectral::DenseSpectrum& s, const TransportBins& bins, std::vector<double>& v,
                 std::vector<double>& uv) {
    using spectral::Observer;
    const auto& t = Observer::cie1931().table();
    v.assign(bins.count, 0.0);
    uv.assign(bins.count, 0.0);
    for (int b = 0; b < bins.count; ++b) {
        const float lo = bins.min_nm + b * TransportBins::kWidthNm;
        for (int i = 0; i < 10; ++i) {
            const float l = lo + i + 0.5f;
            const double e = s(l);
            const int k = static_cast<int>(std::lround(l - 0.5f)) - Observer::kFirstNm;
            if (k >= 0 && k < Observer::kCount) v[b] += spectral::kMaxLuminousEfficacy * t[k][1] * e / 10.0;
            if (l >= kUvMinNm && l <= kUvMaxNm) uv[b] += e / 10.0;
        }
    }
}

// Point k of n spread over the unit disk (Vogel's spiral: equal area per point).
Vec2f disk_point(int k, int n) {
    const double r = std::sqrt((k + 0.5) / n), a = k * 2.39996322972865332;
    return {static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))};
}
}  // namespace

std::vector<Reading> DaylightCoefficients::evaluate(const scene::Scene& scene) const {
    std::vector<Reading> out(m_sensors.size());
    const int nb = m_bins.count;
    // The sky: patch means of its radiance shape, and the spectral weights.
    const bool sky_on = scene.environment.present && scene.environment.is_sky && scene.environment.sky.active();
    std::vector<double> gp(m_patches.count(), 0.0), sv, su;
    if (sky_on) {
        const auto& sky = scene.environment.sky;
        for (uint32_t p = 0; p < m_patches.count(); ++p) {
            const auto pts = m_patches.points(p, 4);
            double g = 0;
            for (const Vec3f& d : pts) g += sky.relative(d);
            gp[p] = g / pts.size();
        }
        bin_weights(sky.diffuse_horizontal(), m_bins, sv, su);
    }
    // The sun (the scene's sun entry: suns[0]).
    const bool sun_on = !scene.suns.empty() && scene.suns[0].irradiance.max_value() > 0 && scene.suns[0].to_sun.z > 0;
    std::vector<double> ev, eu;
    if (sun_on) bin_weights(scene.suns[0].irradiance, m_bins, ev, eu);
    tbb::task_arena arena(m_settings.threads > 0 ? m_settings.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), m_sensors.size(), [&](size_t k) {
            const SkyTransport& t = m_transport[k];
            double v = 0, u = 0;
            if (sky_on)
                for (uint32_t p = 0; p < m_patches.count(); ++p) {
                    if (gp[p] == 0) continue;
                    double pv = 0, pu = 0;
                    const size_t base = static_cast<size_t>(p) * nb;
                    for (int b = 0; b < nb; ++b) {
                        const double a = double(t.direct[base + b]) + t.scattered[base + b];
                        pv += sv[b] * a;
                        pu += su[b] * a;
                    }
                    v += gp[p] * pv;
                    u += gp[p] * pu;
                }
            if (sun_on) {
                const auto& sun = scene.suns[0];
                for (const SunVertex& sv : t.sun_vertices) {
                    const Reading r = m_tracer.sun_at_vertex(sv, sun.to_sun, sun.irradiance);
                    v += r.illuminance_lux;
                    u += r.uv_irradiance_W_m2;
                }
                const Vec3f n = normalize(m_sensors[k].normal);
                const float cos = dot(n, sun.to_sun);
                if (cos > 0) {
                    // The beam's transmittance to the sky, bin by bin, averaged over the disk.
                    const Vec3f org = geometry::offset_ray_origin(m_sensors[k].position, n);
                    const int nr = std::max(1, m_settings.sun_rays);
                    std::vector<double> T(nb, 0.0);
                    for (int r = 0; r < nr; ++r) {
                        const Vec2f q = disk_point(r, nr);
                        const float s = std::tan(sun.half_angle_rad);
                        const Vec3f dir = normalize(sun.frame.to_world({q.x * s, q.y * s, 1.0f}));
                        for (int b0 = 0; b0 < nb; b0 += spectral::kSpectrumSamples) {
                            SampledWavelengths w;
                            for (int j = 0; j < spectral::kSpectrumSamples; ++j) {
                                w.lambda[j] = m_bins.center(std::min(nb - 1, b0 + j));
                                w.pdf[j] = 1.0f;
                            }
                            const auto tr = m_tracer.transmittance_to_sky(org, dir, w);
                            if (tr.is_black()) break;
                            for (int j = 0; j < spectral::kSpectrumSamples && b0 + j < nb; ++j) T[b0 + j] += tr[j] / nr;
                        }
                    }
                    for (int b = 0; b < nb; ++b) {
                        v += cos * ev[b] * TransportBins::kWidthNm * T[b];
                        u += cos * eu[b] * TransportBins::kWidthNm * T[b];
                    }
                }
            }
            out[k] = {v, u};
        });
    });
    return out;
}

ExposureSummary summarize(const std::vector<Reading>& series, double step_s) {
    ExposureSummary s;
    const double h = step_s / 3600.0;
    double sv = 0, su = 0;
    for (const Reading& r : series) {
        sv += r.illuminance_lux;
        su += r.uv_irradiance_W_m2;
        if (r.illuminance_lux > 50) s.hours_above_50_lux += h;
        if (r.illuminance_lux > 200) s.hours_above_200_lux += h;
        s.max_illuminance_lux = std::max(s.max_illuminance_lux, r.illuminance_lux);
    }
    s.lux_hours = sv * h;
    s.uv_dose_J_m2 = su * step_s;
    s.uv_per_lumen_uW_lm = sv > 0 ? su / sv * 1e6 : 0.0;
    return s;
}

}  // namespace vitrail::analysis
