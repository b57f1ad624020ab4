#pragma once
// The optical constants of a two-metal alloy (or any two-phase mixture) from those of its
// components, through their complex permittivities eps = (n + i k)^2 (non-magnetic media):
//  - kLinear: eps = (1 - c) eps_1 + c eps_2, the linear mix of Virtuelium's Alloy material
//    (its AlloyBRDF; docs/materials.md, "alloy"), i.e. Wiener's upper bound for fields along
//    the phase boundaries;
//  - kBruggeman: the effective-medium approximation of Bruggeman 1935 ("Berechnung
//    verschiedener physikalischer Konstanten von heterogenen Substanzen", Ann. Phys. 416(7),
//    eq. for spherical inclusions), (1 - c)(eps_1 - eps)/(eps_1 + 2 eps) + c (eps_2 - eps)/(eps_2
//    + 2 eps) = 0, whose root 2 eps^2 - b eps - eps_1 eps_2 = 0 with b = (2 - 3c) eps_1 + (3c - 1)
//    eps_2 is taken on the branch Im eps >= 0 (closest to the linear mix when both qualify).
// n + i k = sqrt(eps) on the branch Im >= 0, Re >= 0.
#include <complex>

namespace vitrail::optics {

enum class PermittivityMix { kLinear, kBruggeman };

// c in [0, 1]: the fraction of metal 2. Returns n + i k of the mixture.
std::complex<double> mix_optical_constants(std::complex<double> nk1, std::complex<double> nk2, double c,
                                           PermittivityMix mix);

}  // namespace vitrail::optics
