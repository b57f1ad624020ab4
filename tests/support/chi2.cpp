#include "support/chi2.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace vitrail::test {

namespace {

// Regularised lower incomplete gamma P(a, x) by its series and the upper Q(a, x) by Lentz's
// continued fraction (Press et al., Numerical Recipes 3rd ed., §6.2).
double gamma_p_series(double a, double x) {
    double sum = 1.0 / a, term = sum;
    for (int n = 1; n < 10000; ++n) {
        term *= x / (a + n);
        sum += term;
        if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
    }
    return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double gamma_q_fraction(double a, double x) {
    const double tiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::fabs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::fabs(c) < tiny) c = tiny;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (std::fabs(del - 1.0) < 1e-15) break;
    }
    return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double chi2_survival(double x, int dof) {
    if (x <= 0.0) return 1.0;
    const double a = 0.5 * dof, y = 0.5 * x;
    return y < a + 1.0 ? 1.0 - gamma_p_series(a, y) : gamma_q_fraction(a, y);
}

std::string Chi2Result::to_string() const {
    return fmt::format("chi2 = {:.2f}, dof = {}, p = {:.4g}, pdf integral = {:.5f}, valid samples = {:.5f}{}",
                       statistic, dof, p_value, pdf_integral, valid_fraction, passed ? "" : " (REJECTED)");
}

Chi2Result chi2_sphere_test(const std::function<bool(int64_t, Vec3f*)>& sample, const std::function<double(Vec3f)>& pdf,
                            const Chi2Options& o) {
    const int nt = o.theta_bins, np = o.phi_bins;
    const double two_pi = 2.0 * kPiD;
    auto bin_of = [&](Vec3f w) {
        const double theta = std::acos(std::clamp<double>(w.z, -1.0, 1.0));
        double phi = std::atan2(static_cast<double>(w.y), static_cast<double>(w.x));
        if (phi < 0.0) phi += two_pi;
        const int it = std::min(nt - 1, static_cast<int>(theta / kPiD * nt));
        const int ip = std::min(np - 1, static_cast<int>(phi / two_pi * np));
        return it * np + ip;
    };
    std::vector<double> observed(nt * np, 0.0), expected(nt * np, 0.0);
    int64_t valid = 0;
    for (int64_t i = 0; i < o.samples; ++i) {
        Vec3f w;
        if (!sample(i, &w)) continue;
        const float len = length(w);
        if (!(std::fabs(len - 1.0f) < 1e-3f)) continue;  // not a unit direction: counts as lost
        ++valid;
        observed[bin_of(w)] += 1.0;
    }
    // Expected counts: midpoint rule in (theta, phi) with the solid-angle measure sin(theta).
    // BSDF pdfs have steps (e.g. the edge of a rough refraction lobe); a bin whose sub-samples
    // are partly zero and partly not is integrated again 8x finer in each axis.
    const double dtheta = kPiD / nt, dphi = two_pi / np;
    auto integrate_bin = [&](int it, int ip, int q, bool* mixed) {
        double sum = 0.0;
        int zeros = 0;
        for (int a = 0; a < q; ++a)
            for (int b = 0; b < q; ++b) {
                const double theta = (it + (a + 0.5) / q) * dtheta;
                const double phi = (ip + (b + 0.5) / q) * dphi;
                const double st = std::sin(theta);
                const Vec3f w(static_cast<float>(st * std::cos(phi)), static_cast<float>(st * std::sin(phi)),
                              static_cast<float>(std::cos(theta)));
                const double p = pdf(w);
                zeros += p == 0.0;
                sum += p * st;
            }
        *mixed = zeros > 0 && zeros < q * q;
        return sum * dtheta * dphi / (static_cast<double>(q) * q);
    };
    std::vector<char> refine(nt * np, 0);
    for (int it = 0; it < nt; ++it)
        for (int ip = 0; ip < np; ++ip) {
            bool mixed = false;
            expected[it * np + ip] = integrate_bin(it, ip, o.quadrature, &mixed);
            refine[it * np + ip] = mixed;
        }
    // Also refine zero bins next to non-zero ones: a thin sliver of support can hide between
    // the coarse sub-samples.
    for (int it = 0; it < nt; ++it)
        for (int ip = 0; ip < np; ++ip) {
            if (expected[it * np + ip] != 0.0) continue;
            for (int dt = -1; dt <= 1; ++dt)
                for (int dp = -1; dp <= 1; ++dp) {
                    const int jt = it + dt, jp = (ip + dp + np) % np;
                    if (jt >= 0 && jt < nt && expected[jt * np + jp] != 0.0) refine[it * np + ip] = 1;
                }
        }
    double integral = 0.0;
    for (int i = 0; i < nt * np; ++i) {
        bool mixed = false;
        if (refine[i]) expected[i] = integrate_bin(i / np, i % np, 8 * o.quadrature, &mixed);
        integral += expected[i];
        expected[i] *= static_cast<double>(o.samples);
    }
    // Pool the small bins (pbrt-v4 Chi2Test), then the statistic over the rest.
    Chi2Result r;
    r.pdf_integral = integral;
    r.valid_fraction = static_cast<double>(valid) / static_cast<double>(o.samples);
    double pooled_obs = 0.0, pooled_exp = 0.0;
    int bins = 0;
    const bool debug = std::getenv("VITRAIL_CHI2_DEBUG") != nullptr;
    if (debug) {
        for (size_t i = 0; i < expected.size(); ++i) {
            const double d = observed[i] - expected[i];
            if (expected[i] > 0 && d * d / expected[i] > 9.0)
                fmt::print("bin theta {} phi {}: observed {} expected {:.1f}\n", i / np, i % np, observed[i],
                           expected[i]);
        }
    }
    for (size_t i = 0; i < expected.size(); ++i) {
        if (expected[i] < o.min_expected) {
            if (debug && observed[i] > 0)
                fmt::print("  small bin theta {} phi {}: observed {} expected {:.2f}\n", i / np, i % np, observed[i],
                           expected[i]);
            pooled_obs += observed[i];
            pooled_exp += expected[i];
            continue;
        }
        const double d = observed[i] - expected[i];
        r.statistic += d * d / expected[i];
        ++bins;
    }
    // Failed samples are not a category: a quadrature error of 0.1 % in the integral would
    // dominate it. Callers compare valid_fraction with pdf_integral themselves.
    if (debug) fmt::print("pooled: observed {} expected {:.1f}\n", pooled_obs, pooled_exp);
    if (pooled_exp >= o.min_expected) {
        const double d = pooled_obs - pooled_exp;
        r.statistic += d * d / pooled_exp;
        ++bins;
    } else if (pooled_obs > 2.0 * o.min_expected + 3.0 * std::sqrt(o.min_expected)) {
        // Many samples where the pdf claims (almost) none: a plain failure.
        r.statistic = std::numeric_limits<double>::infinity();
    }
    r.dof = std::max(1, bins - 1);
    r.p_value = chi2_survival(r.statistic, r.dof);
    r.passed = r.p_value >= o.significance;
    return r;
}

}  // namespace vitrail::test
