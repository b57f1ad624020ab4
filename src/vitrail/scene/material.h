#pragma once
// Materials of scene format v1 (docs/scene-format.md, docs/materials.md). A Material is the
// surface's scattering model (a MaterialModel: one subclass per JSON "type", each in its own
// file under scene/materials/, listed in scene/materials/registry.cpp) plus what every material
// may carry: a name and an emission. The hot path calls eval/sample/pdf once per vertex through
// one virtual call; the models are immutable and shared between copies of a Material.
// Adding a material: docs/architecture.md, "Adding a material".
//
// | type          | keys                                            | meaning                                  |
// |---------------|-------------------------------------------------|------------------------------------------|
// | diffuse       | reflectance (spectrum or texture)               | Lambertian (optics/lambertian.h)         |
// | rough_diffuse | reflectance, sigma_deg                          | Oren-Nayar 1994 qualitative model        |
// | thin_glass    | transmittance, reflectance (legacy); material,  | thin sheet: straight-through T, mirror R |
// |               | thickness_mm, transmittance_map (physical)      | (optics/thin_glass.h)                    |
// | conductor     | material or eta + k, roughness                  | metal, smooth or GGX (optics/conductor.h)|
// | dielectric    | material or ior, roughness                      | glass interface (optics/dielectric.h)    |
// | diffuse_transmission | transmittance, reflectance               | Lambertian sheet, both faces             |
// Any material may carry "emission" (a radiance spectrum, W m^-2 sr^-1 nm^-1): an area light.
//
// Sides. The kernels flip the shading frame so that wo.z > 0 on the side the ray arrives from
// (wo.z may still be <= 0 below a shading normal's horizon: one-sided models are black there).
// That is all a two-sided material needs; a dielectric also needs to know whether that side is
// the outside: pass front = (the ray hits the geometric front face, dot(wo_world, ng) > 0). The
// outside of a dielectric is the side its geometric normal points to. `front` defaults to true,
// so callers that never meet a dielectric need not change.
#include <memory>
#include <string>

#include "vitrail/geometry/accel.h"
#include "vitrail/optics/bsdf.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::scene {

using optics::BsdfSample;
using optics::TransportMode;
using spectral::DenseSpectrum;
using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

// The scattering side of one material type. Directions are in the local shading frame
// (optics/bsdf.h conventions); uv is the surface's texture coordinate, front and mode as in
// Material below. Only the first five functions are required; the defaults describe an opaque
// surface that bounds no medium.
class MaterialModel {
public:
    virtual ~MaterialModel() = default;

    // The scene-format "type" (also the registry's key, checked at parse time).
    virtual const char* type_name() const = 0;
    // True when the model has no non-delta lobe (the integrator skips light sampling).
    virtual bool is_specular() const = 0;
    // True when sample() can return a delta lobe (a mirror coat over a body, a blend with a
    // mirror): the direct integrator follows those lobes besides sampling the lights.
    virtual bool has_delta_lobe() const { return is_specular(); }
    virtual SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front,
                                 TransportMode mode) const = 0;
    virtual float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv, bool front) const = 0;
    virtual BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv, bool front,
                              TransportMode mode) const = 0;

    // The largest albedo over the wavelengths (Russian roulette, statistics).
    virtual float max_albedo() const { return 1.0f; }

    // Thin sheets that shadow rays cross (thin glass).
    virtual bool passes_shadow_rays() const { return false; }
    virtual void glass_rt(float abs_cos_theta, const SampledWavelengths& w, Vec2f uv, SampledSpectrum* r,
                          SampledSpectrum* t) const;
    virtual SampledSpectrum shadow_transmittance(float cos_theta, const SampledWavelengths& w, Vec2f uv) const;
    virtual float pass_through_probability(float cos_theta, const SampledWavelengths& w, Vec2f uv) const;

    // Interfaces that bound a medium (dielectrics): a transmitted path enters the medium (from
    // the front) or leaves it (from the back).
    virtual bool transmission_changes_medium() const { return false; }
    virtual bool has_interior() const { return false; }
    virtual SampledSpectrum medium_transmittance(float distance_m, const SampledWavelengths& w) const;

    // Thin sheets with a non-delta transmission lobe (diffuse_transmission): next-event
    // estimation samples the lights on both sides of the surface, not only the side wo is on.
    virtual bool transmits_diffusely() const { return false; }
};

