#pragma once
// Light exposure over time at sensors (docs/light-analysis.md). Set up once per scene and
// sensor set: the daylight coefficients of every sensor (analysis/sensor_tracer.h, transport
// mode: per sky patch and 10 nm bin, split into light that arrives straight and light that
// scattered first; Tregenza & Waters 1983, Lighting Res. Technol. 15(2):65-71). An hour then
// costs, per sensor, a weighted sum over the patches plus a few shadow rays toward the sun:
//   E = sum_p Lbar_p . (D_p + S_p)                       the sky, Lbar_p its patch-mean radiance
//     + sum_v beta_v f_v cos_v E_bn T_panes,v            the sun's light after scattering: one
//                                                        shadow ray from each kept path vertex v
//     + cos(theta_sun) E_bn . T_panes                    the sun's beam, by shadow rays
// (the dot products over wavelength bins, weighted by 683 V(lambda) or the 300-400 nm band).
#include <cstdint>
#include <string>
#include <vector>

#include "vitrail/analysis/sensor_tracer.h"
#include "vitrail/analysis/sky_patches.h"

namespace vitrail::analysis {

struct ExposureSettings {
    int samples = 4096;         // transport paths per sensor
    int patch_subdivision = 1;  // Tregenza (1) or Reinhart MF:m
    int sun_rays = 8;           // shadow rays over the sun's disk per sensor and hour (its beam)
    int sun_paths = 1024;       // transport paths whose scattering vertices see the sun each hour
    int threads = 0;
};

class DaylightCoefficients {
public:
    DaylightCoefficients(const scene::Scene& scene, const std::vector<scene::Sensor>& sensors,
                         const ExposureSettings& settings);
    // The readings for the scene's current sun and sky (scene::Scene::set_sun_time).
    // Sensors in parallel; the result does not depend on the thread count.
    std::vector<Reading> evaluate(const scene::Scene& scene) const;
    uint64_t setup_rays() const { return m_setup_rays; }
    const SkyPatches& patches() const { return m_patches; }

private:
    SensorTracer m_tracer;
    std::vector<scene::Sensor> m_sensors;
    ExposureSettings m_settings;
    SkyPatches m_patches;
    TransportBins m_bins;
    std::vector<SkyTransport> m_transport;
    uint64_t m_setup_rays = 0;
};

// Sums over a series of readings at a constant step (rectangle rule over [start, end)).
struct ExposureSummary {
    double lux_hours = 0;
    double uv_dose_J_m2 = 0;
    double uv_per_lumen_uW_lm = 0;  // sum E_uv / sum E_v, 1e6 uW/W
    double hours_above_50_lux = 0;
    double hours_above_200_lux = 0;
    double max_illuminance_lux = 0;
};
ExposureSummary summarize(const std::vector<Reading>& series, double step_s);

}  // namespace vitrail::analysis
