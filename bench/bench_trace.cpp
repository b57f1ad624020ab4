// The renderer's ray rate against bare Embree on the same rays, and thread scaling.
//
// Renders a scene with the path integrator while recording every ray it traces, then replays
// the closest-hit rays through rtcIntersect1 and the shadow rays through rtcOccluded1 on a bare
// Embree scene built from the same triangles (same build quality and flags), with the same
// thread count. Reports Mrays/s of both and their ratio, measured in one run, plus the render's
// 1-thread vs 2-thread speed-up and peak memory per million triangles.
//
//   bench_trace [--bays N] [--sibenik] [--width W --height H --spp S]
#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

namespace {

struct BareEmbree {
    RTCDevice device;
    RTCScene scene;
    explicit BareEmbree(const scene::Scene& s) {
        device = rtcNewDevice("verbose=0");
        scene = rtcNewScene(device);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        for (const auto& m : s.meshes) {
            RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.positions.data(), 0, 12,
                                       m.vertex_count());
            rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(), 0, 12,
                                       m.triangle_count());
            rtcCommitGeometry(g);
            rtcAttachGeometry(scene, g);
            rtcReleaseGeometry(g);
        }
        rtcCommitScene(scene);
    }
    ~BareEmbree() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
    static void fill(const geometry::Ray& r, RTCRayHit& rh) {
        rh.ray.org_x = r.org.x, rh.ray.org_y = r.org.y, rh.ray.org_z = r.org.z;
        rh.ray.dir_x = r.dir.x, rh.ray.dir_y = r.dir.y, rh.ray.dir_z = r.dir.z;
        rh.ray.tnear = r.t_lo, rh.ray.tfar = r.t_hi, rh.ray.time = 0, rh.ray.mask = ~0u, rh.ray.id = 0,
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    // Seconds to trace all rays (closest hit) and shadow rays (occlusion or closest hit when the
    // scene has glass, as the renderer does) with `threads` threads.
    double replay(const std::vector<geometry::Ray>& rays, const std::vector<geometry::Ray>& shadows,
                  bool shadow_closest, int threads, uint64_t* checksum) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        std::atomic<uint64_t> sum{0};
        const double t0 = render::now_s();
        tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const auto& r) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            uint64_t local = 0;
            for (size_t i = r.begin(); i < r.end(); ++i) {
                RTCRayHit rh;
                fill(rays[i], rh);
                rtcIntersect1(scene, &ctx, &rh);
                local += rh.hit.primID;
            }
            sum += local;
        });
        tbb::parallel_for(tbb::blocked_range<size_t>(0, shadows.size(), 4096), [&](const auto& r) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            uint64_t local = 0;
            for (size_t i = r.begin(); i < r.end(); ++i) {
                RTCRayHit rh;
                fill(shadows[i], rh);
                if (shadow_closest) {
                    rtcIntersect1(scene, &ctx, &rh);
                    local += rh.hit.primID;
                } else {
                    rtcOccluded1(scene, &ctx, &rh.ray);
                    local += rh.ray.tfar < 0;
                }
            }
            sum += local;
        });
        *checksum = sum;
        return render::now_s() - t0;
    }
};

void run(const std::string& name, scene::Scene& s, int w, int h, int spp) {
    s.camera.width = w;
    s.camera.height = h;
    s.camera.prepare();
    s.settings.spp = spp;
    s.settings.integrator = scene::IntegratorKind::Path;
    std::printf("\n== %s: %zu triangles, %d x %d, %d spp, path\n", name.c_str(), s.stats.triangles, w, h, spp);
    std::printf("scene memory %.1f MiB (%.1f MiB per million triangles, mesh arrays + Embree BVH)\n",
                s.memory_bytes() / 1048576.0, s.memory_bytes() / 1048576.0 / (s.stats.triangles / 1e6));

    double render_s[3] = {0, 0, 0};
    uint64_t rays = 0;
    for (int threads : {1, 2}) {
        render::RenderOptions o;
        o.threads = threads;
        render::RenderStats st;
        render::render_image(s, o, st);
        render_s[threads] = st.phase_s["trace"];
        rays = st.rays;
        std::printf("render, %d thread(s): %.3f s, %.2f Mrays/s (camera %lu, continuation %lu, shadow %lu)\n", threads,
                    st.phase_s["trace"], st.mrays_per_s, (unsigned long)st.camera_rays,
                    (unsigned long)st.continuation_rays, (unsigned long)st.shadow_rays);
    }
    std::printf("thread scaling: 2 threads = %.2fx one thread\n", render_s[1] / render_s[2]);

    std::vector<geometry::Ray> rec, rec_shadow;
    {
        render::RenderOptions o;
        o.threads = 1;
        o.record_rays = &rec;
        o.record_shadow_rays = &rec_shadow;
        render::RenderStats st;
        render::render_image(s, o, st);
    }
    bool pass_through = false;
    for (const auto& m : s.materials) pass_through |= m.passes_shadow_rays();
    BareEmbree bare(s);
    for (int threads : {1, 2}) {
        uint64_t c = 0;
        const double t = bare.replay(rec, rec_shadow, pass_through, threads, &c);
        const double bare_rate = (rec.size() + rec_shadow.size()) / t / 1e6;
        const double vitrail_rate = rays / render_s[threads] / 1e6;
        std::printf(
            "bare Embree, %d thread(s): %zu rays + %zu shadow rays in %.3f s = %.2f Mrays/s; "
            "vitrail/bare = %.0f%%\n",
            threads, rec.size(), rec_shadow.size(), t, bare_rate, 100 * vitrail_rate / bare_rate);
    }
    std::printf("peak RSS %.1f MiB\n", render::peak_rss_mib());
}

}  // namespace

int main(int argc, char** argv) {
    int bays = 100, w = 160, h = 90, spp = 4;
    bool sibenik = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::atoi(argv[++i]) : 0; };
        if (a == "--bays")
            bays = next();
        else if (a == "--width")
            w = next();
        else if (a == "--height")
            h = next();
        else if (a == "--spp")
            spp = next();
        else if (a == "--no-sibenik")
            sibenik = false;
    }
    {
        auto s = scene::load_builtin_nave(6);
        run("built-in nave (6 bays)", s, w, h, spp);
    }
    {
        auto s = scene::load_builtin_nave(bays);
        run("generated nave (" + std::to_string(bays) + " bays)", s, w, h, spp);
    }
    const std::string sib = std::string(VITRAIL_SHARED_DIR) + "/scenes/sibenik/sibenik.obj";
    if (sibenik && std::filesystem::exists(sib)) {
        auto s = scene::load_bare_model(sib, {'y'});
        s.camera.eye = {-17.5f, 0.0f, -13.6f};
        s.camera.look_at = {15.0f, 0.0f, -11.5f};
        s.camera.fov_deg = 60;
        run("Sibenik cathedral (../shared/scenes)", s, w, h, spp);
    } else {
        std::printf("\n(Sibenik skipped: %s not found)\n", sib.c_str());
    }
    return 0;
}
