// Illuminance map (analysis/illuminance_map.h).
#include "vitrail/analysis/illuminance_map.h"

#include <atomic>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace vitrail::analysis {

ImageF illuminance_map(const scene::Scene& scene, const SensorSettings& settings, uint64_t* rays) {
    const auto& cam = scene.camera;
    ImageF out(cam.width, cam.height, 2);
    const SensorTracer tracer(scene, settings);
    std::atomic<uint64_t> total{0};
    tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(0, cam.height, [&](int y) {
            uint64_t r = 0;
            for (int x = 0; x < cam.width; ++x) {
                const geometry::Ray ray{cam.eye, cam.direction(x + 0.5f, y + 0.5f), 0.0f, kInfinity};
                const geometry::Hit hit = scene.accel().intersect(ray);
                ++r;
                if (!hit.valid()) continue;
                const scene::SurfacePoint sp = scene.surface(ray, hit);
                const Vec3f n = dot(ray.dir, sp.ng) < 0 ? sp.ng : -sp.ng;
                const uint64_t key = (uint64_t(1) << 40) + uint64_t(y) * cam.width + x;
                const Reading m = tracer.measure(sp.p, n, key, settings.samples, &r);
                float* px = out.pixel(x, y);
                px[0] = static_cast<float>(m.illuminance_lux);
                px[1] = static_cast<float>(m.uv_irradiance_W_m2);
            }
            total += r;
        });
    });
    if (rays) *rays = total;
    return out;
}

}  // namespace vitrail::analysis
