// Thin-film stacks (optics/thin_film.h) against closed forms: the bare interface is Fresnel,
// Airy's single-film formula at oblique incidence (s and p, lossless and absorbing), the
// quarter-wave layer and the quarter-wave stack at normal incidence, energy conservation of
// lossless stacks, and incoherent thick layers (the geometric series, and the wavelength
// average of the coherent result).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "vitrail/core/math.h"
#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/thin_film.h"

namespace vitrail::optics {
namespace {

using C = std::complex<double>;

C q_of(C n, double s2) {
    C q = std::sqrt(n * n - s2);
    if (q.imag() < 0 || (q.imag() == 0 && q.real() < 0)) q = -q;
    return q;
}

// Airy: r = (r01 + r12 e^{2 i beta}) / (1 + r01 r12 e^{2 i beta}), beta = 2 pi q1 d / lambda
// (Born & Wolf §1.6.4 eq. 58, §13.4 for absorbing films), Fresnel amplitudes from the q's.
void airy(double cos0, double n0, C n1, double d_m, C n2, double lambda_nm, double* rs, double* rp) {
    const double s2 = n0 * n0 * (1 - cos0 * cos0);
    const C q0 = n0 * cos0, q1 = q_of(n1, s2), q2 = q_of(n2, s2);
    const C e = std::exp(C(0, 2) * (2 * kPiD / (lambda_nm * 1e-9)) * q1 * d_m);
    const C r01s = (q0 - q1) / (q0 + q1), r12s = (q1 - q2) / (q1 + q2);
    const C n0c = n0;
    const C r01p = (n1 * n1 * q0 - n0c * n0c * q1) / (n1 * n1 * q0 + n0c * n0c * q1);
    const C r12p = (n2 * n2 * q1 - n1 * n1 * q2) / (n2 * n2 * q1 + n1 * n1 * q2);
    *rs = std::norm((r01s + r12s * e) / (1.0 + r01s * r12s * e));
    *rp = std::norm((r01p + r12p * e) / (1.0 + r01p * r12p * e));
}

TEST(ThinFilm, NoLayerIsFresnel) {
    for (const C n2 : {C(1.5, 0), C(0.27, 2.8), C(1.2, 0.3)}) {
        for (const double c : {1.0, 0.8, 0.4, 0.05}) {
            const StackRT rt = film_stack_rt(c, 1.0, {}, n2, 550);
            const FresnelReflectance f = fresnel_exact(c, 1.0, n2);
            EXPECT_NEAR(rt.rs, f.rs, 1e-12);
            EXPECT_NEAR(rt.rp, f.rp, 1e-12);
            if (n2.imag() == 0) {
                EXPECT_NEAR(rt.r() + rt.t(), 1.0, 1e-12);
            }
        }
    }
    // Total internal reflection from glass to air.
    const StackRT tir = film_stack_rt(std::cos(0.8), 1.5, {}, C(1.0), 550);
    EXPECT_NEAR(tir.rs, 1.0, 1e-12);
    EXPECT_NEAR(tir.rp, 1.0, 1e-12);
    EXPECT_EQ(tir.t(), 0.0);
}

TEST(ThinFilm, SingleFilmMatchesAiry) {
    struct Case {
        C n1;
        double d_nm;
        C n2;
    };
    // A corrosion-like film on glass, a TiO2 film on glass, an absorbing film on gold-like metal.
    const std::vector<Case> cases = {{C(1.6, 0), 180, C(1.52, 0)},
                                     {C(2.4, 0), 95, C(1.5, 0)},
                                     {C(2.0, 0.4), 60, C(0.3, 3.0)},
                                     {C(1.33, 0), 1200, C(1.0, 0)}};
    for (const Case& k : cases) {
        const FilmLayer layer{k.n1, k.d_nm * 1e-9, true};
        for (const double lambda : {400.0, 523.0, 700.0}) {
            for (const double c : {1.0, 0.7, 0.3}) {
                double rs, rp;
                airy(c, 1.0, k.n1, k.d_nm * 1e-9, k.n2, lambda, &rs, &rp);
                const StackRT rt = film_stack_rt(c, 1.0, {&layer, 1}, k.n2, lambda);
                EXPECT_NEAR(rt.rs, rs, 1e-10) << k.d_nm << " " << lambda << " " << c;
                EXPECT_NEAR(rt.rp, rp, 1e-10) << k.d_nm << " " << lambda << " " << c;
                if (k.n1.imag() == 0 && k.n2.imag() == 0) {
                    EXPECT_NEAR(rt.rs + rt.ts, 1.0, 1e-10);
                    EXPECT_NEAR(rt.rp + rt.tp, 1.0, 1e-10);
                }
            }
        }
    }
}

TEST(ThinFilm, QuarterWaveLayerAtNormalIncidence) {
    // MgF2 on glass at its design wavelength: R = ((n0 n2 - n1^2) / (n0 n2 + n1^2))^2.
    const double n0 = 1.0, n1 = 1.38, n2 = 1.52, lambda = 550;
    const FilmLayer q{C(n1), lambda / (4 * n1) * 1e-9, true};
    const double expect = std::pow((n0 * n2 - n1 * n1) / (n0 * n2 + n1 * n1), 2);
    const StackRT rt = film_stack_rt(1.0, n0, {&q, 1}, C(n2), lambda);
    EXPECT_NEAR(rt.r(), expect, 1e-12);
    EXPECT_NEAR(rt.r(), 0.0126, 1e-4);  // the textbook 1.3 % of a single MgF2 layer
    // n1 = sqrt(n0 n2) is a perfect antireflection coating.
    const FilmLayer perfect{C(std::sqrt(n2)), lambda / (4 * std::sqrt(n2)) * 1e-9, true};
    EXPECT_NEAR(film_stack_rt(1.0, n0, {&perfect, 1}, C(n2), lambda).r(), 0.0, 1e-14);
    // A half-wave layer is absent at its wavelength.
    const FilmLayer half{C(n1), lambda / (2 * n1) * 1e-9, true};
    EXPECT_NEAR(film_stack_rt(1.0, n0, {&half, 1}, C(n2), lambda).r(), fresnel_exact(1.0, n0, C(n2)).r(), 1e-12);
}

TEST(ThinFilm, QuarterWaveStackAtNormalIncidence) {
    // (HL)^N H on a substrate: the admittance Y = (nH / nL)^{2N} nH^2 / ns, R = ((n0 - Y) / (n0 + Y))^2
    // (Macleod, "Thin-Film Optical Filters", §5.1, eq. 5.1 and the quarter-wave rule).
    const double n0 = 1.0, nh = 2.35, nl = 1.38, ns = 1.52, lambda = 600;
    for (int pairs = 0; pairs <= 6; ++pairs) {
        std::vector<FilmLayer> stack;
        for (int i = 0; i < pairs; ++i) {
            stack.push_back({C(nh), lambda / (4 * nh) * 1e-9, true});
            stack.push_back({C(nl), lambda / (4 * nl) * 1e-9, true});
        }
        stack.push_back({C(nh), lambda / (4 * nh) * 1e-9, true});
        const double y = std::pow(nh / nl, 2 * pairs) * nh * nh / ns;
        const double expect = std::pow((n0 - y) / (n0 + y), 2);
        const StackRT rt = film_stack_rt(1.0, n0, stack, C(ns), lambda);
        EXPECT_NEAR(rt.r(), expect, 1e-11) << pairs;
        EXPECT_NEAR(rt.r() + rt.t(), 1.0, 1e-11);
    }
    // The 6-pair mirror reflects > 99.8 %; far from the design wavelength it does not.
    std::vector<FilmLayer> mirror;
    for (int i = 0; i < 6; ++i) {
        mirror.push_back({C(nh), lambda / (4 * nh) * 1e-9, true});
        mirror.push_back({C(nl), lambda / (4 * nl) * 1e-9, true});
    }
    mirror.push_back({C(nh), lambda / (4 * nh) * 1e-9, true});
    EXPECT_GT(film_stack_rt(1.0, n0, mirror, C(ns), lambda).r(), 0.998);
    EXPECT_LT(film_stack_rt(1.0, n0, mirror, C(ns), 400).r(), 0.5);
}

TEST(ThinFilm, IncoherentThickSlabIsTheGeometricSeries) {
    // A lossless slab in air, incoherent: R = 2 R1 / (1 + R1) per polarisation.
    const C n(1.5);
    const FilmLayer slab{n, 3e-3, false};
    for (const double c : {1.0, 0.6, 0.2}) {
        const StackRT rt = film_stack_rt(c, 1.0, {&slab, 1}, C(1.0), 550);
        const FresnelReflectance f = fresnel_exact(c, 1.0, n);
        EXPECT_NEAR(rt.rs, 2 * f.rs / (1 + f.rs), 1e-12);
        EXPECT_NEAR(rt.rp, 2 * f.rp / (1 + f.rp), 1e-12);
        EXPECT_NEAR(rt.rs + rt.ts, 1.0, 1e-12);
    }
    // Absorbing (k = 1e-6 over 3 mm at normal incidence): a = exp(-4 pi k d / lambda).
    const C na(1.5, 1e-6);
    const FilmLayer absorbing{na, 3e-3, false};
    const double r1 = fresnel_exact(1.0, 1.0, C(1.5)).r();
    const double a = std::exp(-4 * kPiD * 1e-6 * 3e-3 / 550e-9);
    const StackRT rt = film_stack_rt(1.0, 1.0, {&absorbing, 1}, C(1.0), 550);
    EXPECT_NEAR(rt.r(), r1 + (1 - r1) * (1 - r1) * r1 * a * a / (1 - r1 * r1 * a * a), 1e-9);
    EXPECT_NEAR(rt.t(), (1 - r1) * (1 - r1) * a / (1 - r1 * r1 * a * a), 1e-9);
}

TEST(ThinFilm, CoherentAveragedOverWavelengthIsIncoherent) {
    // A 20 um film (fringes 6 nm apart): its coherent fringes average over 100 nm (the indices
    // do not vary) to the incoherent result.
    const double d = 20e-6;
    const FilmLayer coh{C(1.45), d, true}, inc{C(1.45), d, false};
    double sum = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) sum += film_stack_rt(0.8, 1.0, {&coh, 1}, C(1.52), 500 + 100.0 * (i + 0.5) / n).r();
    EXPECT_NEAR(sum / n, film_stack_rt(0.8, 1.0, {&inc, 1}, C(1.52), 550).r(), 2e-4);
    // A coherent group below an incoherent layer: both from each side enter the series.
    const FilmLayer stack[] = {{C(1.45), d, false}, {C(2.0), 80e-9, true}};
    const StackRT rt = film_stack_rt(0.9, 1.0, stack, C(1.52), 550);
    EXPECT_NEAR(rt.r() + rt.t(), 1.0, 1e-12);
    EXPECT_GT(rt.r(), 0.0);
}

}  // namespace
}  // namespace vitrail::optics
