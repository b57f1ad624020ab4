// Domain decomposition figures (docs/ddm.md "Benchmark") at this machine's scale: the paper's Table 1 grid
// (threads {1, 2} x sub-domains {1, 2, 4, 8}) in threads mode with CPU time, hand-overs per
// path, bytes per ray, busy imbalance and resident sub-model memory per K; virtual ranks
// {1, 2, 4} (round-robin owners and owners by cost) with a modelled GigE cluster time at 2, 16, 64 and 128
// threads per node; swapping overhead under
// budgets of 1/2, 1/4, 1/8 of the scene. Prints figures, asserts nothing.
//
//   bench_ddm [--bays N] [--segments S] [--width W] [--height H] [--spp S] [--disk-mib-s B]
//             [--only table|swap] [--repeat N] [--swap-domains K] [--budget-div D]
//             [--real-disk 0|1] [benchmark flags]
//
// --segments is the nave generator's curve tessellation (triangles grow as its square):
// 24 bays x 12 segments = 258 k triangles (default), x 48 segments = 3.0 M triangles.
//
// Cluster model (docs/ddm.md "Benchmark", assumed GigE figures): rank r owns the sub-domains k % R == r;
// its compute is the measured CPU time of the whole render times its share of BVH queries,
// divided by the threads per node; its traffic is the hand-overs between sub-domains of
// different owners (96-byte records, counted), in 64 KiB messages costing 50 us each plus
// bytes / 117 MB/s. Bounds: max_r max(cpu_r, comm_r) (perfect overlap) and
// max_r (cpu_r + comm_r) (none).
//
// Swapping (how the I/O is kept honest): the K sub-model files are written once to a
// temporary folder, then before every budgeted run each file is fdatasync'ed and dropped from
// the page cache (posix_fadvise DONTNEED), and the loader drops each file again after reading
// it, so every load (a reload after an eviction too) reads the disk. 'emul' rows also hold
// each load until file bytes / --disk-mib-s has elapsed since it began (read and BVH build
// overlap that time: a load takes max(bytes / bandwidth, read + build)); 'disk' rows read at
// this machine's disk speed. Each budgeted run is compared with an in-core run made just
// before it (the machine is shared: medians of --repeat pairs); wall_s is the trace phase,
// cpu_s the process CPU time (workers, loader, Embree builds), cpu_x its ratio to in-core.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iterator>
#include <string>

#include <benchmark/benchmark.h>

#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/owners.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/ddm/route.h"
#include "vitrail/render/path_state.h"
#include "vitrail/scene/nave.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

namespace {

struct Args {
    int bays = 24, segments = 12, width = 160, height = 120, spp = 4, repeat = 3, swap_domains = 16;
    double disk_mib_s = 200;
    bool real_disk = true;
    int budget_div =
        0;  // 0: budgets 1/2, 1/4, 1/8; else only 1/budget_div  // also the rows at this machine's disk speed
    std::string only;  // "", "table" or "swap"
};

double process_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// Writes back and drops a file's pages from the page cache, so that the next read goes to
// the disk (posix_fadvise DONTNEED only drops clean pages: fdatasync first).
void drop_page_cache(const std::filesystem::path& file) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0) return;
    (void)::fdatasync(fd);
    (void)::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
}

struct RunFigures {
    double wall_s = 0, cpu_s = 0, process_cpu_s = 0, imbalance = 1;
    double render_s = 0;  // sub-model set-up (reads and BVH builds from files) plus the trace phase
    uint64_t camera = 0, rays = 0, queries = 0, handovers = 0, loads = 0, evictions = 0, spilled = 0, bytes_loaded = 0;
    double io_stall_s = 0;
    int64_t peak_resident = 0;
    uint64_t checksum = 0;
    ddm::DdmCounters counters;
};

