#pragma once
// Light sources. All radiometric quantities are spectral and absolute:
//  - SunLight: a directional source (plane wave) of spectral irradiance E(λ) in W m^-2 nm^-1
//    on a surface normal to it, spread uniformly over a disk of angular diameter
//    angular_diameter (0.53° for the sun; 0 = an exact direction). Radiance of the disk:
//    L = E / Ω with Ω = 2π(1 − cos θ_half).
//  - Area lights: emissive triangles (Material::emission is their radiance).
//  - EnvironmentLight: radiance arriving from infinitely far in every direction (a constant
//    background, or the clear sky of sun/sky.h), seen in an interior through the Portals.
// How the integrators sample them: render/lights/light_sampler.h.
#include <cstdint>
#include <vector>

#include "vitrail/core/alias.h"
#include "vitrail/core/math.h"
#include "vitrail/spectral/spectrum.h"
#include "vitrail/sun/sky.h"

namespace vitrail::scene {

using spectral::DenseSpectrum;

struct SunLight {
    Vec3f to_sun{0, 0, 1};           // unit vector from the scene toward the sun
    DenseSpectrum irradiance{0.0f};  // W m^-2 nm^-1, normal incidence
    float half_angle_rad = 0.0f;
    // Derived by prepare():
    float cos_half = 1.0f;
    float solid_angle = 0.0f;  // sr (0 for an exact direction)
    Frame frame;

    void prepare() {
        to_sun = normalize(to_sun);
        frame = Frame(to_sun);
        cos_half = std::cos(half_angle_rad);
        solid_angle = half_angle_rad > 0 ? 2.0f * kPi * (1.0f - cos_half) : 0.0f;
        if (half_angle_rad > 0 && solid_angle <= 0) {  // float underflow of 1 - cos for tiny disks
            solid_angle = kPi * half_angle_rad * half_angle_rad;
        }
    }
    bool is_delta() const { return solid_angle == 0.0f; }
    // Uniform direction in the disk's cone (pdf 1/Ω).
    Vec3f sample_direction(float u1, float u2) const {
        if (is_delta()) return to_sun;
        const float cos_t = 1.0f - u1 * (1.0f - cos_half);
        const float sin_t = safe_sqrt(1.0f - cos_t * cos_t);
        const float phi = 2.0f * kPi * u2;
        return frame.to_world({sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t});
    }
    bool in_disk(Vec3f dir) const { return !is_delta() && dot(dir, to_sun) >= cos_half; }
};

struct EmissiveTriangle {
    uint32_t mesh = 0, prim = 0;
    float area = 0;
};

struct AreaLights {
    std::vector<EmissiveTriangle> triangles;
    std::vector<float> cdf;       // by power (area x max emission), normalised, cdf.back() == 1
    std::vector<float> pick_pdf;  // probability of each triangle
    double total_power = 0;       // sum of area x peak radiance
    size_t pick(float u) const;
    // Probability of picking a triangle of this area and peak radiance.
    float pick_pdf_of(float area, float peak_radiance) const {
        return total_power > 0 ? static_cast<float>(area * peak_radiance / total_power) : 0.0f;
    }
    bool empty() const { return triangles.empty(); }
};

// Radiance from infinitely far away: a constant background or the clear sky (sun/sky.h),
// importance-sampled over 64 x 32 equal-solid-angle cells of the upper hemisphere with an
// alias table (O(1) per sample).
struct EnvironmentLight {
    bool present = false;
    bool is_sky = false;
    DenseSpectrum radiance{0.0f};  // constant background, W m^-2 sr^-1 nm^-1
    sun::SkyModel sky;             // when is_sky

    void set_constant(const DenseSpectrum& r);
    void set_sky(const sun::SkyModel& s);

    template <int N>
    spectral::SampledSpectrumN<N> eval(Vec3f dir, const spectral::SampledWavelengthsN<N>& w) const {
        if (is_sky) return sky.radiance(dir, w);
        return radiance.sample(w);
    }
    // A direction and its solid-angle pdf.
    Vec3f sample(float u_cell, float u1, float u2, float* pdf) const;
    float pdf(Vec3f dir) const;
    // Illuminance a horizontal surface receives from it (lux), for the film's scale.
    double horizontal_illuminance_lux() const;

private:
    static constexpr int kPhi = 64, kZ = 32;
    AliasTable m_cells;  // sky only
};

// Window portals: the pass-through (glass) triangles through which sky light enters an
// interior. Next-event estimation samples the environment through them (area-weighted).
struct Portals {
    std::vector<EmissiveTriangle> triangles;  // mesh, prim, area
    AliasTable pick;                          // by area
    double total_area = 0;
    bool empty() const { return triangles.empty(); }
};

}  // namespace vitrail::scene