using MaterialModelPtr = std::shared_ptr<const MaterialModel>;

// Models that code (not only JSON) builds: the defaults of imported meshes.
MaterialModelPtr make_diffuse(const DenseSpectrum& reflectance);
// A thin sheet with fixed T and R at every angle (R + T <= 1 is the caller's duty).
MaterialModelPtr make_thin_glass(const DenseSpectrum& transmittance, const DenseSpectrum& reflectance);

struct Material {
    std::string name;
    MaterialModelPtr model = make_diffuse(DenseSpectrum(0.5f));  // never null
    bool emissive = false;
    DenseSpectrum emission{0.0f};  // radiance of the front side, W m^-2 sr^-1 nm^-1
    bool two_sided_emission = false;
    // Which rays see it (key "visibility", geometry/accel.h): a camera_only material lights
    // nothing and is never sampled as a light; hidden_from_camera is unseen by camera paths.
    geometry::Visibility visibility = geometry::Visibility::All;

    // True when the material has no non-delta lobe (the integrator skips light sampling).
    bool is_specular() const { return model->is_specular(); }
    bool has_delta_lobe() const { return model->has_delta_lobe(); }
    // Thin surfaces shadow rays pass through (with shadow_transmittance()).
    bool passes_shadow_rays() const { return model->passes_shadow_rays(); }
    // The scene-format type: "diffuse", "thin_glass", ... (the model's own name, whatever the
    // order of the registry).
    const char* type_name() const { return model->type_name(); }
    // A transmitted path enters (front) or leaves (back) this material's medium: the kernels
    // track the medium a path is in across such surfaces (dielectrics; not thin sheets).
    bool transmission_changes_medium() const { return model->transmission_changes_medium(); }
    // Lights behind the surface reach it too (diffuse transmission): next-event estimation
    // samples both sides.
    bool transmits_diffusely() const { return model->transmits_diffusely(); }

    // uv: the surface's texture coordinates (for textured and mapped materials).
    // front: the ray arrives on the geometric front face (only dielectrics use it, see above).
    // mode: radiance (camera paths) or importance (light/photon paths; rough refraction differs).
    SampledSpectrum eval(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv = {}, bool front = true,
                         TransportMode mode = TransportMode::kRadiance) const {
        return model->eval(wo, wi, w, uv, front, mode);
    }
    float pdf(Vec3f wo, Vec3f wi, const SampledWavelengths& w, Vec2f uv = {}, bool front = true) const {
        return model->pdf(wo, wi, w, uv, front);
    }
    // A dispersive refraction sets optics::kBsdfDispersive in the sample's flags: the caller keeps
    // only the hero wavelength from then on (SampledWavelengths::terminate_secondary()).
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u, const SampledWavelengths& w, Vec2f uv = {}, bool front = true,
                      TransportMode mode = TransportMode::kRadiance) const {
        return model->sample(wo, u_lobe, u, w, uv, front, mode);
    }
    // Transmittance of a shadow ray crossing this surface with direction cosine cos_theta.
    SampledSpectrum shadow_transmittance(float cos_theta, const SampledWavelengths& w, Vec2f uv = {}) const {
        return model->shadow_transmittance(cos_theta, w, uv);
    }
    // Probability that sample() passes straight through (thin sheets; 0 for others).
    float pass_through_probability(float cos_theta, const SampledWavelengths& w, Vec2f uv = {}) const {
        return model->pass_through_probability(cos_theta, w, uv);
    }
    // The largest albedo over the wavelengths (for Russian roulette and statistics).
    float max_albedo() const { return model->max_albedo(); }

    // Dielectrics: the material has an absorbing inside (k > 0 somewhere).
    bool has_interior() const { return model->has_interior(); }
    // Beer-Lambert transmittance of a path of distance_m inside this material:
    // exp(-alpha(lambda) d), alpha = 4 pi k(lambda) / lambda (1 for all other materials).
    SampledSpectrum medium_transmittance(float distance_m, const SampledWavelengths& w) const {
        return model->medium_transmittance(distance_m, w);
    }
    // Reflectance and transmittance of a thin glass at |cos theta| and uv (0 for others).
    void glass_rt(float abs_cos_theta, const SampledWavelengths& w, Vec2f uv, SampledSpectrum* r,
                  SampledSpectrum* t) const {
        model->glass_rt(abs_cos_theta, w, uv, r, t);
    }
};

}  // namespace vitrail::scene
