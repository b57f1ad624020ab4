// The renderer's ray rate against bare Embree on the renderer's own rays, per ray type, in one run.
//
// For each scene (the Sibenik frame of ../shared/scenes/sibenik/vitrail_sibenik.json and a
// generated nave of >= 1 M triangles): renders it once with the path integrator on 1 thread
// while recording every ray (CPU seconds of the whole render: shading, film, everything),
// then replays the recorded rays, one ray type at a time, on 1 thread:
//  - bare Embree, default flags (build quality medium, no scene flags), the original triangles:
//    rtcIntersect1 for camera and continuation rays, rtcOccluded1 for shadow rays;
//  - bare Embree with the renderer's flags (build quality high, RTC_SCENE_FLAG_ROBUST);
//  - vitrail's geometry::Accel (enlarged copies + the watertight filters; camera rays in
//    batches as coherent streams, continuations as incoherent ones; a shadow ray is
//    Accel::shadow through the panes when the scene has glass, else Accel::occluded).
// Figures are rays per CPU-second (getrusage). "vitrail / bare" is the time the bare default
// Embree takes for the render's whole ray mix over the render's CPU time: 100 % would be a
// renderer whose shading, sampling and film cost nothing.
//
//   bench_trace [--bays N] [--spp S] [--width W --height H] [--no-nave] [--no-sibenik]
//               [--sibenik FILE.json] [--sibenik-spp S]
#include <embree3/rtcore.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

