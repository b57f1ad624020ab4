// The noise window portals remove: the built-in nave lit by the sun and the sky, rendered at
// equal samples per pixel with sky next-event estimation through the glass (portals) and with
// the sky's own importance sampling over the whole dome (portals off), each against a long
// reference. Both estimators are unbiased; the figure is the RMSE of luminance relative to the
// reference mean. Also the time to set up one frame of the sun (position, spectra, sky table).
//
//   bench_sky [--spp N] [--ref-spp N] [--width W --height H]
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <string>

#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

namespace {

ImageF render_y(scene::Scene& s, int spp, double* seconds) {
    s.settings.spp = spp;
    render::RenderStats st;
    auto film = render::render_image(s, {}, st);
    *seconds = st.phase_s["trace"];
    return film->xyz(spp);
}

double rel_rmse(const ImageF& a, const ImageF& ref) {
    double se = 0, mean = 0;
    const size_t n = ref.data.size() / 3;
    for (size_t i = 0; i < n; ++i) {
        const double d = a.data[3 * i + 1] - ref.data[3 * i + 1];
        se += d * d;
        mean += ref.data[3 * i + 1];
    }
    return std::sqrt(se / n) / (mean / n);
}

}  // namespace

int main(int argc, char** argv) {
    int spp = 16, ref_spp = 1024, w = 96, h = 54;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        const int v = std::atoi(argv[i + 1]);
        if (a == "--spp")
            spp = v;
        else if (a == "--ref-spp")
            ref_spp = v;
        else if (a == "--width")
            w = v;
        else if (a == "--height")
            h = v;
    }
    scene::Scene s = scene::load_builtin_nave(3);
    s.camera.width = w;
    s.camera.height = h;
    s.camera.prepare();
    s.settings.integrator = std::getenv("BENCH_DIRECT")
                                ? scene::IntegratorKind::Direct
                                : scene::IntegratorKind::Path;  // BENCH_DIRECT=1: direct light only
    const double t0 = render::now_s();
    const int frames = 20;
    for (int i = 0; i < frames; ++i) s.set_sun_time(s.sun_input->time);
    std::printf("sun frame set-up (SPA + SPCTRAL2 + sky sampling table): %.2f ms\n",
                (render::now_s() - t0) / frames * 1e3);

    for (const bool sun_on : {false, true}) {
        // Sky alone (the sun's beam set to zero), then sun and sky.
        s.set_sun_time(s.sun_input->time);
        if (!sun_on) s.suns[0].irradiance = spectral::DenseSpectrum(0.0f);
        double t_ref = 0, t_p = 0, t_np = 0;
        const ImageF ref = render_y(s, ref_spp, &t_ref);
        const ImageF with_portals = render_y(s, spp, &t_p);
        const scene::Portals saved = s.portals;
        s.portals = {};
        const ImageF without = render_y(s, spp, &t_np);
        s.portals = saved;
        std::printf("\n%s: nave (3 bays) %d x %d, path, reference %d spp (%.1f s)\n",
                    sun_on ? "sun and sky" : "sky only", w, h, ref_spp, t_ref);
        std::printf("%d spp, sky sampled through the %zu glass portal triangles: relative RMSE %.3f (%.2f s)\n", spp,
                    saved.triangles.size(), rel_rmse(with_portals, ref), t_p);
        std::printf("%d spp, sky sampled over the whole dome:                  relative RMSE %.3f (%.2f s)\n", spp,
                    rel_rmse(without, ref), t_np);
    }
    return 0;
}
