#include "vitrail/optics/alloy.h"

#include <cmath>

namespace vitrail::optics {

std::complex<double> mix_optical_constants(std::complex<double> nk1, std::complex<double> nk2, double c,
                                           PermittivityMix mix) {
    using C = std::complex<double>;
    const C e1 = nk1 * nk1, e2 = nk2 * nk2;
    const C linear = (1.0 - c) * e1 + c * e2;
    C eps = linear;
    if (mix == PermittivityMix::kBruggeman) {
        const C b = (2.0 - 3.0 * c) * e1 + (3.0 * c - 1.0) * e2;
        const C d = std::sqrt(b * b + 8.0 * e1 * e2);
        const C r1 = (b + d) / 4.0, r2 = (b - d) / 4.0;
        const bool ok1 = r1.imag() >= -1e-12, ok2 = r2.imag() >= -1e-12;
        if (ok1 && ok2) {
            eps = std::abs(r1 - linear) <= std::abs(r2 - linear) ? r1 : r2;
        } else {
            eps = ok1 ? r1 : r2;
        }
    }
    C nk = std::sqrt(eps);
    if (nk.imag() < 0.0) nk = -nk;
    return {std::fabs(nk.real()), std::max(0.0, nk.imag())};
}

}  // namespace vitrail::optics
