#pragma once
// Chi-square goodness-of-fit test for direction-sampling routines (BSDFs, lights, phase
// functions), after pbrt-v4's bsdfs_test.cpp Chi2Test and Mitsuba's mitsuba.chi2: the sphere
// is cut into bins in (theta, phi), N samples are histogrammed, the expected
// count of each bin is N times the integral of the claimed pdf over the bin (nested
// quadrature), bins with small expectation are pooled, and the statistic's p-value comes from
// the chi-square distribution (regularised upper incomplete gamma function). Bins where the
// pdf has a step are integrated again more finely. Set VITRAIL_CHI2_DEBUG=1 to print the bins
// that disagree most (a first clue when a sampling routine fails).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vitrail/core/math.h"

namespace vitrail::test {

struct Chi2Options {
    int theta_bins = 20;  // bins in theta over [0, pi]
    int phi_bins = 40;    // bins in phi over [0, 2 pi)
    int64_t samples = 1'000'000;
    int quadrature = 12;         // midpoint sub-samples per bin and axis for the expected counts
    double min_expected = 5.0;   // bins below this are pooled into one
    double significance = 0.01;  // reject if p < significance
};

struct Chi2Result {
    double statistic = 0.0;
    int dof = 0;
    double p_value = 0.0;
    double pdf_integral = 0.0;    // integral of the pdf over the sphere (<= 1 if sampling can fail)
    double valid_fraction = 0.0;  // fraction of samples the sampler returned as valid
    bool passed = false;
    std::string to_string() const;
};

// `sample(i, &w)` draws the i-th sample (using its own random numbers) and returns false if
// the sampler produced no direction; `pdf(w)` is the claimed solid-angle density.
Chi2Result chi2_sphere_test(const std::function<bool(int64_t, Vec3f*)>& sample, const std::function<double(Vec3f)>& pdf,
                            const Chi2Options& options = {});

// P(X >= x) for X ~ chi-square with `dof` degrees of freedom.
double chi2_survival(double x, int dof);

}  // namespace vitrail::test
