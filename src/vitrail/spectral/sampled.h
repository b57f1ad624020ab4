#pragma once
// Spectra at a path's wavelengths (hero-wavelength sampling: Wilkie et al. 2014, "Hero
// Wavelength Spectral Sampling", EGSR). A path carries N wavelengths drawn from one u in
// [0,1): the hero at u and the others at u + j/N (mod 1), so the N values stratify the range
// (Wilkie et al. eq. 4). The rotation is done in the space of the wavelength pdf's CDF:
//  - sample(): the visible pdf p(l) ~ 1/cosh^2(a (l - l0)), a = 0.0072/nm, l0 = 538 nm
//    (Radziszowski's fit to the sum of the CIE 1931 CMFs, as in pbrt-v4, Pharr et al.,
//    "Physically Based Rendering" 4th ed., §4.6.6), truncated to the range, whenever the range
//    lies inside the observer's 360-830 nm; a flat pdf for a wider range (a glass study over
//    300-1000 nm wants every wavelength, not only those the eye sees). docs/color.md §1.
//  - sample_uniform(): the flat pdf over the range.
// The film divides each wavelength's radiance by its pdf (Observer::to_xyz, Film::add).
#include <array>
#include <cmath>
#include <cstdint>

namespace vitrail::spectral {

// Wavelengths per path in the renderer (the DDM ray record holds 4 throughput values).
inline constexpr int kSpectrumSamples = 4;

// The film's wavelength range in nm: a run-time setting (360-830 nm by default).
struct WavelengthRange {
    float min_nm = 360.0f;
    float max_nm = 830.0f;
    float width() const { return max_nm - min_nm; }
    // True when sample() uses the visible pdf: the range lies inside the CIE observer's.
    bool visible_pdf() const { return min_nm >= 360.0f && max_nm <= 830.0f; }
};

// The visible-wavelength pdf (see the top of this file), truncated to [min_nm, max_nm]:
// p(l) = a / (cosh^2(a (l - l0)) (tanh(a (max - l0)) - tanh(a (min - l0)))),
// CDF(l) = (tanh(a (l - l0)) - tanh(a (min - l0))) / (tanh(a (max - l0)) - tanh(a (min - l0))).
struct VisibleWavelengthPdf {
    static constexpr float kA = 0.0072f;      // 1/nm
    static constexpr float kCenter = 538.0f;  // nm
    float t_min, t_span;                      // tanh at min, tanh(max) - tanh(min)
    float min_nm, max_nm;
    explicit VisibleWavelengthPdf(const WavelengthRange& r)
        : t_min(std::tanh(kA * (r.min_nm - kCenter))),
          t_span(std::tanh(kA * (r.max_nm - kCenter)) - t_min),
          min_nm(r.min_nm),
          max_nm(r.max_nm) {}
    float pdf(float lambda) const {
        if (!(lambda >= min_nm && lambda <= max_nm)) return 0.0f;
        const float c = std::cosh(kA * (lambda - kCenter));
        return kA / (c * c * t_span);
    }
    float cdf(float lambda) const { return (std::tanh(kA * (lambda - kCenter)) - t_min) / t_span; }
    // Inverse CDF, clamped into the range against rounding.
    float invert(float u) const {
        float pdf_unused;
        return invert(u, pdf_unused);
    }
    // Inverse CDF and the pdf there, without a cosh: at l = l0 + atanh(t)/a, with
    // t = tanh(a (l - l0)) = t_min + u t_span, 1/cosh^2(a (l - l0)) = 1 - t^2 = (1 - t)(1 + t)
    // (the product form keeps the tails accurate where t is near +-1). atanh(t) as
    // log((1 + t)/(1 - t))/2: one logf, a third of std::atanh's time (it was 6 % of a Sibenik
    // render: every vertex derives its wavelengths again, PathState::wavelengths); |t| <= 0.98
    // here, so 1 - t loses nothing and the wavelength is within 1e-4 nm of atanh's.
    float invert(float u, float& pdf_out) const {
        const float t = t_min + u * t_span;
        const float l = kCenter + 0.5f * std::log((1.0f + t) / (1.0f - t)) / kA;
        pdf_out = kA * ((1.0f - t) * (1.0f + t)) / t_span;
        return l < min_nm ? min_nm : (l > max_nm ? max_nm : l);
    }
    // The pdf of the range the renderer samples: every vertex of a path re-derives its
    // wavelengths from the record's u (PathState::wavelengths), so the two tanh of the
    // constructor are kept per thread for the last range seen.
    static const VisibleWavelengthPdf& of(const WavelengthRange& r) {
        thread_local VisibleWavelengthPdf cached{WavelengthRange{}};
        if (cached.min_nm != r.min_nm || cached.max_nm != r.max_nm) cached = VisibleWavelengthPdf(r);
        return cached;
    }
};

template <int N>
struct SampledSpectrumN {
    std::array<float, N> v{};

