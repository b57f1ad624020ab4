#pragma once
// Spectra as functions of wavelength (nm). Loading produces a PiecewiseLinearSpectrum; the
// hot path uses DenseSpectrum, resampled once onto a uniform 1 nm grid so that a lookup is an
// index and a lerp (no search, no allocation).
#include <string>
#include <vector>

#include "vitrail/spectral/sampled.h"

namespace vitrail::spectral {

class PiecewiseLinearSpectrum {
public:
    PiecewiseLinearSpectrum() = default;
    // Wavelengths strictly increasing (checked by the readers, asserted here).
    PiecewiseLinearSpectrum(std::vector<float> lambda_nm, std::vector<float> values);
    static PiecewiseLinearSpectrum constant(float c);

    // Linear interpolation; outside the table the end values are held.
    float operator()(float lambda_nm) const;
    const std::vector<float>& lambdas() const { return m_lambda; }
    const std::vector<float>& values() const { return m_values; }
    float min_nm() const { return m_lambda.front(); }
    float max_nm() const { return m_lambda.back(); }
    void scale(float s);

private:
    std::vector<float> m_lambda, m_values;
};

// Uniform 1 nm grid over [kDenseMinNm, kDenseMaxNm], which covers every range the film or the
// sun uses (300-1000 nm and more).
class DenseSpectrum {
public:
    static constexpr float kDenseMinNm = 200.0f;
    static constexpr float kDenseMaxNm = 2500.0f;
    static constexpr int kDenseCount = static_cast<int>(kDenseMaxNm - kDenseMinNm) + 1;

    DenseSpectrum() : DenseSpectrum(0.0f) {}
    explicit DenseSpectrum(float constant);
    template <typename F>
    static DenseSpectrum from_function(F&& f) {
        DenseSpectrum d(0.0f);
        for (int i = 0; i < kDenseCount; ++i) d.m_v[i] = static_cast<float>(f(kDenseMinNm + i));
        d.update_max();
        return d;
    }
    explicit DenseSpectrum(const PiecewiseLinearSpectrum& s);

    float operator()(float lambda_nm) const {
        float x = lambda_nm - kDenseMinNm;
        if (!(x > 0.0f)) return m_v.front();
        if (x >= kDenseCount - 1) return m_v.back();
        const int i = static_cast<int>(x);
        const float t = x - static_cast<float>(i);
        return m_v[i] + t * (m_v[i + 1] - m_v[i]);
    }
    template <int N>
    SampledSpectrumN<N> sample(const SampledWavelengthsN<N>& w) const {
        SampledSpectrumN<N> r;
        for (int i = 0; i < N; ++i) r.v[i] = (*this)(w.lambda[i]);
        return r;
    }
    float max_value() const { return m_max; }
    bool is_constant() const;
    DenseSpectrum& operator*=(float s);
    DenseSpectrum operator*(const DenseSpectrum& b) const;
    // Integral over [a_nm, b_nm] (trapezoid on the 1 nm grid).
    double integrate(float a_nm, float b_nm) const;

private:
    void update_max();
    std::vector<float> m_v;
    float m_max = 0.0f;
};

// Reads a spectrum CSV: a header row, then "wavelength_nm,value" rows; exactly one value
// column (a file with more is refused: `column` must be 1). Only a regular file is opened
// (core/input_file.h: size and line length bounded). Rejects with file:line messages: no
// header, non-numbers, unsorted or duplicate wavelengths (also after rounding to float),
// values not finite as a float, wavelengths beyond kMaxWavelengthNm, and (if
// !allow_negative) negative values.
inline constexpr double kMaxWavelengthNm = 1e6;  // 1 mm

PiecewiseLinearSpectrum read_spectrum_csv(const std::string& path, int column = 1, bool allow_negative = false);

// All columns of a CSV table with a header: names and rows of numbers, validated as above
// (first column strictly increasing).
struct CsvTable {
    std::string path;
    std::vector<std::string> header;
    std::vector<std::vector<double>> rows;
    PiecewiseLinearSpectrum column(int i) const;      // i >= 1
    int column_index(const std::string& name) const;  // -1 if absent
};
CsvTable read_csv_table(const std::string& path, bool allow_negative = false);

}  // namespace vitrail::spectral
