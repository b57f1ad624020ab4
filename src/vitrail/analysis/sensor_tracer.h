#pragma once
// Sensor rays (docs/light-analysis.md): the irradiance a small plane facing n at p receives,
// E(lambda) = Int L(p, w, lambda) cos(theta) dw over the hemisphere, estimated by paths that
// start at the sensor: the sensor vertex samples every light with the integrators' light
// sampler (render/lights/light_sampler.h: suns, emitters, the sky through window portals) and
// a cosine-weighted direction (pdf cos/pi), combined by the power heuristic (Veach 1997,
// eq. 9.13); the path then goes on as the path integrator's does (next-event estimation, MIS,
// Russian roulette) for the indirect light. From E(lambda):
//   illuminance   E_v  = 683 lm/W Int E(lambda) V(lambda) dlambda        (lux, CIE 1931 ybar)
//   UV irradiance E_uv = Int_{300}^{400} E(lambda) dlambda               (W/m^2)
// Wavelengths: hero wavelengths (Wilkie et al. 2014) uniform over the union of the render
// range and 300-400 nm (sensor_wavelengths(): 300-830 nm by default), stratified over a
// sensor's samples.
//
// Deterministic: sample i of sensor k uses the random stream (seed, k, i) only, samples are
// summed in blocks of a fixed size and the blocks in order, so the readings are bit-identical
// whatever the thread count. Sensors are traced on the whole scene (not through the domain
// decomposition's backend).
//
// The transport mode (measure_transport) gives instead, per sky patch (analysis/sky_patches.h)
// and 10 nm wavelength bin, the irradiance the sensor gets from that patch at unit radiance,
// split into what arrives straight (through pass-through glass only) and after scattering: the
// daylight coefficients that make an hour of analysis/exposure.h a weighted sum.
#include <cstdint>
#include <vector>

#include "vitrail/analysis/sky_patches.h"
#include "vitrail/scene/scene.h"

namespace vitrail::analysis {

inline constexpr float kUvMinNm = 300.0f, kUvMaxNm = 400.0f;
// The render range widened to cover 300-400 nm.
spectral::WavelengthRange sensor_wavelengths(const spectral::WavelengthRange& render);

struct Reading {
    double illuminance_lux = 0;
    double uv_irradiance_W_m2 = 0;
};

struct SensorSettings {
    int samples = 1024;  // paths per sensor
    int threads = 0;     // 0: all cores
    uint64_t seed = 0;
    int max_depth = 8;  // scattering vertices after the sensor's
    int rr_start_depth = 3;
};
// The scene's seed and depths, `samples` paths.
SensorSettings sensor_settings(const scene::Scene& scene, int samples, int threads);

// Wavelength bins of the transport mode: 10 nm wide over sensor_wavelengths().
struct TransportBins {
    float min_nm = 300.0f;
    int count = 53;
    static constexpr float kWidthNm = 10.0f;
    explicit TransportBins(const spectral::WavelengthRange& r);
    int bin(float lambda_nm) const;
    float center(int b) const { return min_nm + (b + 0.5f) * kWidthNm; }
};

// A scattering vertex of a transport path, kept so that the sun's light reflected there toward
// the sensor can be found for any sun direction by one shadow ray (SensorTracer::sun_at_vertex).
struct SunVertex {
    Vec3f p;    // the vertex (shadow rays leave it offset to the side they go to)
    Frame frame;
    Vec3f ng;  // geometric normal on that side
    Vec3f wo;  // toward the sensor, local
    Vec2f uv;
    uint32_t material = 0;
    bool front = true;
    spectral::SampledSpectrum beta;  // throughput from the sensor, times 1 / (paths kept)
    spectral::SampledWavelengths w;
};

// Per sensor: direct[p * bins + b] and scattered[...]: Int over bin b of the irradiance
// (W m^-2 per W m^-2 sr^-1 nm^-1 of patch p's radiance); the scattering vertices of its first
// sun_paths paths.
struct SkyTransport {
    std::vector<float> direct, scattered;
    std::vector<SunVertex> sun_vertices;
};

class SensorTracer {
public:
    SensorTracer(const scene::Scene& scene, const SensorSettings& settings);
    const scene::Scene& scene() const { return m_scene; }
    const SensorSettings& settings() const { return m_settings; }
    spectral::WavelengthRange range() const { return m_range; }

    // The reading at p facing n from `samples` paths of stream key `key` (sequential).
    Reading measure(Vec3f p, Vec3f n, uint64_t key, int samples, uint64_t* rays = nullptr) const;
    // Daylight coefficients at p facing n (sequential; suns, emitters and sky radiance ignored).
    SkyTransport measure_transport(Vec3f p, Vec3f n, uint64_t key, int samples, const SkyPatches& patches,
                                   int sun_paths, uint64_t* rays = nullptr) const;
    // What a kept vertex adds to the sensor from a sun of normal irradiance E (W m^-2 nm^-1)
    // in direction to_sun: beta f cos E T_panes at its wavelengths, as a reading.
    Reading sun_at_vertex(const SunVertex& v, Vec3f to_sun, const spectral::DenseSpectrum& E,
                          uint64_t* rays = nullptr) const;
    // The spectral transmittance, at the wavelengths w, of the straight segment from p along
    // dir to the sky: 0 when an opaque surface blocks it, the product of the panes' otherwise.
    spectral::SampledSpectrum transmittance_to_sky(Vec3f p, Vec3f dir, const spectral::SampledWavelengths& w,
                                                   uint64_t* rays = nullptr) const;

    // One path and what it adds to (internal: measure_sensors runs them in blocks).
    struct Path;
    void trace(Path& path) const;

private:
    const scene::Scene& m_scene;
    SensorSettings m_settings;
    spectral::WavelengthRange m_range;
};

// Every sensor's reading (in parallel over sensors and blocks of samples). rays: out, the
// number of rays traced.
std::vector<Reading> measure_sensors(const scene::Scene& scene, const std::vector<scene::Sensor>& sensors,
                                     const SensorSettings& settings, uint64_t* rays = nullptr);

}  // namespace vitrail::analysis
