#include "vitrail/optics/kubelka_munk.h"

#include <cmath>
#include <limits>

#include "vitrail/optics/fresnel.h"

namespace vitrail::optics {

double km_r_infinity(double k, double s) {
    if (s <= 0.0) return k > 0.0 ? 0.0 : 1.0;
    const double q = k / s;
    // 1 + q - sqrt(q^2 + 2q) = 1 / (1 + q + sqrt(q^2 + 2q)): the second form has no cancellation.
    return 1.0 / (1.0 + q + std::sqrt(q * q + 2.0 * q));
}

double km_layer_reflectance(double k, double s, double x_m, double r_g) {
    if (std::isinf(x_m)) return km_r_infinity(k, s);
    if (x_m <= 0.0) return r_g;
    if (s <= 0.0) return r_g * std::exp(-2.0 * k * x_m);
    const double sx = s * x_m;
    if (k <= 0.0) return (r_g + sx * (1.0 - r_g)) / (1.0 + sx * (1.0 - r_g));
    const double a = 1.0 + k / s;
    const double b = std::sqrt(a * a - 1.0);
    const double bsx = b * sx;
    // b coth(b S x); for a large argument coth = 1 (and the R_g terms stop mattering).
    const double bcoth = bsx > 20.0 ? b : b / std::tanh(bsx);
    return (1.0 - r_g * (a - bcoth)) / (a - r_g + bcoth);
}

double km_layer_transmittance(double k, double s, double x_m) {
    if (std::isinf(x_m)) return 0.0;
    if (x_m <= 0.0) return 1.0;
    if (s <= 0.0) return std::exp(-2.0 * k * x_m);
    const double sx = s * x_m;
    if (k <= 0.0) return 1.0 / (1.0 + sx);
    const double a = 1.0 + k / s;
    const double b = std::sqrt(a * a - 1.0);
    const double bsx = b * sx;
    if (bsx > 700.0) return 0.0;
    return b / (a * std::sinh(bsx) + b * std::cosh(bsx));
}

SaundersonCoefficients saunderson_from_ior(double n) {
    SaundersonCoefficients c;
    c.k1 = (n - 1.0) * (n - 1.0) / ((n + 1.0) * (n + 1.0));
    // Internal: from the binder (n) towards air (1), relative index 1/n; midpoint rule in
    // mu = cos^2 theta, where 2 cos sin dtheta = d(sin^2) = d(1 - mu2).
    const int steps = 4096;
    double sum = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double s2 = (i + 0.5) / steps;  // sin^2 theta, uniform
        const double cos_i = std::sqrt(1.0 - s2);
        sum += fresnel_exact(cos_i, n, std::complex<double>(1.0, 0.0)).r();
    }
    c.k2 = sum / steps;
    return c;
}

}  // namespace vitrail::optics
