// The path integrator: unidirectional path tracing with next-event estimation of every light,
// multiple importance sampling of the light and BSDF strategies (power heuristic; Veach 1997,
// ch. 9) and Russian roulette.
#include "vitrail/render/integrators/camera_vertex.h"

namespace vitrail::render::integrators {

void shade_path(CameraVertex& v) {
    const bool fully = v.counts_fully();
    const float bsdf_pdf = v.state().bsdf_pdf;
    // What this ray finds on a light is shared with next-event estimation of the vertex it left
    // (pdf(): the pdf with which that would have made the direction; 0: it could not).
    const auto weight = [&](auto&& pdf) {
        if (fully) return 1.0f;
        const float light_pdf = pdf();
        return light_pdf > 0 ? power_heuristic(bsdf_pdf, light_pdf) : 1.0f;
    };
    if (!v.hit()) {
        v.deposit_escaped(weight);
        return;
    }
    v.deposit_emission(weight);
    if (!v.scatters()) return;
    if (!v.at_specular_surface()) v.next_event_estimation(/*mis=*/true);
    v.continue_path(/*roulette=*/true);
}

}  // namespace vitrail::render::integrators
