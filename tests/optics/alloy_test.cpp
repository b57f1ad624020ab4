// Permittivity mixing of two metals (optics/alloy.h): the end members, the linear rule, and
// Bruggeman's root satisfying its equation, symmetric in the components.
#include <gtest/gtest.h>

#include <complex>

#include "vitrail/optics/alloy.h"

namespace vitrail::optics {
namespace {

using C = std::complex<double>;

TEST(Alloy, EndMembersAndLinearRule) {
    const C gold(0.27, 2.95), silver(0.06, 3.6);
    for (const PermittivityMix mix : {PermittivityMix::kLinear, PermittivityMix::kBruggeman}) {
        EXPECT_NEAR(std::abs(mix_optical_constants(gold, silver, 0.0, mix) - gold), 0.0, 1e-12);
        EXPECT_NEAR(std::abs(mix_optical_constants(gold, silver, 1.0, mix) - silver), 0.0, 1e-12);
        EXPECT_NEAR(std::abs(mix_optical_constants(gold, gold, 0.4, mix) - gold), 0.0, 1e-12);
    }
    const C nk = mix_optical_constants(gold, silver, 0.3, PermittivityMix::kLinear);
    EXPECT_NEAR(std::abs(nk * nk - (0.7 * gold * gold + 0.3 * silver * silver)), 0.0, 1e-12);
    EXPECT_GE(nk.real(), 0.0);
    EXPECT_GE(nk.imag(), 0.0);
}

TEST(Alloy, BruggemanSolvesItsEquationSymmetrically) {
    const C copper(0.27, 2.6), zinc(1.1, 5.5), glass(1.5, 0.0);
    for (const C other : {zinc, glass}) {
        for (const double c : {0.1, 0.35, 0.5, 0.8}) {
            const C nk = mix_optical_constants(copper, other, c, PermittivityMix::kBruggeman);
            const C e = nk * nk, e1 = copper * copper, e2 = other * other;
            const C residual = (1 - c) * (e1 - e) / (e1 + 2.0 * e) + c * (e2 - e) / (e2 + 2.0 * e);
            EXPECT_LT(std::abs(residual), 1e-10) << c;
            EXPECT_GE(nk.imag(), 0.0);
            const C swapped = mix_optical_constants(other, copper, 1 - c, PermittivityMix::kBruggeman);
            EXPECT_NEAR(std::abs(swapped - nk), 0.0, 1e-10);
        }
    }
}

}  // namespace
}  // namespace vitrail::optics
