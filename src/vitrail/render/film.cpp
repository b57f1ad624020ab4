#include "vitrail/render/film.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vitrail::render {

Film::Film(int width, int height, double reference_luminance, const spectral::Observer& observer,
           spectral::WavelengthRange range, int spectral_bins, bool halves)
    : m_width(width),
      m_height(height),
      m_bins(spectral_bins),
      m_range(range),
      m_observer(observer),
      m_reference_luminance(reference_luminance) {
    m_quantum_xyz = reference_luminance * 0x1p-32;
    m_inv_quantum_xyz = 1.0 / m_quantum_xyz;
    // Spectral radiance of the reference: luminance / (683 lm/W x ~107 nm of ybar).
    m_quantum_spec = reference_luminance / (spectral::kMaxLuminousEfficacy * 106.857) * 0x1p-32;
    m_inv_quantum_spec = 1.0 / m_quantum_spec;
    const size_t n = size_t(width) * height;
    m_xyz = std::make_unique<std::atomic<int64_t>[]>(3 * n);
    for (size_t i = 0; i < 3 * n; ++i) m_xyz[i].store(0, std::memory_order_relaxed);
    if (m_bins > 0) {
        m_spec = std::make_unique<std::atomic<int64_t>[]>(m_bins * n);
        for (size_t i = 0; i < m_bins * n; ++i) m_spec[i].store(0, std::memory_order_relaxed);
    }
    if (halves) {
        m_half = std::make_unique<std::atomic<int64_t>[]>(n);
        for (size_t i = 0; i < n; ++i) m_half[i].store(0, std::memory_order_relaxed);
    }
}

std::unique_ptr<Film> Film::luminance_copy() const {
    auto f = std::make_unique<Film>(m_width, m_height, m_reference_luminance, m_observer, m_range, 0, has_halves());
    const size_t n = size_t(m_width) * m_height;
    for (size_t i = 0; i < 3 * n; ++i) f->m_xyz[i].store(m_xyz[i].load(), std::memory_order_relaxed);
    for (size_t i = 0; m_half && i < n; ++i) f->m_half[i].store(m_half[i].load(), std::memory_order_relaxed);
    if (overflowed()) f->set_overflowed();
    return f;
}

void Film::add_fixed(std::atomic<int64_t>& cell, double value, double inv_quantum) {
    const double q = value * inv_quantum;
    // A single deposit beyond 2^62 quanta cannot be represented: saturate and report.
    if (!(std::fabs(q) < 0x1p62)) {
        m_overflow = true;
        return;
    }
    const int64_t v = std::llround(q);
    if (v == 0) return;
    const int64_t old = cell.fetch_add(v, std::memory_order_relaxed);
    int64_t sum;
    if (__builtin_add_overflow(old, v, &sum)) m_overflow = true;
}

void Film::add(uint32_t pixel, uint32_t sample, const spectral::SampledSpectrum& L,
               const spectral::SampledWavelengths& w) {
    const spectral::Xyz c = m_observer.to_xyz(L, w);
    std::atomic<int64_t>* cell = &m_xyz[3 * size_t(pixel)];
    add_fixed(cell[0], c.x, m_inv_quantum_xyz);
    add_fixed(cell[1], c.y, m_inv_quantum_xyz);
    add_fixed(cell[2], c.z, m_inv_quantum_xyz);
    // The same rounding as cell[1]: the even half's sum is the total minus this, exactly.
    if (m_half && (sample & 1u)) add_fixed(m_half[pixel], c.y, m_inv_quantum_xyz);
    if (m_bins > 0) {
        // E[sum_j L_j/(N pdf_j) 1{lambda_j in bin}] / width = mean radiance over the bin.
        const float bin_width = m_range.width() / m_bins;
        for (int j = 0; j < spectral::kSpectrumSamples; ++j) {
            if (w.pdf[j] == 0.0f || L[j] == 0.0f) continue;
            int b = static_cast<int>((w.lambda[j] - m_range.min_nm) / bin_width);
            b = std::clamp(b, 0, m_bins - 1);
            const double v = double(L[j]) / (double(w.pdf[j]) * spectral::kSpectrumSamples * bin_width);
            add_fixed(m_spec[size_t(pixel) * m_bins + b], v, m_inv_quantum_spec);
        }
    }
}

void Film::set_samples_done(int done, int nominal) {
    if (done < 1 || nominal < 1) throw std::invalid_argument("Film::set_samples_done: counts must be >= 1");
    m_read_scale = done == nominal ? 1.0 : double(nominal) / double(done);
    m_pixel_scale.clear();
}