    SampledSpectrumN() = default;
    explicit SampledSpectrumN(float c) { v.fill(c); }
    float& operator[](int i) { return v[i]; }
    float operator[](int i) const { return v[i]; }

#define VITRAIL_SPEC_OP(op)                                         \
    SampledSpectrumN operator op(const SampledSpectrumN& b) const { \
        SampledSpectrumN r;                                         \
        for (int i = 0; i < N; ++i) r.v[i] = v[i] op b.v[i];        \
        return r;                                                   \
    }                                                               \
    SampledSpectrumN& operator op##=(const SampledSpectrumN& b) {   \
        for (int i = 0; i < N; ++i) v[i] op## = b.v[i];             \
        return *this;                                               \
    }                                                               \
    SampledSpectrumN operator op(float s) const {                   \
        SampledSpectrumN r;                                         \
        for (int i = 0; i < N; ++i) r.v[i] = v[i] op s;             \
        return r;                                                   \
    }                                                               \
    SampledSpectrumN& operator op##=(float s) {                     \
        for (int i = 0; i < N; ++i) v[i] op## = s;                  \
        return *this;                                               \
    }
    VITRAIL_SPEC_OP(+)
    VITRAIL_SPEC_OP(-)
    VITRAIL_SPEC_OP(*)
    VITRAIL_SPEC_OP(/)
#undef VITRAIL_SPEC_OP

    bool is_black() const {
        for (float x : v)
            if (x != 0.0f) return false;
        return true;
    }
    float max_value() const {
        float m = v[0];
        for (float x : v) m = x > m ? x : m;
        return m;
    }
    float average() const {
        float s = 0;
        for (float x : v) s += x;
        return s / N;
    }
    bool is_finite() const {
        for (float x : v)
            if (!std::isfinite(x)) return false;
        return true;
    }
    // a / b with 0 where b == 0.
    static SampledSpectrumN safe_div(const SampledSpectrumN& a, const SampledSpectrumN& b) {
        SampledSpectrumN r;
        for (int i = 0; i < N; ++i) r.v[i] = b.v[i] != 0.0f ? a.v[i] / b.v[i] : 0.0f;
        return r;
    }
};
template <int N>
SampledSpectrumN<N> operator*(float s, const SampledSpectrumN<N>& a) {
    return a * s;
}
template <int N>
SampledSpectrumN<N> exp(const SampledSpectrumN<N>& a) {
    SampledSpectrumN<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = std::exp(a.v[i]);
    return r;
}

template <int N>
struct SampledWavelengthsN {
    std::array<float, N> lambda{};  // nm
    std::array<float, N> pdf{};     // per nm; 0 for a terminated secondary wavelength

    // The renderer's wavelengths: visible pdf or flat, by the range (see the top of the file).
    static SampledWavelengthsN sample(float u, const WavelengthRange& range) {
        return range.visible_pdf() ? sample_visible(u, range) : sample_uniform(u, range);
    }
    // Hero at CDF value u in [0,1) of the visible pdf; the others rotate by j/N in CDF space.
    static SampledWavelengthsN sample_visible(float u, const WavelengthRange& range) {
        const VisibleWavelengthPdf& vis = VisibleWavelengthPdf::of(range);
        SampledWavelengthsN w;
        for (int j = 0; j < N; ++j) {
            float uj = u + static_cast<float>(j) / N;
            if (uj >= 1.0f) uj -= 1.0f;
            w.lambda[j] = vis.invert(uj, w.pdf[j]);
        }
        return w;
    }
    // Hero wavelength from u in [0,1); the others rotate by j/N of the range.
    static SampledWavelengthsN sample_uniform(float u, const WavelengthRange& range) {
        SampledWavelengthsN w;
        const float p = 1.0f / range.width();
        for (int j = 0; j < N; ++j) {
            float uj = u + static_cast<float>(j) / N;
            if (uj >= 1.0f) uj -= 1.0f;
            w.lambda[j] = range.min_nm + uj * range.width();
            w.pdf[j] = p;
        }
        return w;
    }
    // A wavelength-dependent refraction keeps only the hero wavelength (Wilkie et al. §5):
    // the others are dropped and the hero's pdf becomes that of one sample in N.
    void terminate_secondary() {
        if (secondary_terminated()) return;
        for (int j = 1; j < N; ++j) pdf[j] = 0.0f;
        pdf[0] /= N;
    }
    bool secondary_terminated() const {
        for (int j = 1; j < N; ++j)
            if (pdf[j] != 0.0f) return false;
        return true;
    }
};

using SampledSpectrum = SampledSpectrumN<kSpectrumSamples>;
using SampledWavelengths = SampledWavelengthsN<kSpectrumSamples>;

}  // namespace vitrail::spectral
