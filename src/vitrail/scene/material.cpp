#include "vitrail/scene/material.h"

namespace vitrail::scene {

// The defaults of an opaque surface that bounds no medium.
void MaterialModel::glass_rt(float, const SampledWavelengths&, Vec2f, SampledSpectrum* r, SampledSpectrum* t) const {
    *r = *t = SampledSpectrum(0.0f);
}
SampledSpectrum MaterialModel::shadow_transmittance(float, const SampledWavelengths&, Vec2f) const {
    return SampledSpectrum(0.0f);
}
float MaterialModel::pass_through_probability(float, const SampledWavelengths&, Vec2f) const { return 0.0f; }
SampledSpectrum MaterialModel::medium_transmittance(float, const SampledWavelengths&) const {
    return SampledSpectrum(1.0f);
}

}  // namespace vitrail::scene
