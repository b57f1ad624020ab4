#include "vitrail/optics/thin_film.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "vitrail/core/math.h"

namespace vitrail::optics {

namespace {

using C = std::complex<double>;

// N cos(theta) for the invariant s^2, on the branch with Im >= 0 (Re >= 0 when real).
C normal_component(C n, double s2) {
    C q = std::sqrt(n * n - C(s2, 0.0));
    if (q.imag() < 0.0 || (q.imag() == 0.0 && q.real() < 0.0)) q = -q;
    return q;
}

struct Medium {
    C n;
    C q;  // N cos(theta)
    C eta(bool p) const { return p ? n * n / q : q; }
};

struct GroupRT {
    double r = 0, t = 0;
};

// One coherent group: thin layers [first, last) between thick media `top` and `bottom`, light
// from top (down = true) or from bottom (down = false); polarisation p or s.
GroupRT coherent_group(const Medium& top, const Medium* thin, const double* thick_m, int count, const Medium& bottom,
                       double lambda_nm, bool p, bool down) {
    const Medium& in = down ? top : bottom;
    const Medium& out = down ? bottom : top;
    const C eta_in = in.eta(p), eta_out = out.eta(p);
    // M = prod_j M_j in the order the light meets the layers.
    C m11(1.0), m12(0.0), m21(0.0), m22(1.0);
    const double k0 = 2.0 * kPiD / (lambda_nm * 1e-9);
    for (int idx = 0; idx < count; ++idx) {
        const int j = down ? idx : count - 1 - idx;
        const C delta = k0 * thin[j].q * thick_m[j];
        const C eta = thin[j].eta(p);
        const C c = std::cos(delta), s = std::sin(delta);
        const C i(0.0, 1.0);
        const C a11 = c, a12 = -i * s / eta, a21 = -i * eta * s, a22 = c;
        const C n11 = m11 * a11 + m12 * a21, n12 = m11 * a12 + m12 * a22;
        const C n21 = m21 * a11 + m22 * a21, n22 = m21 * a12 + m22 * a22;
        m11 = n11;
        m12 = n12;
        m21 = n21;
        m22 = n22;
    }
    const C b = m11 + m12 * eta_out, cc = m21 + m22 * eta_out;
    const C den = eta_in * b + cc;
    GroupRT g;
    if (std::abs(den) == 0.0) return g;
    g.r = std::min(1.0, std::norm((eta_in * b - cc) / den));
    g.t = std::max(0.0, 4.0 * eta_in.real() * eta_out.real() / std::norm(den));
    if (!std::isfinite(g.t)) g.t = 0.0;
    g.t = std::min(g.t, 1.0 - g.r);
    return g;
}

}  // namespace

StackRT film_stack_rt(double cos_theta, double n_top, std::span<const FilmLayer> layers, C n_bottom, double lambda_nm) {
    const int n = static_cast<int>(std::min<size_t>(layers.size(), kMaxFilmLayers));
    cos_theta = std::clamp(cos_theta, 0.0, 1.0);
    const double s2 = n_top * n_top * (1.0 - cos_theta * cos_theta);
    // Media: [0] top, [1..n] layers, [n+1] bottom.
    std::array<Medium, kMaxFilmLayers + 2> med;
    std::array<double, kMaxFilmLayers + 2> thick{};
    med[0] = {C(n_top), C(n_top * cos_theta)};
    for (int j = 0; j < n; ++j) {
        med[j + 1] = {layers[j].n, normal_component(layers[j].n, s2)};
        thick[j + 1] = layers[j].thickness_m;
    }
    med[n + 1] = {n_bottom, normal_component(n_bottom, s2)};
    // Thick media: the top, every incoherent layer, the bottom.
    std::array<int, kMaxFilmLayers + 2> thick_idx{};
    int nt = 0;
    thick_idx[nt++] = 0;
    for (int j = 0; j < n; ++j)
        if (!layers[j].coherent) thick_idx[nt++] = j + 1;
    thick_idx[nt++] = n + 1;

    StackRT out;
    for (const bool p : {false, true}) {
        // From the bottom group up.
        double r_acc = 0.0, t_acc = 1.0;
        for (int g = nt - 2; g >= 0; --g) {
            const int top = thick_idx[g], bottom = thick_idx[g + 1];
            const Medium* thin = &med[top + 1];
            const double* th = &thick[top + 1];
            const int count = bottom - top - 1;
            const GroupRT f = coherent_group(med[top], thin, th, count, med[bottom], lambda_nm, p, true);
            if (g == nt - 2) {
                r_acc = f.r;
                t_acc = f.t;
                continue;
            }
            const GroupRT b = coherent_group(med[top], thin, th, count, med[bottom], lambda_nm, p, false);
            // One pass through the thick medium `bottom` (not the last one: that is semi-infinite).
            const double a = std::exp(-4.0 * kPiD * med[bottom].q.imag() * thick[bottom] / (lambda_nm * 1e-9));
            const double denom = 1.0 - b.r * r_acc * a * a;
            const double r_new = f.r + (denom > 0.0 ? f.t * b.t * r_acc * a * a / denom : 0.0);
            const double t_new = denom > 0.0 ? f.t * t_acc * a / denom : 0.0;
            r_acc = r_new;
            t_acc = t_new;
        }
        (p ? out.rp : out.rs) = r_acc;
        (p ? out.tp : out.ts) = t_acc;
    }
    return out;
}

}  // namespace vitrail::optics