void Film::set_samples_per_pixel(std::vector<uint32_t> samples, int nominal) {
    if (samples.size() != size_t(m_width) * m_height || nominal < 1)
        throw std::invalid_argument("Film::set_samples_per_pixel: one count per pixel, nominal >= 1");
    m_pixel_scale.resize(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) m_pixel_scale[i] = samples[i] ? double(nominal) / samples[i] : 0.0;
    m_read_scale = 1.0;
}

// Accumulators of `channels` per pixel read as means over spp samples (per pixel when set).
ImageF Film::read(const std::atomic<int64_t>* cells, int channels, double quantum, int spp) const {
    ImageF img(m_width, m_height, channels);
    const double k = quantum / spp * m_read_scale;
    const size_t n = size_t(m_width) * m_height;
    for (size_t p = 0; p < n; ++p) {
        const double kp = m_pixel_scale.empty() ? k : k * m_pixel_scale[p];
        for (int c = 0; c < channels; ++c) {
            const size_t i = p * channels + c;
            img.data[i] = static_cast<float>(cells[i].load() * kp);
        }
    }
    return img;
}

ImageF Film::xyz(int spp) const { return read(m_xyz.get(), 3, m_quantum_xyz, spp); }

ImageF Film::spectral(int spp) const {
    if (m_bins == 0) return ImageF(m_width, m_height, 1);
    return read(m_spec.get(), m_bins, m_quantum_spec, spp);
}

std::vector<float> Film::bin_centers_nm() const {
    std::vector<float> c(m_bins);
    for (int b = 0; b < m_bins; ++b) c[b] = m_range.min_nm + (b + 0.5f) * m_range.width() / m_bins;
    return c;
}

uint64_t Film::checksum() const {
    uint64_t h = 0;
    const size_t n = size_t(m_width) * m_height;
    for (size_t i = 0; i < 3 * n; ++i) h = h * 1099511628211ull + static_cast<uint64_t>(m_xyz[i].load());
    for (size_t i = 0; m_spec && i < m_bins * n; ++i)
        h = h * 1099511628211ull + static_cast<uint64_t>(m_spec[i].load());
    for (size_t i = 0; m_half && i < n; ++i) h = h * 1099511628211ull + static_cast<uint64_t>(m_half[i].load());
    return h;
}

void Film::merge(const Film& o) {
    const size_t n = size_t(m_width) * m_height;
    for (size_t i = 0; i < 3 * n; ++i) m_xyz[i].fetch_add(o.m_xyz[i].load(), std::memory_order_relaxed);
    for (size_t i = 0; m_spec && o.m_spec && i < m_bins * n; ++i)
        m_spec[i].fetch_add(o.m_spec[i].load(), std::memory_order_relaxed);
    for (size_t i = 0; m_half && o.m_half && i < n; ++i)
        m_half[i].fetch_add(o.m_half[i].load(), std::memory_order_relaxed);
    if (o.overflowed()) m_overflow = true;
}

std::vector<int64_t> Film::raw_accumulators() const {
    const size_t n = size_t(m_width) * m_height;
    std::vector<int64_t> raw((3 + m_bins + (m_half ? 1 : 0)) * n);
    for (size_t i = 0; i < 3 * n; ++i) raw[i] = m_xyz[i].load(std::memory_order_relaxed);
    for (size_t i = 0; m_spec && i < m_bins * n; ++i) raw[3 * n + i] = m_spec[i].load(std::memory_order_relaxed);
    for (size_t i = 0; m_half && i < n; ++i) raw[(3 + m_bins) * n + i] = m_half[i].load(std::memory_order_relaxed);
    return raw;
}

void Film::add_raw_accumulators(const std::vector<int64_t>& raw) {
    const size_t n = size_t(m_width) * m_height;
    if (raw.size() != (3 + m_bins + (m_half ? 1 : 0)) * n)
        throw std::invalid_argument("Film::add_raw_accumulators: size mismatch");
    for (size_t i = 0; i < 3 * n; ++i) m_xyz[i].fetch_add(raw[i], std::memory_order_relaxed);
    for (size_t i = 0; m_spec && i < m_bins * n; ++i) m_spec[i].fetch_add(raw[3 * n + i], std::memory_order_relaxed);
    for (size_t i = 0; m_half && i < n; ++i) m_half[i].fetch_add(raw[(3 + m_bins) * n + i], std::memory_order_relaxed);
}

size_t Film::memory_bytes() const {
    return size_t(m_width) * m_height * (3 + m_bins + (m_half ? 1 : 0)) * sizeof(int64_t);
}

}  // namespace vitrail::render
