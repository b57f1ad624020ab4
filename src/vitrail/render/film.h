#pragma once
// The film: absolute CIE XYZ per pixel (Y in cd/m^2) accumulated from path samples, plus
// optional spectral radiance bins. Accumulators are int64 fixed point updated with atomic adds:
// integer addition is associative, so the image is bit-identical whatever the order in which
// threads, sub-domains or ranks deposit (docs/architecture.md). This replaces the paper's spin-lock per
// output cell; bench/bench_film.cpp measures both.
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "vitrail/core/image.h"
#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/sampled.h"

namespace vitrail::render {

class Film {
public:
    // reference_luminance (cd/m^2) sets the fixed-point quantum: 2^-32 of it. Sums up to
    // 2^31 times the reference are exact; beyond that overflowed() reports it.
    // halves: also keep each pixel's luminance sum of its odd-numbered samples (the noise
    // estimate of render/noise.h compares the two halves of a pixel's samples).
    Film(int width, int height, double reference_luminance, const spectral::Observer& observer,
         spectral::WavelengthRange range, int spectral_bins = 0, bool halves = false);

    int width() const { return m_width; }
    int height() const { return m_height; }
    int spectral_bins() const { return m_bins; }
    spectral::WavelengthRange range() const { return m_range; }
    bool has_halves() const { return static_cast<bool>(m_half); }

    // One path sample's radiance (W m^-2 sr^-1 nm^-1) at wavelengths w into pixel p; `sample`
    // is the sample's index within its pixel (odd ones also go to the odd half, has_halves()).
    void add(uint32_t pixel, uint32_t sample, const spectral::SampledSpectrum& radiance,
             const spectral::SampledWavelengths& w);

    // Mean absolute XYZ (3 channels) over `samples_per_pixel` samples.
    ImageF xyz(int samples_per_pixel) const;
    // The film holds `done` samples (or passes) per pixel but is read as if it held `nominal`:
    // xyz(nominal) and spectral(nominal) give the mean over `done` (an interrupted render, sppm's
    // passes). set_samples_done(n, n) reads the film as it is again. The accumulators and
    // checksum() are unchanged.
    void set_samples_done(int done, int nominal);
    // Per pixel: pixel i holds samples[i] samples (an adaptive render, render/noise.h); read as
    // if each held `nominal`: xyz(nominal) is each pixel's own mean (0 where samples[i] = 0).
    // set_samples_done drops it.
    void set_samples_per_pixel(std::vector<uint32_t> samples, int nominal);
    // Pixel i's luminance sums (cd/m^2 x samples) over all its samples and over its odd-numbered
    // ones (has_halves()), exact to the fixed-point quantum.
    double luminance_sum(size_t pixel) const { return double(m_xyz[3 * pixel + 1].load()) * m_quantum_xyz; }
    double odd_luminance_sum(size_t pixel) const { return double(m_half[pixel].load()) * m_quantum_xyz; }
    // The samples pixel i holds when the film is read as holding `nominal` per pixel (after
    // set_samples_done or set_samples_per_pixel; `nominal` otherwise).
    double samples_held(size_t pixel, int nominal) const {
        const double s = m_read_scale * (m_pixel_scale.empty() ? 1.0 : m_pixel_scale[pixel]);
        return s > 0 ? nominal / s : 0.0;
    }
    // Mean spectral radiance per bin (bins channels), W m^-2 sr^-1 nm^-1.
    ImageF spectral(int samples_per_pixel) const;
    std::vector<float> bin_centers_nm() const;
    // Sum of all accumulators: equal sums mean equal images (determinism tests).
    uint64_t checksum() const;
    bool overflowed() const { return m_overflow.load(); }
    // Adds another film's accumulators (reduction of partial films, e.g. across ranks).
    void merge(const Film& other);
    // The raw fixed-point accumulators (XYZ, then spectral bins, then the odd half's luminance)
    // and adding such a vector:
    // the reduction of partial films across MPI ranks (ddm/mpi_transport.cpp).
    std::vector<int64_t> raw_accumulators() const;
    void add_raw_accumulators(const std::vector<int64_t>& raw);
    void set_overflowed() { m_overflow = true; }
    // A film of this one's XYZ and halves only (no spectral bins): what the noise estimate reads.
    std::unique_ptr<Film> luminance_copy() const;
    size_t memory_bytes() const;

private:
    void add_fixed(std::atomic<int64_t>& cell, double value, double inv_quantum);
    ImageF read(const std::atomic<int64_t>* cells, int channels, double quantum, int spp) const;
    int m_width, m_height, m_bins;
    spectral::WavelengthRange m_range;
    const spectral::Observer& m_observer;
    double m_quantum_xyz, m_inv_quantum_xyz;
    double m_quantum_spec, m_inv_quantum_spec;
    double m_read_scale = 1.0;                       // nominal / done samples (set_samples_done)
    std::vector<double> m_pixel_scale;               // nominal / samples per pixel (empty: m_read_scale)
    std::unique_ptr<std::atomic<int64_t>[]> m_xyz;   // 3 per pixel
    std::unique_ptr<std::atomic<int64_t>[]> m_spec;  // bins per pixel
    std::unique_ptr<std::atomic<int64_t>[]> m_half;  // Y of the odd-numbered samples, 1 per pixel
    double m_reference_luminance;
    std::atomic<bool> m_overflow{false};
};

}  // namespace vitrail::render
