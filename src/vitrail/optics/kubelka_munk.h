#pragma once
// Kubelka-Munk two-flux theory of a scattering and absorbing layer (paint, pigment in a binder,
// polychromy on stone): diffuse light in a layer with absorption coefficient K and scattering
// coefficient S (both per metre, SI; only the products K x, S x with the thickness x matter).
//  - reflectance of an infinitely thick layer (Kubelka & Munk 1931; Kubelka 1948, "New
//    Contributions to the Optics of Intensely Light-Scattering Materials. Part I", JOSA 38(5),
//    eq. 5b): R_inf = 1 + K/S - sqrt((K/S)^2 + 2 K/S);
//  - a layer of thickness x over a background of reflectance R_g, in Kubelka's hyperbolic form
//    (Kubelka 1948 eq. 9 with a = (S + K)/S, b = sqrt(a^2 - 1)):
//      R = (1 - R_g (a - b coth(b S x))) / (a - R_g + b coth(b S x)),
//    and the layer's own diffuse transmittance (over black, eq. 11): T = b / (a sinh(bSx) + b cosh(bSx));
//    the exponential form of the task (R_inf and e^{Sx(1/R_inf - R_inf)}) is the same function:
//    the test compares both;
//  - mixtures (Duncan 1940, "The colour of pigment mixtures", Proc. Phys. Soc. 52): K_mix =
//    sum_i c_i K_i, S_mix = sum_i c_i S_i;
//  - Saunderson's correction (Saunderson 1942, "Calculation of the Color of Pigmented
//    Plastics", JOSA 32(12), eq. 2) for the refractive surface of the binder:
//      R' = k1 + (1 - k1)(1 - k2) R / (1 - k2 R),
//    k1 the external specular reflectance at normal incidence, k2 the internal reflectance of
//    diffuse light (saunderson_from_ior computes both from the binder's index, k2 by the
//    hemispherical integral of the dielectric Fresnel reflectance from inside).
// The limits are handled exactly: S = 0 (a clear absorbing layer, R = R_g e^{-2Kx}) and K = 0
// (a white scatterer, R = (R_g + S x (1 - R_g)) / (1 + S x (1 - R_g))). Double precision.
// docs/materials.md, "pigment_layer".

namespace vitrail::optics {

// R_inf for K, S >= 0 (S = K = 0: 1; S = 0 < K: 0).
double km_r_infinity(double k, double s);
// Reflectance of a layer of thickness x_m (metres, may be +infinity) over a background of
// reflectance r_g in [0, 1].
double km_layer_reflectance(double k, double s, double x_m, double r_g);
// Diffuse transmittance of the layer (over a black background, one pass).
double km_layer_transmittance(double k, double s, double x_m);

struct SaundersonCoefficients {
    double k1 = 0.0;  // external specular reflectance (normal incidence)
    double k2 = 0.0;  // internal diffuse reflectance
};
// k1 = ((n - 1) / (n + 1))^2 and k2 = int_0^{pi/2} F_internal(theta) 2 cos sin dtheta for a
// binder of index n against air (Judd & Wyszecki's tables give k2 = 0.596 for n = 1.5).
SaundersonCoefficients saunderson_from_ior(double n);
// R' = k1 + (1 - k1)(1 - k2) R / (1 - k2 R).
inline double saunderson(double r, const SaundersonCoefficients& c) {
    return c.k1 + (1.0 - c.k1) * (1.0 - c.k2) * r / (1.0 - c.k2 * r);
}

}  // namespace vitrail::optics
