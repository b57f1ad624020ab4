// Photon mapping figures (docs/photon-mapping.md): photons traced and stored per second on the
// built-in nave, map build time and memory per million photons for the hash grid (used) and a
// nanoflann kd tree (the alternative measured), query times for fixed-radius and k-nearest
// estimates, and the equal-time RMSE of sppm and path against a long path reference on a small
// nave render (and on a glass sphere's caustic once the dielectric material exists).
// Figures only, no assertions.
#include <benchmark/benchmark.h>

#include <nanoflann.hpp>

#include <cmath>
#include <cstdio>

#include "vitrail/core/error.h"
#include "vitrail/core/rng.h"
#include "vitrail/render/photon/photon_map.h"
#include "vitrail/render/photon/photon_renderer.h"
#include "vitrail/render/photon/photon_tracer.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;
using render::photon::Photon;
using render::photon::PhotonMap;

namespace {

scene::Scene& nave() {
    static scene::Scene s = [] {
        scene::Scene n = scene::load_builtin_nave(2);
        n.camera.width = 48;
        n.camera.height = 27;
        n.camera.prepare();
        return n;
    }();
    return s;
}

const std::vector<Photon>& nave_photons() {
    static const std::vector<Photon> v = [] {
        render::photon::PhotonEmitter em(nave());
        render::photon::PhotonTraceOptions to;
        to.photons = 400000;
        to.max_depth = 8;
        to.global_flags = 0xff;
        return render::photon::trace_photons(nave(), em, to).global;
    }();
    return v;
}

constexpr float kRadius = 0.4f;

void BM_TracePhotons(benchmark::State& state) {
    render::photon::PhotonEmitter em(nave());
    render::photon::PhotonTraceOptions to;
    to.photons = static_cast<uint64_t>(state.range(0));
    to.global_flags = 0xff;
    to.caustic_map = true;
    uint64_t stored = 0, shot = 0;
    double secs = 0;
    for (auto _ : state) {
        auto r = render::photon::trace_photons(nave(), em, to);
        stored += r.global.size();
        shot += r.shot;
        secs += r.trace_s;
    }
    state.counters["photons_per_s"] = shot / secs;
    state.counters["stored_per_s"] = stored / secs;
    state.counters["stored_per_shot"] = double(stored) / shot;
}
BENCHMARK(BM_TracePhotons)->Arg(200000)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_BuildHashGrid(benchmark::State& state) {
    const auto& v = nave_photons();
    size_t bytes = 0;
    for (auto _ : state) {
        PhotonMap m(v, kRadius);
        bytes = m.memory_bytes();
        benchmark::DoNotOptimize(m.size());
    }
    state.counters["photons"] = double(v.size());
    state.counters["MB_per_Mphoton"] = bytes / double(v.size());  // bytes/photon = MB per million
}
BENCHMARK(BM_BuildHashGrid)->Unit(benchmark::kMillisecond);

struct Cloud {
    const std::vector<Photon>* v;
    size_t kdtree_get_point_count() const { return v->size(); }
    float kdtree_get_pt(size_t i, size_t d) const { return (*v)[i].p[d]; }
    template <class B>
    bool kdtree_get_bbox(B&) const {
        return false;
    }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, uint32_t>;

void BM_BuildKdTree(benchmark::State& state) {
    const auto& v = nave_photons();
    Cloud c{&v};
    for (auto _ : state) {
        KdTree t(3, c, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        benchmark::DoNotOptimize(t.root_node);
    }
    // The tree's nodes and index (the photons themselves stay in their array).
    KdTree t(3, c, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    state.counters["MB_per_Mphoton"] = (t.usedMemory(t) + v.size() * sizeof(Photon)) / double(v.size());
}
BENCHMARK(BM_BuildKdTree)->Unit(benchmark::kMillisecond);

std::vector<Vec3f> query_points() {
    const auto& v = nave_photons();
    std::vector<Vec3f> q;
    for (size_t i = 0; i < v.size(); i += 97) q.push_back(v[i].position());
    return q;
}

void BM_QueryHashGrid(benchmark::State& state) {
    const int k = static_cast<int>(state.range(0));
    PhotonMap m(nave_photons(), kRadius);
    const auto q = query_points();
    std::vector<const Photon*> out;
    float r2;
    size_t found = 0;
    for (auto _ : state)
        for (const Vec3f& p : q) {
            // All groups, as the kd tree does not split by wavelength group.
            for (int g = 0; g < render::photon::kWavelengthGroups; ++g) {
                m.query({p, kRadius, k, static_cast<uint8_t>(g)}, out, r2);
                found += out.size();
            }
        }
    state.counters["queries_per_s"] =
        benchmark::Counter(double(q.size()) * state.iterations(), benchmark::Counter::kIsRate);
    state.counters["found_per_query"] = double(found) / (q.size() * state.iterations());
}
BENCHMARK(BM_QueryHashGrid)->Arg(0)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_QueryKdTree(benchmark::State& state) {
    const int k = static_cast<int>(state.range(0));
    const auto& v = nave_photons();
    Cloud c{&v};
    KdTree t(3, c, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    const auto q = query_points();
    std::vector<std::pair<uint32_t, float>> hits;
    std::vector<uint32_t> idx(16 * 50);
    std::vector<float> d2(16 * 50);
    size_t found = 0;
    for (auto _ : state)
        for (const Vec3f& p : q) {
            const float pt[3] = {p.x, p.y, p.z};
            if (k == 0) {
                found += t.radiusSearch(pt, kRadius * kRadius, hits, nanoflann::SearchParams(32, 0, false));
            } else {
                // k per group over 16 groups: the same number of photons as the grid's queries.
                found += t.knnSearch(pt, 16 * k, idx.data(), d2.data());
            }
        }
    state.counters["queries_per_s"] =
        benchmark::Counter(double(q.size()) * state.iterations(), benchmark::Counter::kIsRate);
    state.counters["found_per_query"] = double(found) / (q.size() * state.iterations());
}
BENCHMARK(BM_QueryKdTree)->Arg(0)->Arg(50)->Unit(benchmark::kMillisecond);

double rmse_rel(const ImageF& a, const ImageF& ref) {
    double s = 0, m = 0;
    for (size_t i = 1; i < a.data.size(); i += 3) {
        s += double(a.data[i] - ref.data[i]) * (a.data[i] - ref.data[i]);
        m += ref.data[i];
    }
    const double n = a.data.size() / 3.0;
    return std::sqrt(s / n) / (m / n);
}

struct Timed {
    ImageF img;
    double s;
};
Timed render_timed(const scene::Scene& s) {
    render::RenderOptions ro;
    render::RenderStats st;
    const double t0 = render::now_s();
    auto f = render::render_image(s, ro, st);
    return {f->xyz(s.settings.spp), render::now_s() - t0};
}

// Equal time: sppm with a time limit, then path with as many samples as fit in that time.
void equal_time(benchmark::State& state, scene::Scene& s, int ref_spp, double seconds, uint64_t photons) {
    for (auto _ : state) {
        s.settings.integrator = scene::IntegratorKind::Path;
        s.settings.spp = ref_spp;
        s.settings.seed = 12345;
        const Timed ref = render_timed(s);
        s.settings.seed = 0;
        s.settings.integrator = scene::IntegratorKind::Sppm;
        s.settings.photon.photons = photons;
        s.settings.photon.time_limit_s = seconds;
        const Timed sppm = render_timed(s);
        s.settings.integrator = scene::IntegratorKind::Path;
        s.settings.spp = std::max(1, static_cast<int>(std::lround(ref_spp * sppm.s / ref.s)));
        const Timed path = render_timed(s);
        state.counters["ref_s"] = ref.s;
        state.counters["sppm_s"] = sppm.s;
        state.counters["path_s"] = path.s;
        state.counters["path_spp"] = s.settings.spp;
        state.counters["rmse_rel_sppm"] = rmse_rel(sppm.img, ref.img);
        state.counters["rmse_rel_path"] = rmse_rel(path.img, ref.img);
    }
}

void BM_EqualTimeNave(benchmark::State& state) { equal_time(state, nave(), 1024, 4.0, 25000); }
BENCHMARK(BM_EqualTimeNave)->Unit(benchmark::kSecond)->Iterations(1);

void BM_EqualTimeCaustic(benchmark::State& state) {
    geometry::TriangleMesh plane;
    plane.positions = {{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}};
    plane.indices = {0, 1, 2, 0, 2, 3};
    plane.material = {0, 0};
    plane.material_names = {"floor"};
    geometry::TriangleMesh sphere;
    const int nu = 48, nv = 24;
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            const float th = kPi * j / nv, ph = 2 * kPi * i / nu;
            const Vec3f n{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
            sphere.positions.push_back(Vec3f{0, 0, 0.5f} + n * 0.4f);
            sphere.normals.push_back(n);
        }
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const uint32_t a = j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
            if (j > 0) sphere.indices.insert(sphere.indices.end(), {a, c, b});
            if (j < nv - 1) sphere.indices.insert(sphere.indices.end(), {b, c, d});
        }
    sphere.material.assign(sphere.indices.size() / 3, 0);
    sphere.material_names = {"glass"};
    nlohmann::json j = {
        {"vitrail", 1},
        {"camera",
         {{"eye", {0, -1.5, 2.5}},
          {"look_at", {0, 0, 0.2}},
          {"up", {0, 0, 1}},
          {"fov_deg", 35},
          {"width", 32},
          {"height", 32}}},
        {"render", {{"max_depth", 12}}},
        {"materials",
         {{"floor", {{"type", "diffuse"}, {"reflectance", 0.8}}}, {"glass", {{"type", "dielectric"}, {"ior", 1.5}}}}},
        {"meshes", nlohmann::json::array({{{"file", "plane"}}, {{"file", "sphere"}}})},
        {"lights",
         nlohmann::json::array(
             {{{"type", "sun"}, {"direction", {0.2, -0.3, 1}}, {"irradiance", 1.0}, {"angular_diameter_deg", 2}}})}};
    scene::Scene s;
    try {
        s = scene::load_scene_json(j, "caustic", ".", {{"plane", plane}, {"sphere", sphere}});
    } catch (const InputError& e) {
        state.SkipWithError(e.what());
        for (auto _ : state) {
        }
        return;
    }
    equal_time(state, s, 4096, 4.0, 100000);
}
BENCHMARK(BM_EqualTimeCaustic)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
