#pragma once
// Spectra at a path's wavelengths (hero-wavelength sampling: Wilkie et al. 2014, "Hero
// Wavelength Spectral Sampling", EGSR). A path carries N wavelengths; the first (hero) is
// uniform in the run-time range [lambda_min, lambda_max] and the others are rotated by j/N
// of the range, so the N values stratify the range (Wilkie et al. eq. 4).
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
