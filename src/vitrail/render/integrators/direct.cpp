// The direct integrator, the paper's local illumination: at the first non-specular vertex the
// sum over the light sources of F_r(ω_s, ω_o) L_s (n·ω_s) (next-event estimation, no MIS), plus
// the emitters and sky the camera sees, with specular chains (glass, mirrors) followed up to
// max_depth, and the delta lobes of surfaces that have others too (a smooth varnish). No
// indirect light. Optionally the non-physical ambient term at that vertex (docs/scene-format.md,
// "Ambient term").
#include "vitrail/render/integrators/camera_vertex.h"

namespace vitrail::render::integrators {

void shade_direct(CameraVertex& v) {
    // Only specular chains reach an emitter or the sky here: nothing to share with a light
    // strategy, so all of it counts.
    const auto fully = [](auto&&) { return 1.0f; };
    if (!v.hit()) {
        v.deposit_escaped(fully);
        return;
    }
    v.deposit_emission(fully);
    if (!v.scatters()) return;
    if (!v.at_specular_surface()) {
        v.deposit_ambient();
        v.next_event_estimation(/*mis=*/false);
        // A delta lobe beside the others (a smooth varnish, a blend with a mirror) is followed
        // when the BSDF sample picks it: light sampling cannot see it, and the sample's weight
        // includes the lobe's probability, so the two add up to the whole.
        if (v.follow_delta_lobe()) v.continue_path(/*roulette=*/false, /*delta_only=*/true);
        return;
    }
    v.continue_path(/*roulette=*/false);
}

}  // namespace vitrail::render::integrators
