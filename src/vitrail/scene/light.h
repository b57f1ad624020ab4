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

#include "vitrail/color/rgb_to_spectrum.h"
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

// Radiance from infinitely far away: a constant background, the clear sky (sun/sky.h),
// importance-sampled over 64 x 32 equal-solid-angle cells of the upper hemisphere with an
// alias table (O(1) per sample), or a latitude-longitude image (W x H linear sRGB texels, each
// upsampled to an illuminant spectrum as color::rgb_illuminant does), importance-sampled by
// texel with pdf p_texel W H / (2π² sin θ). Image mapping: texel column u = x / W is the
// azimuth φ = atan2(d_y, d_x) = 2π(½ - u) (the centre column looks toward +x, φ grows to the
// left as seen from inside), row v = y / H the polar angle θ = π v from +z (docs/scene-format.md).
struct EnvironmentLight {
    bool present = false;
    bool is_sky = false;
    bool is_image = false;
    // "visibility": "camera_only": only rays from the camera that escape see it (a backdrop):
    // it lights nothing, is never sampled, emits no photons (docs/scene-format.md, "visibility").
    bool camera_only = false;
    DenseSpectrum radiance{0.0f};  // constant background, W m^-2 sr^-1 nm^-1 (image: its mean)
    sun::SkyModel sky;             // when is_sky

    void set_constant(const DenseSpectrum& r);
    void set_sky(const sun::SkyModel& s);
    // rgb: width x height x 3 linear sRGB values (row 0 at the zenith), times scale.
    void set_image(int width, int height, const std::vector<float>& rgb, float scale);

    template <int N>
    spectral::SampledSpectrumN<N> eval(Vec3f dir, const spectral::SampledWavelengthsN<N>& w) const {
        if (is_sky) return sky.radiance(dir, w);
        if (is_image) {
            const ImageTexel& t = m_texels[texel_of(dir)];
            spectral::SampledSpectrumN<N> r;
            for (int i = 0; i < N; ++i) r[i] = t.scale * t.poly(w.lambda[i]) * m_white(w.lambda[i]);
            return r;
        }
        return radiance.sample(w);
    }
    // A direction and its solid-angle pdf.
    Vec3f sample(float u_cell, float u1, float u2, float* pdf) const;
    float pdf(Vec3f dir) const;
    // Illuminance a horizontal surface receives from it (lux), for the film's scale.
    double horizontal_illuminance_lux() const;

private:
    struct ImageTexel {
        color::SigmoidPolynomial poly;
        float scale = 0;
    };
    uint32_t texel_of(Vec3f dir) const;
    static constexpr int kPhi = 64, kZ = 32;
    AliasTable m_cells;  // sky only; image: by texel
    int m_width = 0, m_height = 0;
    std::vector<ImageTexel> m_texels;
    DenseSpectrum m_white{0.0f};  // rgb_illuminant's white (D65, relative luminance 1)
};

// Lights with no surface, located in the scene (docs/scene-format.md, "lights"):
//  - PointLight: a point of spectral intensity I(λ) in W sr^-1 nm^-1, isotropic, or a spot: I
//    inside a cone of half-angle θ_o about its axis, falling smoothly to 0 from θ_i to θ_o
//    (I · s((cos θ - cos θ_o) / (cos θ_i - cos θ_o)), s the smoothstep 3t² - 2t³, as pbrt-v4's
//    SpotLight: Pharr, Jakob & Humphreys, "Physically Based Rendering", 4th ed., §12.2.2).
//    Irradiance at distance r: E = I cos θ / r².
//  - BeamLight: a parallel beam (Virtuelium's Directionnal) of spectral irradiance E(λ) in
//    W m^-2 nm^-1 on a surface normal to it, made of the lines along `direction` through the
//    rectangle corner + a u + b v (a, b in [0,1]); it lights only what lies downstream of it.
// Both are delta lights: next-event estimation without MIS, never hit by a ray.
struct PointLight {
    Vec3f position{0, 0, 0};
    DenseSpectrum intensity{0.0f};  // W sr^-1 nm^-1
    bool spot = false;
    Vec3f axis{0, 0, -1};                    // spot: unit, the direction it shines toward
    float cos_outer = -1.0f, cos_inner = -1.0f;  // spot: cos θ_o < cos θ_i (θ_i = θ_o: a sharp edge)
    // A one-sided Lambertian point (Virtuelium's Surface source): I cos θ about `axis` on its
    // side, 0 behind; kept as a spot of half-angle 90 degrees (cos_outer 0) whose factor is cos θ.
    bool lambertian = false;
    // The spot's factor in [0,1] for a unit direction from the light (1 for a point light).
    float falloff(Vec3f dir) const {
        if (!spot) return 1.0f;
        const float c = dot(dir, axis);
        if (lambertian) return c > 0 ? c : 0.0f;
        if (c <= cos_outer) return 0.0f;
        if (c >= cos_inner) return 1.0f;
        const float t = (c - cos_outer) / (cos_inner - cos_outer);
        return t * t * (3.0f - 2.0f * t);
    }
    // Solid angle of the directions it emits into: 4π, or the spot's cone 2π(1 - cos θ_o).
    float emit_solid_angle() const { return spot ? 2.0f * kPi * (1.0f - cos_outer) : 4.0f * kPi; }
    // Power per unit intensity, the integral of falloff over the sphere: π for a Lambertian point
    // (a spot's soft edge counted as full: its solid angle).
    float power_per_intensity() const { return lambertian ? kPi : emit_solid_angle(); }
};

struct BeamLight {
    Vec3f corner{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0};
    Vec3f direction{0, 0, -1};       // unit, the way the light travels
    DenseSpectrum irradiance{0.0f};  // W m^-2 nm^-1, normal incidence
    // Derived by prepare():
    Vec3f normal;               // unit u x v
    float cross_section = 0;    // m^2: |u x v| |normal · direction|
    // Validates (a non-degenerate rectangle not parallel to the beam); "" or what is wrong.
    const char* prepare();
    // True when the line through p along the beam crosses the rectangle upstream of p, with
    // the distance from p back to it.
    bool reaches(Vec3f p, float* dist) const;
};

struct LocalLights {
    std::vector<PointLight> points;  // point lights and spots
    std::vector<BeamLight> beams;
    bool empty() const { return points.empty() && beams.empty(); }
    // The brightest luminance (cd/m^2) a white Lambertian surface gets from one of them, a point
    // light taken at a distance of half the scene's diagonal: for the film's fixed-point scale.
    double reference_luminance(const Bounds3f& bounds) const;
    // The spectrum of the most powerful of them (nullptr: none): --white-balance auto.
    const DenseSpectrum* dominant() const;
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
