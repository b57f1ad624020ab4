#pragma once
// Reflectance and transmittance of a stack of plane layers between two media (thin films:
// iridescent corrosion layers on glass, oxide films on metals, varnishes, the chitin/air stack
// of a beetle's wing), per polarisation, at one wavelength.
//
// Coherent layers: the characteristic-matrix (transfer-matrix) method, Born & Wolf, "Principles
// of Optics", 7th ed., §1.6.2 eqs. 26-31 and §1.6.4 eqs. 52-57 (Macleod, "Thin-Film Optical
// Filters", 4th ed., §2.2, eqs. 2.57-2.62 for the tilted admittances). With the time factor
// e^{-i w t} and complex indices N = n + i k (k >= 0, the convention of fresnel.h), the
// invariant s = n_0 sin(theta_0), q_j = N_j cos(theta_j) = sqrt(N_j^2 - s^2) (the root with
// Im q >= 0, so that a wave decays or is evanescent in the direction of travel), the phase
// thickness delta_j = 2 pi q_j d_j / lambda and the admittances eta_j = q_j (s, TE) and
// eta_j = N_j^2 / q_j (p, TM),
//   M = prod_j [[cos delta_j, -i sin delta_j / eta_j], [-i eta_j sin delta_j, cos delta_j]],
//   [B, C] = M [1, eta_sub],  r = (eta_0 B - C) / (eta_0 B + C),
//   R = |r|^2,  T = 4 Re(eta_0) Re(eta_sub) / |eta_0 B + C|^2.
// Incoherent (thick) layers: intensities instead of amplitudes (Katsidis & Siapkas 2002,
// "General transfer-matrix method for optical multilayer systems with coherent, partially
// coherent, and incoherent interference", Applied Optics 41(19), §2.B): the coherent groups
// between thick layers are solved from both sides and combined with the thick layers' single-
// pass attenuation a = exp(-4 pi Im(q) d / lambda) by the geometric series
//   R = R_f + T_f T_b R_below a^2 / (1 - R_b R_below a^2),  T = T_f T_below a / (1 - R_b R_below a^2).
// A thick layer's index enters the Fresnel coefficients as if it were lossless at its faces
// (Re(eta) in T; the usual approximation for weakly absorbing thick layers).
// A single coherent layer at normal incidence reduces to Airy's formula, a quarter-wave layer
// (n1 d = lambda / 4) to R = ((n0 n2 - n1^2) / (n0 n2 + n1^2))^2 (tests/optics/thin_film_test.cpp).
// Double precision; no allocation for stacks of up to kMaxLayers layers.
// docs/materials.md, "layered".
#include <complex>
#include <span>

namespace vitrail::optics {

struct FilmLayer {
    std::complex<double> n{1.0, 0.0};  // n + i k at the wavelength
    double thickness_m = 0.0;
    bool coherent = true;
};

struct StackRT {
    double rs = 0, rp = 0;  // power reflectances (s, p)
    double ts = 0, tp = 0;  // power transmittances into the bottom medium (s, p)
    double r() const { return 0.5 * (rs + rp); }
    double t() const { return 0.5 * (ts + tp); }
};

inline constexpr int kMaxFilmLayers = 32;

// Light arriving from the top medium (real index n_top > 0) at cos_theta in (0, 1], through
// `layers` (listed from the top down) into the bottom medium n_bottom (semi-infinite; absorbing
// if Im > 0, then T is the power entering it). lambda in nm. At most kMaxFilmLayers layers.
StackRT film_stack_rt(double cos_theta, double n_top, std::span<const FilmLayer> layers, std::complex<double> n_bottom,
                      double lambda_nm);

}  // namespace vitrail::optics
