// Film accumulation under concurrency: int64 fixed-point atomics (vitrail's film) against the
// paper's spin-lock per output cell (float XYZ behind a per-pixel lock), and the cost of one
// Film::add (spectrum -> XYZ at 4 wavelengths + 3 atomic adds). Random pixels of a 960x540
// image, 1 and 2 threads.
#include <benchmark/benchmark.h>

#include <atomic>
#include <memory>
#include <vector>

#include "vitrail/core/rng.h"
#include "vitrail/render/film.h"

using namespace vitrail;

namespace {
constexpr int kW = 960, kH = 540;

struct SpinFilm {
    std::vector<std::atomic_flag> locks = std::vector<std::atomic_flag>(size_t(kW) * kH);
    std::vector<float> xyz = std::vector<float>(size_t(kW) * kH * 3);
    void add(uint32_t p, float x, float y, float z) {
        while (locks[p].test_and_set(std::memory_order_acquire)) {
        }
        xyz[3 * p] += x;
        xyz[3 * p + 1] += y;
        xyz[3 * p + 2] += z;
        locks[p].clear(std::memory_order_release);
    }
};

struct AtomicFilm {
    std::unique_ptr<std::atomic<int64_t>[]> xyz = std::make_unique<std::atomic<int64_t>[]>(size_t(kW) * kH * 3);
    void add(uint32_t p, float x, float y, float z) {
        xyz[3 * p].fetch_add(std::llround(x * 0x1p20), std::memory_order_relaxed);
        xyz[3 * p + 1].fetch_add(std::llround(y * 0x1p20), std::memory_order_relaxed);
        xyz[3 * p + 2].fetch_add(std::llround(z * 0x1p20), std::memory_order_relaxed);
    }
};

SpinFilm g_spin;
AtomicFilm g_atomic;

template <typename FilmT>
void deposit(benchmark::State& state, FilmT& film) {
    KeyedRng rng{KeyedRng::make_stream(1, static_cast<uint64_t>(state.thread_index()), 0)};
    for (auto _ : state) {
        const uint32_t p = static_cast<uint32_t>(rng.next() * (kW * kH - 1));
        film.add(p, 0.5f, 0.6f, 0.7f);
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_SpinLockPerPixel(benchmark::State& s) { deposit(s, g_spin); }
void BM_Int64Atomics(benchmark::State& s) { deposit(s, g_atomic); }
BENCHMARK(BM_SpinLockPerPixel)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_Int64Atomics)->Threads(1)->Threads(2)->UseRealTime();

void BM_FilmAdd(benchmark::State& state) {
    static render::Film film(kW, kH, 1000.0, spectral::Observer::cie1931(), {360, 830});
    KeyedRng rng{KeyedRng::make_stream(2, static_cast<uint64_t>(state.thread_index()), 0)};
    const auto w = spectral::SampledWavelengths::sample_uniform(0.37f, {360, 830});
    spectral::SampledSpectrum L(0.3f);
    for (auto _ : state) {
        const uint32_t p = static_cast<uint32_t>(rng.next() * (kW * kH - 1));
        film.add(p, 0, L, w);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FilmAdd)->Threads(1)->Threads(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
