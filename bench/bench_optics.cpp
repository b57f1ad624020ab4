// Optics hot-path costs: ns per call of BSDF eval/sample at the path's 4 wavelengths (the classes
// the renderer's materials run, scene/materials/) and of the Fresnel reflectance per
// wavelength. Prints figures, asserts nothing.
#include <benchmark/benchmark.h>

#include <vector>

#include "vitrail/core/rng.h"
#include "vitrail/optics/conductor.h"
#include "vitrail/optics/dielectric.h"
#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/lambertian.h"
#include "vitrail/optics/thin_glass.h"

namespace {

using namespace vitrail;
using namespace vitrail::optics;

// A fixed set of (wo, wi, u) so every benchmark sees the same inputs.
struct Inputs {
    std::vector<Vec3f> wo, wi;
    std::vector<float> u;
    std::vector<spectral::SampledWavelengths> lambdas;
    Inputs() {
        for (int i = 0; i < 1024; ++i) {
            KeyedRng r{KeyedRng::make_stream(1, i, 0)};
            auto dir = [&](bool up) {
                const float z = 0.05f + 0.95f * r.next(), phi = 2.0f * kPi * r.next();
                const float s = std::sqrt(1.0f - z * z);
                return Vec3f(s * std::cos(phi), s * std::sin(phi), up ? z : -z);
            };
            wo.push_back(dir(true));
            wi.push_back(dir(i % 4 != 0));  // a quarter transmitted
            for (int k = 0; k < 3; ++k) u.push_back(r.next());
            lambdas.push_back(spectral::SampledWavelengths::sample_uniform(r.next(), {360.0f, 830.0f}));
        }
    }
};
const Inputs& inputs() {
    static const Inputs in;
    return in;
}

template <typename Bsdf>
void run_eval(benchmark::State& state, const Bsdf& b) {
    const Inputs& in = inputs();
    size_t i = 0;
    for (auto _ : state) {
        const size_t j = i++ & 1023;
        benchmark::DoNotOptimize(b.eval(in.wo[j], in.wi[j], in.lambdas[j]));
    }
    state.SetItemsProcessed(state.iterations());
}

template <typename Bsdf>
void run_sample(benchmark::State& state, const Bsdf& b) {
    const Inputs& in = inputs();
    size_t i = 0;
    for (auto _ : state) {
        const size_t j = i++ & 1023;
        benchmark::DoNotOptimize(b.sample(in.wo[j], in.u[3 * j], {in.u[3 * j + 1], in.u[3 * j + 2]}, in.lambdas[j]));
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_ConductorRoughEval(benchmark::State& s) {
    run_eval(s, ConductorBsdf::from_roughness(named_material("gold"), 0.4f));
}
void BM_ConductorRoughSample(benchmark::State& s) {
    run_sample(s, ConductorBsdf::from_roughness(named_material("gold"), 0.4f));
}
void BM_ConductorSmoothSample(benchmark::State& s) {
    run_sample(s, ConductorBsdf::from_roughness(named_material("gold"), 0.0f));
}
void BM_DielectricRoughEval(benchmark::State& s) {
    run_eval(s, DielectricBsdf::from_roughness(named_material("glass/soda-lime"), 0.4f));
}
void BM_DielectricRoughSample(benchmark::State& s) {
    run_sample(s, DielectricBsdf::from_roughness(named_material("glass/soda-lime"), 0.4f));
}
void BM_DielectricSmoothSample(benchmark::State& s) {
    run_sample(s, DielectricBsdf::from_roughness(named_material("glass/BK7"), 0.0f));
}
void BM_ThinGlassSample(benchmark::State& s) {
    run_sample(s, ThinGlassBsdf(&named_material("glass/soda-lime-green"), 0.004f));
}
void BM_ThinGlassFixedSample(benchmark::State& s) {
    run_sample(s, ThinGlassBsdf::fixed(SampledSpectrum(0.08f), SampledSpectrum(0.85f)));
}
void BM_LambertianEval(benchmark::State& s) { run_eval(s, LambertianBsdf(0.6f)); }
void BM_LambertianSample(benchmark::State& s) { run_sample(s, LambertianBsdf(0.6f)); }

// One wavelength: the float complex fast path and the exact double version.
void BM_FresnelConductorFloat(benchmark::State& state) {
    const Inputs& in = inputs();
    size_t i = 0;
    for (auto _ : state) {
        const size_t j = i++ & 1023;
        benchmark::DoNotOptimize(fr_conductor(in.wo[j].z, 0.32f, 2.6f));
    }
}
void BM_FresnelExactDouble(benchmark::State& state) {
    const Inputs& in = inputs();
    size_t i = 0;
    for (auto _ : state) {
        const size_t j = i++ & 1023;
        benchmark::DoNotOptimize(fresnel_exact(in.wo[j].z, 1.0, {0.32, 2.6}));
    }
}
void BM_FresnelDielectricFloat(benchmark::State& state) {
    const Inputs& in = inputs();
    size_t i = 0;
    for (auto _ : state) {
        const size_t j = i++ & 1023;
        benchmark::DoNotOptimize(fr_dielectric(in.wo[j].z, 1.52f));
    }
}

BENCHMARK(BM_ConductorRoughEval);
BENCHMARK(BM_ConductorRoughSample);
BENCHMARK(BM_ConductorSmoothSample);
BENCHMARK(BM_DielectricRoughEval);
BENCHMARK(BM_DielectricRoughSample);
BENCHMARK(BM_DielectricSmoothSample);
BENCHMARK(BM_ThinGlassSample);
BENCHMARK(BM_ThinGlassFixedSample);
BENCHMARK(BM_LambertianEval);
BENCHMARK(BM_LambertianSample);
BENCHMARK(BM_FresnelConductorFloat);
BENCHMARK(BM_FresnelExactDouble);
BENCHMARK(BM_FresnelDielectricFloat);

}  // namespace

BENCHMARK_MAIN();