namespace {

double thread_cpu_s() {
    rusage ru{};
    getrusage(RUSAGE_THREAD, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}
double process_cpu_s() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

struct BareEmbree {
    RTCDevice device;
    RTCScene scene;
    // high: build quality high (spatial splits); robust: RTC_SCENE_FLAG_ROBUST.
    BareEmbree(const scene::Scene& s, bool high, bool robust) {
        device = rtcNewDevice("verbose=0");
        scene = rtcNewScene(device);
        if (high) rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        if (robust) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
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
    // CPU seconds of the rays, closest hit or occlusion; *sum: a checksum the compiler keeps.
    double replay(const std::vector<geometry::Ray>& rays, bool occlusion, uint64_t* sum) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        uint64_t local = 0;
        const double t0 = thread_cpu_s();
        for (const auto& r : rays) {
            RTCRayHit rh;
            fill(r, rh);
            if (occlusion) {
                rtcOccluded1(scene, &ctx, &rh.ray);
                local += rh.ray.tfar < 0;
            } else {
                rtcIntersect1(scene, &ctx, &rh);
                local += rh.hit.primID;
            }
        }
        *sum += local;
        return thread_cpu_s() - t0;
    }
};

// The same rays through the renderer's Accel, as the renderer queries it.
// Camera rays are traced as the renderer traces a tile's primary rays: as coherent streams.
double replay_accel(const scene::Scene& s, const std::vector<geometry::Ray>& rays, bool shadow, bool coherent,
                    uint64_t* sum) {
    const auto& accel = s.accel();
    std::vector<uint8_t> panes;
    bool pass_through = false;
    for (const auto& m : s.materials) {
        panes.push_back(m.passes_shadow_rays() ? 1 : 0);
        pass_through |= m.passes_shadow_rays();
    }
    uint64_t local = 0;
    const double t0 = thread_cpu_s();
    if (!shadow) {
        std::vector<geometry::Hit> hits(rays.size());
        constexpr size_t kBatch = 4096;  // the renderer's wavefronts are batches of this order
        for (size_t b = 0; b < rays.size(); b += kBatch) {
            const size_t n = std::min(kBatch, rays.size() - b);
            accel.intersect(std::span(rays).subspan(b, n), std::span(hits).subspan(b, n),
                            coherent ? geometry::Accel::Coherence::Coherent : geometry::Accel::Coherence::Incoherent);
        }
        for (const auto& h : hits) local += h.prim;
    } else if (pass_through) {
        geometry::ShadowHits h;
        for (const auto& r : rays) {
            accel.shadow(r, r.t_lo, kInfinity, panes.data(), h);
            local += h.blocked + h.count;
        }
    } else {
        for (const auto& r : rays) local += accel.occluded(r);
    }
    *sum += local;
    return thread_cpu_s() - t0;
}

// The shadow rays as the renderer traced them before they were occlusion queries: a closest
// hit, and again from just past each pane (for comparison; 0 when the scene has no glass).
double replay_chain(const scene::Scene& s, const std::vector<geometry::Ray>& rays, uint64_t* sum) {
    bool pass_through = false;
    for (const auto& m : s.materials) pass_through |= m.passes_shadow_rays();
    if (!pass_through) return 0;
    const auto& accel = s.accel();
    uint64_t local = 0;
    const double t0 = thread_cpu_s();
    for (geometry::Ray r : rays)
        for (;;) {
            const geometry::Hit h = accel.intersect(r);
            ++local;
            if (!h.valid() || !s.materials[s.meshes[h.mesh].material[h.prim]].passes_shadow_rays()) break;
            r.t_lo = h.t * (1.0f + 0x1p-16f) + 1e-7f;
            if (r.t_lo >= r.t_hi) break;
        }
    *sum += local;
    return thread_cpu_s() - t0;
}

void run(const std::string& name, scene::Scene& s, int w, int h, int spp) {
    if (w > 0 && h > 0) {
        s.camera.width = w;
        s.camera.height = h;
        s.camera.prepare();
    }
    s.settings.spp = spp;
    s.settings.integrator = scene::IntegratorKind::Path;
    std::printf("\n== %s: %zu triangles, %d x %d, %d spp, path, max depth %d, 1 thread\n", name.c_str(),
                s.stats.triangles, s.camera.width, s.camera.height, spp, s.settings.max_depth);

    std::vector<geometry::Ray> rec, shadow;
    render::RenderOptions o;
    o.threads = 1;
    o.record_rays = &rec;
    o.record_shadow_rays = &shadow;
    render::RenderStats st;
    const double c0 = process_cpu_s();
    render::render_image(s, o, st);
    const double render_cpu = process_cpu_s() - c0;
    // Camera rays start at the eye; continuations at a surface point.
    std::vector<geometry::Ray> camera, cont;
    for (const auto& r : rec)
        (r.org.x == s.camera.eye.x && r.org.y == s.camera.eye.y && r.org.z == s.camera.eye.z ? camera : cont)
            .push_back(r);
    rec.clear();
    rec.shrink_to_fit();
    const size_t total = camera.size() + cont.size() + shadow.size();
    std::printf("render: %.3f CPU s (recording rays included), %zu rays = %.3f Mrays per CPU s\n", render_cpu, total,
                total / render_cpu / 1e6);
    std::printf("  rays: camera %zu, continuation %zu, shadow %zu\n", camera.size(), cont.size(), shadow.size());

    const BareEmbree bare(s, false, false), bare_high(s, true, false), bare_flags(s, true, true);
    uint64_t sum = 0;
    struct Row {
        const char* what;
        const std::vector<geometry::Ray>* rays;
        bool shadow;
        double bare, high, flags, accel, chain;
    } rows[3] = {{"camera", &camera, false, 0, 0, 0, 0, 0},
                 {"continuation", &cont, false, 0, 0, 0, 0, 0},
                 {"shadow", &shadow, true, 0, 0, 0, 0, 0}};
    // Interleaved: bare, renderer's flags, Accel, for each type in turn.
    for (auto& r : rows) {
        r.bare = bare.replay(*r.rays, r.shadow, &sum);
        r.high = bare_high.replay(*r.rays, r.shadow, &sum);
        r.flags = bare_flags.replay(*r.rays, r.shadow, &sum);
        r.accel = replay_accel(s, *r.rays, r.shadow, r.rays == &camera, &sum);
        if (r.shadow) r.chain = replay_chain(s, *r.rays, &sum);
    }
    double t_bare = 0, t_high = 0, t_flags = 0, t_accel = 0;
    std::printf("  %-13s %10s %13s %13s %13s %13s\n", "Mrays/CPU s", "rays", "bare default", "bare high", "high+ROBUST",
                "vitrail Accel");
    for (const auto& r : rows) {
        const double n = double(r.rays->size()) / 1e6;
        std::printf("  %-13s %10zu %13.2f %13.2f %13.2f %13.2f", r.what, r.rays->size(), n / r.bare, n / r.high,
                    n / r.flags, n / r.accel);
        if (r.chain > 0) std::printf("   (as closest-hit chains: %.2f)", n / r.chain);
        std::printf("\n");
        t_bare += r.bare, t_high += r.high, t_flags += r.flags, t_accel += r.accel;
    }
    const double n = total / 1e6;
    std::printf("  %-13s %10zu %13.2f %13.2f %13.2f %13.2f   full render %.2f\n", "mix", total, n / t_bare, n / t_high,
                n / t_flags, n / t_accel, n / render_cpu);
    std::printf(
        "  vitrail / bare Embree (default flags) = %.0f %%; against the bare default: high quality %.2fx, "
        "+ROBUST %.2fx, vitrail Accel (+ enlarged copies, filters, panes) %.2fx; shading and the rest "
        "%.2f CPU s of %.2f   [checksum %llu]\n",
        100 * t_bare / render_cpu, t_high / t_bare, t_flags / t_bare, t_accel / t_bare, render_cpu - t_accel,
        render_cpu, (unsigned long long)(sum & 0xff));
}

}  // namespace

int main(int argc, char** argv) {
    int bays = 100, w = 160, h = 90, spp = 4, sib_spp = 4;
    bool nave = true, sibenik = true;
    std::string sib = std::string(VITRAIL_SHARED_DIR) + "/scenes/sibenik/vitrail_sibenik.json";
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
        else if (a == "--sibenik-spp")
            sib_spp = next();
        else if (a == "--sibenik" && i + 1 < argc)
            sib = argv[++i];
        else if (a == "--no-nave")
            nave = false;
        else if (a == "--no-sibenik")
            sibenik = false;
        else {
            std::fprintf(stderr, "bench_trace: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    if (sibenik && std::filesystem::exists(sib)) {
        auto s = scene::load_scene_file(sib);
        run("Sibenik (../shared/scenes/sibenik/vitrail_sibenik.json)", s, 0, 0, sib_spp);
    } else if (sibenik) {
        std::printf("\n(Sibenik skipped: %s not found)\n", sib.c_str());
    }
    if (nave) {
        auto s = scene::load_builtin_nave(bays);
        run("generated nave (" + std::to_string(bays) + " bays)", s, w, h, spp);
    }
    return 0;
}
