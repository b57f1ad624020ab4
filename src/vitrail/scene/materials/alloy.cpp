// "alloy": a metal whose optical constants mix those of two metals by their permittivities
// (optics/alloy.h): linear, eps = (1 - c) eps_1 + c eps_2 (Virtuelium's Alloy), or Bruggeman's
// effective medium; resampled once at load on the dense 1 nm grid (spectral/spectrum.h), then
// the microfacet metal of anisotropic_conductor (smooth, isotropic or anisotropic GGX).
//
// | key             | type                                          | unit | default  | meaning                    |
// |-----------------|-----------------------------------------------|------|----------|----------------------------|
// | metals          | 2 objects {material or eta + k, fraction}     | -    | -        | fractions in [0, 1], sum 1 |
// | mixing          | "linear" or "bruggeman"                       | -    | linear   | permittivity mixing rule   |
// | roughness / alpha_x, alpha_y / ward_alpha_x, ward_alpha_y / rotation_deg | as anisotropic_conductor | | smooth | |
// docs/materials.md, "alloy".
#include <cmath>
#include <complex>
#include <vector>

#include <fmt/format.h>

#include "vitrail/optics/alloy.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/microfacet_conductor.h"
#include "vitrail/scene/materials/optical_constants.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene::materials {

MaterialModelPtr parse_alloy(JsonObject& m, const ParseContext& c) {
    std::vector<OpticalConstants> metals;
    std::vector<double> fractions;
    for_each_object(m, "metals", [&](JsonObject& o, size_t i) {
        if (i >= 2) m.fail("metals", "an alloy mixes exactly two metals");
        metals.push_back(parse_optical_constants_entry(o, c.base_dir, c.name, false));
        fractions.push_back(o.number_in("fraction", 0.0, 0.0, 1.0));
        if (!o.has("fraction")) o.fail("fraction", "each metal needs its \"fraction\"");
    });
    if (metals.size() != 2) m.fail("metals", "an alloy mixes exactly two metals");
    if (std::fabs(fractions[0] + fractions[1] - 1.0) > 1e-6)
        m.fail("metals", fmt::format("the fractions sum to {:g}, not 1", fractions[0] + fractions[1]));
    const std::string rule = m.string("mixing", "linear");
    if (rule != "linear" && rule != "bruggeman")
        m.fail("mixing", fmt::format("unknown mixing '{}' (linear, bruggeman)", rule));
    const optics::PermittivityMix mix =
        rule == "linear" ? optics::PermittivityMix::kLinear : optics::PermittivityMix::kBruggeman;
    const double f2 = fractions[1];
    const auto nk_at = [&](double l) {
        const auto& a = *metals[0];
        const auto& b = *metals[1];
        return optics::mix_optical_constants({a.n_spectrum().dense()(float(l)), a.k_spectrum().dense()(float(l))},
                                             {b.n_spectrum().dense()(float(l)), b.k_spectrum().dense()(float(l))}, f2,
                                             mix);
    };
    const auto dense_n = spectral::DenseSpectrum::from_function([&](double l) { return nk_at(l).real(); });
    const auto dense_k = spectral::DenseSpectrum::from_function([&](double l) { return nk_at(l).imag(); });
    // Valid where both components are.
    const float lo = std::max(metals[0]->n_spectrum().min_nm(), metals[1]->n_spectrum().min_nm());
    const float hi = std::min(metals[0]->n_spectrum().max_nm(), metals[1]->n_spectrum().max_nm());
    const std::string source = fmt::format("alloy of material '{}'", c.name);
    auto ior = std::make_shared<optics::ComplexIor>(optics::IorSpectrum(dense_n, lo, hi, source),
                                                    optics::IorSpectrum(dense_k, lo, hi, source), c.name);
    const Anisotropy a = parse_anisotropy(m);
    return std::make_shared<MicrofacetConductor>("alloy", ior.get(), ior, a.alpha_x, a.alpha_y, a.rotation_rad);
}

}  // namespace vitrail::scene::materials
