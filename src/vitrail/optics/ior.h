#pragma once
// Optical constants: the real refractive index n(lambda) and the extinction coefficient
// k(lambda) of a material, as measured tables or dispersion formulas. Everything is resampled
// once at load onto spectral::DenseSpectrum's 1 nm grid, so a lookup on the hot path is an index
// and a lerp (no search, no allocation).
//
// Accepted inputs (docs/optics.md):
//  - CSV `wavelength_nm,n,k` or `wavelength_nm,n` (the format of ../shared/data/materials);
//  - refractiveindex.info database YAML (wavelengths in micrometres), DATA blocks of type
//    "tabulated n", "tabulated k", "tabulated nk" and "formula 1" .. "formula 9", several
//    blocks per file (e.g. a formula for n plus a tabulated k);
//  - Sellmeier and Cauchy coefficients given in code;
//  - a bundled library name (`metal/Au`, `gold`, `glass/BK7`, ...) via named_material().
// Outside the wavelength range of its source an IorSpectrum holds the end value and warns once
// (per source) naming the file and the range.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "vitrail/spectral/spectrum.h"

namespace vitrail::optics {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

// One real function of wavelength (n or k) with the range where its source is valid.
class IorSpectrum {
public:
    IorSpectrum() : IorSpectrum(1.0f) {}
    explicit IorSpectrum(float constant);
    // `values` on the dense grid (end values held outside [min_nm, max_nm]); `source` names the
    // file (or formula) in the out-of-range warning.
    IorSpectrum(spectral::DenseSpectrum values, float min_nm, float max_nm, std::string source);

    float operator()(float lambda_nm) const {
        if (lambda_nm < m_min_nm || lambda_nm > m_max_nm) [[unlikely]]
            warn_out_of_range(lambda_nm);
        return m_dense(lambda_nm);
    }
    SampledSpectrum operator()(const SampledWavelengths& w) const {
        SampledSpectrum r;
        for (int i = 0; i < spectral::kSpectrumSamples; ++i) r[i] = (*this)(w.lambda[i]);
        return r;
    }
    bool is_constant() const { return m_constant; }
    float min_nm() const { return m_min_nm; }
    float max_nm() const { return m_max_nm; }
    float max_value() const { return m_dense.max_value(); }
    const std::string& source() const { return m_source; }
    const spectral::DenseSpectrum& dense() const { return m_dense; }

private:
    void warn_out_of_range(float lambda_nm) const;
    spectral::DenseSpectrum m_dense;
    float m_min_nm = -kHuge, m_max_nm = kHuge;
    bool m_constant = true;
    std::string m_source;
    // Set after the first out-of-range lookup, so later ones cost a load, not a lock.
    std::shared_ptr<std::atomic<bool>> m_warned = std::make_shared<std::atomic<bool>>(false);
    static constexpr float kHuge = 3.0e38f;
};

// The complex index n + i k of a material.
class ComplexIor {
public:
    ComplexIor() = default;  // vacuum: n = 1, k = 0
    ComplexIor(IorSpectrum n, IorSpectrum k, std::string name);
    static ComplexIor constant(float n, float k = 0.0f);

    float n(float lambda_nm) const { return m_n(lambda_nm); }
    float k(float lambda_nm) const { return m_k(lambda_nm); }
    SampledSpectrum n(const SampledWavelengths& w) const { return m_n(w); }
    SampledSpectrum k(const SampledWavelengths& w) const { return m_k(w); }
    const IorSpectrum& n_spectrum() const { return m_n; }
    const IorSpectrum& k_spectrum() const { return m_k; }
    // n changes with wavelength (refraction directions are then wavelength-dependent).
    bool is_dispersive() const { return !m_n.is_constant(); }
    bool is_absorbing() const { return m_k.max_value() > 0.0f; }
    const std::string& name() const { return m_name; }
    std::string to_string() const;

private:
    IorSpectrum m_n{1.0f}, m_k{0.0f};
    std::string m_name = "constant";
};

// --- Dispersion formulas (wavelength in micrometres, as in the published coefficients) -------

// Sellmeier: n^2 - 1 = sum_i B_i lambda^2 / (lambda^2 - C_i), C_i in um^2 (SCHOTT's form; the
// refractiveindex.info "formula 2" without its constant term).
IorSpectrum sellmeier(const std::vector<double>& b, const std::vector<double>& c_um2, float min_nm, float max_nm,
                      const std::string& source = "Sellmeier formula");
// Cauchy: n = A + B / lambda^2 + C / lambda^4 (+ further even terms), coefficients[i] multiplies
// lambda^(-2i), lambda in um.
IorSpectrum cauchy(const std::vector<double>& coefficients, float min_nm, float max_nm,
                   const std::string& source = "Cauchy formula");

// refractiveindex.info formula types 1-9 with coefficients C1.. (database document
// "Dispersion formulas", 2014-06-29). Returns n at lambda_um; NaN where n^2 <= 0.
double refractiveindex_formula(int type, const std::vector<double>& c, double lambda_um);

// --- Loaders (InputError naming the file and field on bad input) ----------------------------

ComplexIor load_ior_csv(const std::string& path);
ComplexIor load_refractiveindex_yaml(const std::string& path);
// By extension: .csv, .yml/.yaml.
ComplexIor load_ior_file(const std::string& path);

// A bundled material by name (`metal/Au`, `gold`, `glass/BK7`, ...; see data/materials/README.md)
// or any path to a CSV or YAML file. Loaded once and cached for the process; thread-safe.
const ComplexIor& named_material(const std::string& name_or_path);
// The library's names and aliases, each with the bundled file it resolves to.
struct NamedMaterialEntry {
    const char* name;
    const char* file;     // relative to data/
    const char* aliases;  // comma-separated, may be empty
};
const std::vector<NamedMaterialEntry>& material_library();

}  // namespace vitrail::optics
