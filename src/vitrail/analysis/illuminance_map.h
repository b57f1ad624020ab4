#pragma once
// The illuminance map of a view (docs/light-analysis.md): per pixel, the irradiance on the
// surface the camera sees through the pixel's centre, measured by sensor rays
// (analysis/sensor_tracer.h) on the side facing the camera: channel 0 the illuminance (lux),
// channel 1 the UV irradiance 300-400 nm (W/m^2); 0 where the view escapes to the sky.
// Deterministic (pixel i uses stream key 2^40 + i; rows in parallel).
#include <cstdint>

#include "vitrail/analysis/sensor_tracer.h"
#include "vitrail/core/image.h"

namespace vitrail::analysis {

ImageF illuminance_map(const scene::Scene& scene, const SensorSettings& settings, uint64_t* rays = nullptr);

}  // namespace vitrail::analysis