// One render over `src`; wall_s is the trace phase (sub-model set-up excluded), cpu_s the
// workers' thread CPU time, process_cpu_s every thread's (loader and Embree builds included).
RunFigures run(const scene::Scene& s, ddm::SubModelSource src, int threads, int64_t budget = 0, double disk = 0) {
    ddm::DdmOptions o;
    o.memory_budget_bytes = budget;
    o.emulated_disk_mib_s = disk;
    render::RenderOptions ro;
    ro.threads = threads;
    render::RenderStats st;
    RunFigures f;
    const double c0 = process_cpu_s();
    f.checksum = ddm::render_domains(s, src, ro, o, st, &f.counters)->checksum();
    f.process_cpu_s = process_cpu_s() - c0;
    f.wall_s = st.phase_s["trace"];
    f.render_s = st.phase_s["sub_models"] + f.wall_s;
    const auto& j = st.extra["ddm"];
    f.cpu_s = j["cpu_s"].get<double>();
    f.imbalance = j["busy_imbalance"].get<double>();
    f.camera = st.camera_rays;
    f.rays = st.rays;
    f.queries = f.counters.sd_queries;
    f.handovers = f.counters.handovers;
    f.loads = f.counters.loads;
    f.evictions = f.counters.evictions;
    f.spilled = f.counters.spilled_records;
    f.bytes_loaded = f.counters.bytes_loaded;
    f.io_stall_s = f.counters.io_stall_s;
    f.peak_resident = f.counters.peak_resident_bytes;
    return f;
}

RunFigures run_in_core(const scene::Scene& s, ddm::Partition& p, int threads) {
    ddm::SubModelSource src;
    src.directory = &p.directory;
    src.in_memory = &p.sub_models;
    return run(s, src, threads);
}

// The ranks of the sub-domains (ddm/owners.h): a split sub-domain's work and the records in it
// count half on each owner.
void modelled_cluster(const RunFigures& f, int K, int R, const ddm::OwnerMap& owners, int threads_per_node,
                      double* bound_overlap, double* bound_serial, double* bytes_per_path, double* rank_imbalance) {
    std::vector<double> cpu(R, 0.0), bytes(R, 0.0);
    const double per_query = f.queries ? f.cpu_s / f.queries : 0;
    const std::vector<int>& owner = owners.first;
    for (int k = 0; k < K; ++k) {
        const double c = f.counters.queries_per_sd[k] * per_query / threads_per_node;
        const int s = owners.second[k];
        cpu[owner[k]] += s < 0 ? c : c / 2;
        if (s >= 0) cpu[s] += c / 2;
    }
    double inter = 0;
    if (!f.counters.handover_matrix.empty())
        for (int a = 0; a < K; ++a)
            for (int b = 0; b < K; ++b)
                // A record in a is on each of a's owners alike; it stays when that rank owns b.
                for (int ra : {owners.first[a], owners.second[a]}) {
                    if (ra < 0 || owners.owns(b, ra)) continue;
                    const double n = f.counters.handover_matrix[size_t(a) * K + b] * sizeof(render::PathState) /
                                     (owners.second[a] < 0 ? 1 : 2);
                    bytes[ra] += n;
                    inter += n;
                }
    *bound_overlap = *bound_serial = 0;
    double cmax = 0, csum = 0;
    for (int r = 0; r < R; ++r) {
        const double msgs = std::ceil(bytes[r] / 65536.0);
        const double comm = msgs * 50e-6 + bytes[r] / 117e6;
        *bound_overlap = std::max(*bound_overlap, std::max(cpu[r], comm));
        *bound_serial = std::max(*bound_serial, cpu[r] + comm);
        cmax = std::max(cmax, cpu[r]);
        csum += cpu[r];
    }
    *bytes_per_path = f.camera ? inter / f.camera : 0;
    *rank_imbalance = csum > 0 ? cmax / (csum / R) : 1;
}

