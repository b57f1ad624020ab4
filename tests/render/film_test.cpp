// render/film.h: the fixed-point film. A deposit becomes an integer number of quanta (2^-32 of
// the reference luminance), so sums are exact and order-free; a deposit too large for the
// accumulator, or a sum past int64, is reported by overflowed() instead of wrapping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vitrail/render/film.h"
#include "vitrail/spectral/observer.h"

namespace vitrail::render {
namespace {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

const spectral::WavelengthRange kRange{360, 830};

SampledWavelengths hero(float u) { return SampledWavelengths::sample_uniform(u, kRange); }

// The largest of X, Y, Z (cd/m^2 scale) of one deposit of radiance L at wavelengths w, and its channel.
double largest(const SampledSpectrum& L, const SampledWavelengths& w, int* channel) {
    const spectral::Xyz c = spectral::Observer::cie1931().to_xyz(L, w);
    const double v[3] = {c.x, c.y, c.z};
    *channel = int(std::max_element(v, v + 3) - v);
    return v[*channel];
}

TEST(Film, DepositIsRoundedToTheQuantum) {
    const double ref = 100.0, quantum = ref * 0x1p-32;
    Film film(1, 1, ref, spectral::Observer::cie1931(), kRange);
    const SampledWavelengths w = hero(0.41f);
    const SampledSpectrum L(0.01f);
    int c = 0;
    const double y = largest(L, w, &c);
    ASSERT_GT(y, 1000 * quantum);
    film.add(0, 0, L, w);
    EXPECT_NEAR(film.xyz(1).data[c], y, 0.5 * quantum + 1e-7 * y);  // float image: 24-bit mantissa
    // A contribution below half a quantum in every channel adds nothing.
    Film tiny(1, 1, ref, spectral::Observer::cie1931(), kRange);
    const float scale = static_cast<float>(0.4 * quantum / y);
    tiny.add(0, 0, SampledSpectrum(0.01f * scale), w);
    EXPECT_EQ(tiny.checksum(), 0u);
    EXPECT_EQ(tiny.xyz(1).data[1], 0.0f);
    EXPECT_FALSE(tiny.overflowed());
}

TEST(Film, SumsAreExactAndOrderFree) {
    Film a(2, 1, 10.0, spectral::Observer::cie1931(), kRange, 4),
        b(2, 1, 10.0, spectral::Observer::cie1931(), kRange, 4);
    const int n = 1000;
    for (int i = 0; i < n; ++i) a.add(i % 2, 0, SampledSpectrum(0.001f * (1 + i % 7)), hero((i + 0.5f) / n));
    for (int i = n - 1; i >= 0; --i) b.add(i % 2, 0, SampledSpectrum(0.001f * (1 + i % 7)), hero((i + 0.5f) / n));
    EXPECT_EQ(a.checksum(), b.checksum());
    // n identical deposits read as n samples: exactly one deposit's value.
    Film one(1, 1, 10.0, spectral::Observer::cie1931(), kRange),
        many(1, 1, 10.0, spectral::Observer::cie1931(), kRange);
    one.add(0, 0, SampledSpectrum(0.002f), hero(0.7f));
    for (int i = 0; i < 64; ++i) many.add(0, 0, SampledSpectrum(0.002f), hero(0.7f));
    EXPECT_EQ(one.xyz(1).data, many.xyz(64).data);
    // Raw accumulators: merge, and set_samples_done reads 32 samples as 64.
    Film sum(2, 1, 10.0, spectral::Observer::cie1931(), kRange, 4);
    sum.add_raw_accumulators(a.raw_accumulators());
    sum.merge(b);
    EXPECT_NE(sum.checksum(), a.checksum());
    Film half(1, 1, 10.0, spectral::Observer::cie1931(), kRange);
    for (int i = 0; i < 32; ++i) half.add(0, 0, SampledSpectrum(0.002f), hero(0.7f));
    half.set_samples_done(32, 64);
    EXPECT_EQ(half.xyz(64).data, one.xyz(1).data);
    half.set_samples_done(64, 64);
    EXPECT_EQ(half.xyz(64).data[1] * 2, one.xyz(1).data[1]);
}

TEST(Film, OverflowIsReportedNotWrapped) {
    const SampledWavelengths w = hero(0.5f);
    const SampledSpectrum L(1.0f);
    int c = 0;
    const double y = largest(L, w, &c);
    // A reference whose quantum makes one deposit 0.9 x 2^62 quanta: two fit in int64, three do not.
    const double ref = y / (0.9 * 0x1p62) * 0x1p32;
    Film film(1, 1, ref, spectral::Observer::cie1931(), kRange);
    film.add(0, 0, L, w);
    film.add(0, 0, L, w);
    EXPECT_FALSE(film.overflowed());
    EXPECT_NEAR(film.xyz(2).data[c], y, 1e-6 * y);
    film.add(0, 0, L, w);
    EXPECT_TRUE(film.overflowed());
    // One deposit beyond 2^62 quanta is refused (and reported) whole.
    Film big(1, 1, ref / 4, spectral::Observer::cie1931(), kRange);
    big.add(0, 0, L, w);
    EXPECT_TRUE(big.overflowed());
    EXPECT_EQ(big.checksum(), 0u);
}

// The odd half of each pixel's samples (the noise estimate's, render/noise.h): the luminance of
// the odd-numbered samples, in the same quanta as the total (the even half is the difference,
// exactly), carried by raw_accumulators, merge and luminance_copy; and per-pixel sample counts,
// each pixel read as the mean of its own samples.
TEST(Film, OddHalfAndPerPixelMeans) {
    Film film(2, 1, 1.0, spectral::Observer::cie1931(), kRange, /*spectral_bins=*/2, /*halves=*/true);
    ASSERT_TRUE(film.has_halves());
    const SampledWavelengths w = hero(0.3f);
    double y[4];
    for (uint32_t i = 0; i < 4; ++i) {
        const SampledSpectrum L(0.001f * (1 + i));
        y[i] = spectral::Observer::cie1931().to_xyz(L, w).y;
        film.add(0, i, L, w);
        if (i < 2) film.add(1, i, L, w);
    }
    const double q = 0x1p-32;
    EXPECT_NEAR(film.luminance_sum(0), y[0] + y[1] + y[2] + y[3], 4 * q);
    EXPECT_NEAR(film.odd_luminance_sum(0), y[1] + y[3], 2 * q);
    EXPECT_NEAR(film.odd_luminance_sum(1), y[1], q);
    // Pixel 0 holds 4 samples, pixel 1 holds 2: each is its own mean, read as of 8 nominal.
    film.set_samples_per_pixel({4, 2}, 8);
    const ImageF xyz = film.xyz(8);
    EXPECT_NEAR(xyz.data[1], (y[0] + y[1] + y[2] + y[3]) / 4, 1e-6);
    EXPECT_NEAR(xyz.data[3 + 1], (y[0] + y[1]) / 2, 1e-6);
    // The halves travel with the accumulators.
    const auto raw = film.raw_accumulators();
    EXPECT_EQ(raw.size(), 2u * (3 + 2 + 1));
    Film copy(2, 1, 1.0, spectral::Observer::cie1931(), kRange, 2, true);
    copy.add_raw_accumulators(raw);
    EXPECT_EQ(copy.checksum(), film.checksum());
    EXPECT_EQ(film.luminance_copy()->odd_luminance_sum(0), film.odd_luminance_sum(0));
    Film none(2, 1, 1.0, spectral::Observer::cie1931(), kRange, 2);
    EXPECT_THROW(none.add_raw_accumulators(raw), std::invalid_argument);
}

}  // namespace
}  // namespace vitrail::render
