// Whole-frame cost of the render driver: CPU seconds (every thread of the process) and wall
// seconds per frame of the built-in nave with the path integrator and with sppm, through
// render::render_image (the one driver over the whole-scene backend). The best of --repeat
// frames is reported, so a figure is the frame's cost, not the machine's noise.
//
//   bench_render [--bays N] [--width W --height H --spp S] [--passes P --photons N]
//                [--threads T] [--repeat R]
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

namespace {

double process_cpu_s() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

void frame(const char* name, const scene::Scene& s, int threads, int repeat) {
    double best_cpu = 1e300, best_wall = 1e300;
    uint64_t checksum = 0, rays = 0;
    for (int r = 0; r < repeat; ++r) {
        render::RenderOptions o;
        o.threads = threads;
        render::RenderStats st;
        const double c0 = process_cpu_s(), w0 = render::now_s();
        checksum = render::render_image(s, o, st)->checksum();
        best_cpu = std::min(best_cpu, process_cpu_s() - c0);
        best_wall = std::min(best_wall, render::now_s() - w0);
        rays = st.rays;
    }
    std::printf(
        "%-6s %d x %d, %d thread(s): %.3f CPU s/frame, %.3f wall s/frame, %.2f Mrays per CPU s (checksum %016llx)\n",
        name, s.camera.width, s.camera.height, threads, best_cpu, best_wall, rays / best_cpu / 1e6,
        (unsigned long long)checksum);
}

}  // namespace

int main(int argc, char** argv) {
    int bays = 6, w = 160, h = 90, spp = 16, passes = 4, threads = 2, repeat = 3;
    double photons = 100000;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::atof(argv[++i]) : 0.0; };
        if (a == "--bays")
            bays = int(next());
        else if (a == "--width")
            w = int(next());
        else if (a == "--height")
            h = int(next());
        else if (a == "--spp")
            spp = int(next());
        else if (a == "--passes")
            passes = int(next());
        else if (a == "--photons")
            photons = next();
        else if (a == "--threads")
            threads = int(next());
        else if (a == "--repeat")
            repeat = std::max(1, int(next()));
    }
    scene::Scene s = scene::load_builtin_nave(bays);
    s.camera.width = w;
    s.camera.height = h;
    s.camera.prepare();
    std::printf("built-in nave (%d bays), %zu triangles\n", bays, s.stats.triangles);
    s.settings.integrator = scene::IntegratorKind::Path;
    s.settings.spp = spp;
    frame("path", s, threads, repeat);
    s.settings.integrator = scene::IntegratorKind::Sppm;
    s.settings.photon.passes = passes;
    s.settings.photon.photons = static_cast<uint64_t>(photons);
    frame("sppm", s, threads, repeat);
    return 0;
}