// The built-in nave with a chosen tessellation (load_builtin_nave with NaveParams::segments).
scene::Scene build_nave(const Args& a) {
    scene::NaveParams params;
    params.bays = a.bays;
    params.segments = a.segments;
    scene::GeneratedNave nave = scene::generate_nave(params);
    const Json j = scene::nave_scene_json(nave, params, "nave.obj");
    scene::MeshMap mem;
    mem["nave.obj"] = std::move(nave.mesh);
    scene::Scene s = scene::load_scene_json(j, "built-in nave", ".", mem);
    s.camera.width = a.width;
    s.camera.height = a.height;
    s.settings.spp = a.spp;
    s.settings.integrator = scene::IntegratorKind::Path;
    s.camera.prepare();
    return s;
}

void print_table1(const Args& a, const scene::Scene& s, uint64_t* ref) {
    std::printf("Table 1 (threads mode, one process): CPU s = sum of worker thread CPU time\n");
    std::printf("%3s %3s %8s %8s %10s %10s %9s %10s %12s %s\n", "T", "K", "wall_s", "cpu_s", "handovers", "hand/path",
                "B/ray", "imbalance", "max_SD_MiB", "same_image");
    RunFigures by_k[9];
    for (int K : {1, 2, 4, 8}) {
        ddm::Partition p = ddm::partition_scene(s, K);
        for (int T : {1, 2}) {
            const RunFigures f = run_in_core(s, p, T);
            if (T == 1 && K == 1) *ref = f.checksum;
            if (T == 2) by_k[K] = f;
            std::printf("%3d %3d %8.2f %8.2f %10llu %10.2f %9.1f %10.2f %12.2f %s\n", T, K, f.wall_s, f.cpu_s,
                        (unsigned long long)f.handovers, double(f.handovers) / f.camera,
                        double(f.handovers) * sizeof(render::PathState) / f.rays, f.imbalance,
                        p.directory.largest_resident_bytes() / 1048576.0, f.checksum == *ref ? "yes" : "NO");
            std::fflush(stdout);
        }
    }

    std::printf("\nPeak resident memory per K (sub-models, no budget): total and per virtual rank (R = 4)\n");
    std::printf("%3s %12s %12s %12s %10s\n", "K", "total_MiB", "max_SD_MiB", "rank_MiB", "dup_tris");
    for (int K : {1, 2, 4, 8, 16}) {
        const ddm::Partition p = ddm::partition_scene(s, K);
        std::vector<double> rank_b(4, 0.0);
        for (int k = 0; k < K; ++k) rank_b[k % 4] += p.directory.sub_models[k].resident_bytes;
        double rmax = 0;
        for (double b : rank_b) rmax = std::max(rmax, b);
        std::printf("%3d %12.2f %12.2f %12.2f %10llu\n", K, p.directory.total_resident_bytes() / 1048576.0,
                    p.directory.largest_resident_bytes() / 1048576.0, rmax / 1048576.0,
                    (unsigned long long)p.directory.duplicated_triangles());
    }

    // The cluster time at several cores per node (the paper's nodes had 16-128 threads): the
    // same measured work divided by T, the same bytes; at large T the wire bounds it.
    const int node_threads[] = {2, 16, 64, 128};
    std::printf("\nVirtual ranks, modelled GigE cluster time with T threads per node; owners round-robin (rr)\n"
                "or by cost (LPT over this run's BVH queries per sub-domain, hot ones split: the best a pilot can predict)\n");
    std::printf("%3s %3s %6s %12s %12s", "R", "K", "owners", "bytes/path", "rank_imbal");
    for (int T : node_threads) std::printf("  T=%-3d overlap_s no_overlap_s", T);
    std::printf("\n");
    for (int R : {1, 2, 4})
        for (int K : {1, 2, 4, 8}) {
            if (K < R) continue;
            const std::vector<double> cost(by_k[K].counters.queries_per_sd.begin(),
                                           by_k[K].counters.queries_per_sd.end());
            for (int lpt = 0; lpt < (R > 1 ? 2 : 1); ++lpt) {
                const ddm::OwnerMap owner = lpt ? ddm::balanced_owners(cost, R) : ddm::round_robin_owners(K, R);
                for (size_t t = 0; t < std::size(node_threads); ++t) {
                    double bo, bs, bpp, imb;
                    modelled_cluster(by_k[K], K, R, owner, node_threads[t], &bo, &bs, &bpp, &imb);
                    if (t == 0) std::printf("%3d %3d %6s %12.1f %12.2f", R, K, lpt ? "cost" : "rr", bpp, imb);
                    std::printf("  %15.4f %12.4f", bo, bs);
                }
                std::printf("\n");
            }
        }
    std::printf("(measured MPI runs: mpirun -np R vitrail render DIR --stats F.json gives per-rank figures)\n");
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

void print_swapping(const Args& a, const scene::Scene& s, uint64_t ref) {
    const int K = a.swap_domains;
    ddm::Partition p = ddm::partition_scene(s, K);
    const int64_t total = p.directory.total_resident_bytes();
    // The sub-model files, written once, synced, and dropped from the page cache before every
    // run (the loader drops each file again after reading it).
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("vitrail-bench-ddm-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder);
    ddm::Directory dir = p.directory;
    for (int k = 0; k < K; ++k) {
        dir.sub_models[k].file = "sd_" + std::to_string(k) + ".vsm";
        dir.sub_models[k].file_bytes = ddm::write_sub_model(*p.sub_models[k], dir, folder / dir.sub_models[k].file);
    }
    auto drop_all = [&] {
        for (int k = 0; k < K; ++k) drop_page_cache(folder / dir.sub_models[k].file);
    };
    drop_all();
    ddm::SubModelSource files;
    files.directory = &dir;
    files.folder = folder;

    std::printf(
        "\nSwapping under a memory budget (K = %d, T = 2, %.1f MiB resident in all; median of %d runs,\n"
        " each ratio against an in-core run made just before it). Reads are honest: the files are\n"
        " synced and dropped from the page cache (fadvise DONTNEED) before each run and by the loader\n"
        " after each read; 'emul' rows also hold each load until file bytes / %.0f MiB/s has elapsed\n"
        " (read and BVH build overlap it), 'disk' rows read at this machine's disk speed.\n"
        " wall_s, ratio: the trace phase against an in-core one over sub-models already in memory;\n"
        " render_s, r_ratio: the whole render (reading and building the sub-models, then tracing)\n"
        " against an in-core render that reads the same files first, from the same disk.\n",
        K, total / 1048576.0, a.repeat, a.disk_mib_s);
    std::printf("%8s %5s %8s %7s %8s %7s %8s %7s %6s %6s %10s %8s %9s %10s %s\n", "budget", "disk", "wall_s", "ratio",
                "render_s", "r_ratio", "cpu_s", "cpu_x", "loads", "evict", "MiB_loaded", "ms/load", "spilled",
                "io_stall_s", "same_image");
    for (double disk : {a.disk_mib_s, 0.0}) {
        if (disk == 0 && !a.real_disk) continue;
        for (int div : {2, 4, 8}) {
            if (a.budget_div > 0 && div != a.budget_div) continue;
            const int64_t b = total / div;
            const std::string label = "1/" + std::to_string(div);
            if (b < p.directory.largest_resident_bytes()) {
                std::printf("%8s  budget below the largest sub-model\n", label.c_str());
                continue;
            }
            std::vector<double> wall, ratio, whole, whole_ratio, cpu, cpu_x, stall, loads, evict, mib, spilled, ms_load;
            bool same = true;
            for (int r = 0; r < a.repeat; ++r) {
                const RunFigures in_core = run_in_core(s, p, 2);
                drop_all();
                const RunFigures from_files = run(s, files, 2, 0, disk);
                drop_all();
                const RunFigures f = run(s, files, 2, b, disk);
                same = same && f.checksum == ref && in_core.checksum == ref && from_files.checksum == ref;
                wall.push_back(f.wall_s);
                ratio.push_back(f.wall_s / in_core.wall_s);
                whole.push_back(f.render_s);
                whole_ratio.push_back(f.render_s / from_files.render_s);
                cpu.push_back(f.process_cpu_s);
                cpu_x.push_back(f.process_cpu_s / in_core.process_cpu_s);
                stall.push_back(f.io_stall_s);
                loads.push_back(double(f.loads));
                evict.push_back(double(f.evictions));
                mib.push_back(f.bytes_loaded / 1048576.0);
                spilled.push_back(double(f.spilled));
                ms_load.push_back(f.loads ? 1e3 * f.counters.load_s / f.loads : 0.0);
            }
            std::printf("%8s %5s %8.2f %7.2f %8.2f %7.2f %8.2f %7.2f %6.0f %6.0f %10.1f %8.1f %9.0f %10.2f %s\n",
                        label.c_str(), disk > 0 ? "emul" : "disk", median(wall), median(ratio), median(whole),
                        median(whole_ratio), median(cpu), median(cpu_x),
                        median(loads), median(evict), median(mib), median(ms_load), median(spilled), median(stall),
                        same ? "yes" : "NO");
            std::fflush(stdout);
        }
    }
    std::error_code ec;
    std::filesystem::remove_all(folder, ec);
}

void print_tables(const Args& a) {
    const scene::Scene s = build_nave(a);
    std::printf(
        "bench_ddm: generated nave, %d bays, %d segments, %zu triangles, %.1f MiB of mesh arrays; %dx%d, %d spp, "
        "path\n\n",
        a.bays, a.segments, s.stats.triangles, s.stats.mesh_bytes / 1048576.0, a.width, a.height, a.spp);
    std::fflush(stdout);
    uint64_t ref = 0;
    if (a.only.empty() || a.only == "table") print_table1(a, s, &ref);
    if (a.only == "swap") {
        ddm::Partition p1 = ddm::partition_scene(s, 1);
        ref = run_in_core(s, p1, 2).checksum;
    }
    if (a.only.empty() || a.only == "swap") print_swapping(a, s, ref);
    std::printf("\n");
}

// Routing cost: one directory walk (K = 64) per call.
void BM_Route(benchmark::State& state) {
    static const scene::Scene s = scene::load_builtin_nave(6);
    static const ddm::Partition p = ddm::partition_scene(s, 64);
    const Vec3f o = s.camera.eye;
    uint32_t i = 0;
    for (auto _ : state) {
        const float u = (i++ & 1023) / 1024.0f;
        const Vec3f d = normalize(Vec3f{std::cos(6.28f * u), std::sin(6.28f * u), 0.2f});
        benchmark::DoNotOptimize(ddm::route(p.directory, o, d, 0.0f));
    }
}
BENCHMARK(BM_Route);

}  // namespace

int main(int argc, char** argv) {
    Args a;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        auto next = [&](double& v) {
            if (i + 1 < argc) v = std::atof(argv[++i]);
        };
        double v = 0;
        if (!std::strcmp(argv[i], "--bays"))
            next(v), a.bays = int(v);
        else if (!std::strcmp(argv[i], "--width"))
            next(v), a.width = int(v);
        else if (!std::strcmp(argv[i], "--height"))
            next(v), a.height = int(v);
        else if (!std::strcmp(argv[i], "--spp"))
            next(v), a.spp = int(v);
        else if (!std::strcmp(argv[i], "--segments"))
            next(v), a.segments = int(v);
        else if (!std::strcmp(argv[i], "--repeat"))
            next(v), a.repeat = std::max(1, int(v));
        else if (!std::strcmp(argv[i], "--swap-domains"))
            next(v), a.swap_domains = int(v);
        else if (!std::strcmp(argv[i], "--disk-mib-s"))
            next(a.disk_mib_s);
        else if (!std::strcmp(argv[i], "--budget-div"))
            next(v), a.budget_div = int(v);
        else if (!std::strcmp(argv[i], "--real-disk"))
            next(v), a.real_disk = v != 0;
        else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
            a.only = argv[++i];
        else
            rest.push_back(argv[i]);
    }
    print_tables(a);
    int n = static_cast<int>(rest.size());
    benchmark::Initialize(&n, rest.data());
    benchmark::RunSpecifiedBenchmarks();
    return 0;
}
