#pragma once
// A thin glass pane modelled as one surface (a window quarry, a stained-glass piece): specular
// reflection R(lambda, theta) and straight-through transmission T(lambda, theta). The
// transmitted ray continues undeviated, wi = -wo, with no lateral offset (the pane is thin
// compared with the scene). Both lobes are delta lobes (bsdf.h: f = F / |cos|, pdf = lobe
// probability). No 1/eta^2 scaling: the ray leaves into the same medium it came from. Local
// shading frame; either side may face wo. R and T come from one of:
//  - the thin-slab model (thin_slab.h: two interfaces, Beer-Lambert absorption, all internal
//    reflections summed) of a pane of n + i k, with k from the ior or given at the path's
//    wavelengths (a transmittance map's texel, docs/materials.md);
//  - fixed spectra, the same at every angle (the scene format's legacy thin glass).
// The renderer's "thin_glass" material (scene/materials/thin_glass.cpp) runs this class.
//
// Lobe choice (lobe_probabilities()): reflect with probability max_i R_i and pass through with
// max_i T_i over the path's live wavelengths (a terminated secondary wavelength, pdf 0, does not
// count), and end the path (absorption) with the rest; normalised in the rare case
// max R + max T > 1 (dispersion: the maxima at different wavelengths). Unbiased (every lobe with
// F_i > 0 has p > 0), no wavelength's weight F_i / p exceeds 1 (max R + max T at most), and an
// absorbed path ends here. Choosing by the normalised averages instead gives weights up to
// T_i (mean R + mean T) / mean T (docs/optics.md, "BSDFs").
//
// | parameter   | type               | unit | default | meaning                                     |
// |-------------|--------------------|------|---------|---------------------------------------------|
// | ior         | const ComplexIor*  | -    | -       | n(lambda) + i k(lambda) of the glass        |
// | k           | SampledSpectrum    | -    | ior's k | extinction at the path's wavelengths        |
// | thickness_m | float > 0          | m    | 0.003   | pane thickness (absorption path d/cos t)    |
// | n_outside   | float > 0          | -    | 1       | index of the medium on both sides           |
// | r, t        | SampledSpectrum    | -    | -       | fixed R and T (legacy; R + T <= 1)          |
#include <string>

#include "vitrail/optics/bsdf.h"
#include "vitrail/optics/ior.h"

namespace vitrail::optics {

class ThinGlassBsdf {
public:
    // A pane of ior's n + i k, thickness_m thick, between two media of index n_outside.
    ThinGlassBsdf(const ComplexIor* ior, float thickness_m = 0.003f, float n_outside = 1.0f)
        : m_ior(ior), m_thickness_m(thickness_m), m_n_outside(n_outside) {}
    // The same pane with extinction k at the path's wavelengths instead of the ior's.
    ThinGlassBsdf(const ComplexIor* ior, const SampledSpectrum& k, float thickness_m, float n_outside = 1.0f)
        : m_ior(ior), m_thickness_m(thickness_m), m_n_outside(n_outside), m_k(k), m_k_given(true) {}
    // A sheet with R and T fixed at every angle, at the path's wavelengths.
    static ThinGlassBsdf fixed(const SampledSpectrum& r, const SampledSpectrum& t) {
        ThinGlassBsdf b(nullptr);
        b.m_r = r;
        b.m_t = t;
        return b;
    }

    uint8_t flags() const { return kBsdfReflection | kBsdfTransmission | kBsdfSpecular; }
    // R and T at |cos theta| of the incident direction.
    void reflectance_transmittance(float abs_cos_theta, const SampledWavelengths& lambdas, SampledSpectrum* r,
                                   SampledSpectrum* t) const;
    // The fraction of light a shadow ray through the pane keeps (T).
    SampledSpectrum shadow_transmittance(float abs_cos_theta, const SampledWavelengths& lambdas) const;
    // The lobe probabilities for R and T (header comment); 1 - pr - pt ends the path.
    static void lobe_probabilities(const SampledSpectrum& r, const SampledSpectrum& t,
                                   const SampledWavelengths& lambdas, float* pr, float* pt);
    // The probability that sample() passes straight through at |cos theta|.
    float pass_through_probability(float abs_cos_theta, const SampledWavelengths& lambdas) const;

    // Delta lobes only: eval and pdf are 0.
    SampledSpectrum eval(Vec3f, Vec3f, const SampledWavelengths&) const { return SampledSpectrum(0.0f); }
    float pdf(Vec3f, Vec3f, const SampledWavelengths&) const { return 0.0f; }
    // An invalid sample (pdf 0) when the path is absorbed.
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u2, const SampledWavelengths& lambdas) const;

    float thickness_m() const { return m_thickness_m; }
    std::string to_string() const;

private:
    const ComplexIor* m_ior;  // nullptr: fixed R and T
    float m_thickness_m;
    float m_n_outside;
    SampledSpectrum m_k{0.0f};
    bool m_k_given = false;
    SampledSpectrum m_r{0.0f}, m_t{0.0f};  // fixed R and T
};

}  // namespace vitrail::optics
