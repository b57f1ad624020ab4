#include "vitrail/render/photon/photon_file.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fmt/format.h>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/paths.h"
#include "vitrail/render/binary_file.h"
#include "vitrail/render/checkpoint.h"

namespace vitrail::render::photon {

static_assert(std::endian::native == std::endian::little, "photon files are written little-endian");

namespace {

constexpr char kMagic[8] = {'V', 'T', 'R', 'P', 'H', 'O', 'T', '\0'};
constexpr uint8_t kKnownFlags = kPhotonDirect | kPhotonCaustic | kPhotonIndirect | kPhotonHeroOnly;
// Photons of the emitter probe in the fingerprint.
constexpr uint64_t kProbePhotons = 256;

void put_photon(std::string& out, const Photon& ph) {
    for (float v : ph.p) put(out, v);
    for (float v : ph.power) put(out, v);
    put(out, ph.key);
    put(out, ph.wi_oct);
    put(out, ph.group);
    put(out, ph.flags);
    put(out, ph.vertex);
    put(out, ph.n_oct);
}

Photon get_photon(ByteReader& r) {
    Photon ph{};
    for (float& v : ph.p) v = r.get<float>();
    for (float& v : ph.power) v = r.get<float>();
    ph.key = r.get<uint64_t>();
    ph.wi_oct = r.get<uint32_t>();
    ph.group = r.get<uint8_t>();
    ph.flags = r.get<uint8_t>();
    ph.vertex = r.get<uint8_t>();
    ph.n_oct = r.get<uint16_t>();  // every value is a unit normal
    bool ok = ph.group < kWavelengthGroups && (ph.flags & ~kKnownFlags) == 0 && ph.vertex >= 1;
    for (float v : ph.p) ok = ok && std::isfinite(v);
    for (float v : ph.power) ok = ok && std::isfinite(v);
    if (!ok) input_error("{}: photon file holds an invalid photon (key {:#x})", r.path, ph.key);
    return ph;
}

std::vector<Photon> sorted_by_key(std::vector<Photon> v) {
    std::sort(v.begin(), v.end(), [](const Photon& a, const Photon& b) { return a.key < b.key; });
    return v;
}

template <typename T>
uint64_t hash_value(uint64_t h, const T& v) {
    return fnv1a64(&v, sizeof v, h);
}

}  // namespace

nlohmann::json photon_fingerprint(const scene::Scene& scene, const std::string& scene_id, const PhotonKernels& k) {
    const auto& st = scene.settings;
    const PhotonTraceOptions& to = k.options();
    // The emitter probe: ray, power, wavelengths and group of evenly spaced photons.
    uint64_t h = fnv1a64(nullptr, 0);
    const uint64_t n = std::min<uint64_t>(to.photons, kProbePhotons);
    const std::vector<uint64_t> shares = k.emitter().shares(to.photons);
    for (uint64_t j = 0; j < n; ++j) {
        const EmittedPhoton e = k.emitter().emit(to.pass, j * (to.photons / n), shares);
        h = hash_value(h, e.valid);
        if (!e.valid) continue;
        for (float v : {e.ray.org.x, e.ray.org.y, e.ray.org.z, e.ray.dir.x, e.ray.dir.y, e.ray.dir.z})
            h = hash_value(h, v);
        for (int i = 0; i < spectral::kSpectrumSamples; ++i) {
            h = hash_value(h, e.power[i]);
            h = hash_value(h, e.wavelengths.lambda[static_cast<size_t>(i)]);
        }
        h = hash_value(h, e.group);
        h = hash_value(h, e.required_prim);
    }
    nlohmann::json f;
    f["scene"] = scene_id;
    f["triangles"] = scene.stats.triangles;
    f["wavelengths_nm"] = {st.wavelengths.min_nm, st.wavelengths.max_nm};
    f["wavelength_groups"] = kWavelengthGroups;
    f["seed"] = st.seed;
    f["max_depth"] = to.max_depth;
    f["rr_start_depth"] = st.rr_start_depth;
    f["photons"] = to.photons;
    f["pass"] = to.pass;
    f["global_flags"] = to.global_flags;
    f["global_max_depth"] = to.global_max_depth;
    f["caustic_map"] = to.caustic_map;
    f["sources"] = k.emitter().source_count();
    f["emission"] = fmt::format("{:016x}", h);
    return f;
}

std::string encode_photon_file(const PhotonFile& file) {
    const std::vector<Photon> g = sorted_by_key(file.global), c = sorted_by_key(file.caustic);
    nlohmann::json h;
    h["fingerprint"] = file.fingerprint;
    h["global"] = g.size();
    h["caustic"] = c.size();
    h["rejected"] = file.rejected;
    h["rays"] = file.rays;
    const std::string header = h.dump();
    std::string out;
    out.reserve(48 + header.size() + (g.size() + c.size()) * kPhotonFileRecordBytes);
    begin_framed(out, kMagic, kPhotonFileVersion, header, (g.size() + c.size()) * kPhotonFileRecordBytes);
    for (const Photon& ph : g) put_photon(out, ph);
    for (const Photon& ph : c) put_photon(out, ph);
    end_framed(out);
    return out;
}

PhotonFile decode_photon_file(const std::string& bytes, const std::string& path) {
    ByteReader r{bytes, path, "photon file"};
    uint64_t payload_len = 0;
    const std::string header = read_framed(r, kMagic, kPhotonFileVersion, &payload_len);
    PhotonFile f;
    uint64_t ng = 0, nc = 0;
    try {
        const auto h = nlohmann::json::parse(header);
        f.fingerprint = h.at("fingerprint");
        ng = h.at("global").get<uint64_t>();
        nc = h.at("caustic").get<uint64_t>();
        f.rejected = h.at("rejected").get<uint64_t>();
        f.rays = h.at("rays").get<uint64_t>();
    } catch (const nlohmann::json::exception& e) {
        input_error("{}: photon file header is malformed: {}", path, e.what());
    }
    if (!f.fingerprint.is_object() || ng > payload_len / kPhotonFileRecordBytes ||
        nc > payload_len / kPhotonFileRecordBytes || (ng + nc) * kPhotonFileRecordBytes != payload_len)
        input_error("{}: photon file is inconsistent (its counts and size do not agree)", path);
    f.global.reserve(ng);
    for (uint64_t i = 0; i < ng; ++i) f.global.push_back(get_photon(r));
    f.caustic.reserve(nc);
    for (uint64_t i = 0; i < nc; ++i) f.caustic.push_back(get_photon(r));
    return f;
}

void write_photon_file(const std::string& path, const PhotonFile& file) {
    write_file_atomically(path, encode_photon_file(file));
}

PhotonFile read_photon_file(const std::string& path) {
    return decode_photon_file(read_input_file(path, "photon file", kMaxBinaryFileBytes), path);
}

PassPhotons photon_pass(const scene::Scene& scene, const RenderOptions& opt, Backend& backend,
                        const PhotonKernels& kernels, RenderStats& stats) {
    if (opt.load_photons.empty() && opt.save_photons.empty()) return backend.trace_photons(kernels);
    const nlohmann::json fingerprint = photon_fingerprint(scene, opt.photon_scene_id, kernels);
    if (!opt.load_photons.empty()) {
        PhotonFile f = read_photon_file(opt.load_photons);
        // The settings first, the emitter probe (which most of them change too) last.
        for (const char* key :
             {"scene", "triangles", "wavelengths_nm", "wavelength_groups", "seed", "photons", "max_depth",
              "rr_start_depth", "pass", "global_flags", "global_max_depth", "caustic_map", "sources", "emission"}) {
            const auto there = f.fingerprint.find(key);
            const auto& here = fingerprint.at(key);
            if (there == f.fingerprint.end() || *there != here)
                input_error(
                    "{}: photons of another scene or settings ({} {} there, {} here); trace them again "
                    "with --save-photons",
                    opt.load_photons, key, there == f.fingerprint.end() ? "none" : there->dump(), here.dump());
        }
        PassPhotons p;
        p.stored_global = f.global.size();
        p.stored_caustic = f.caustic.size();
        p.rejected = f.rejected;  // of the pass that traced them; no ray is traced here
        backend.keep_photons(std::move(f.global), std::move(f.caustic));
        stats.extra["photons_loaded"] = true;
        return p;
    }
    const PassPhotons p = backend.trace_photons(kernels);
    PhotonFile f;
    f.fingerprint = fingerprint;
    f.rejected = p.rejected;
    f.rays = p.rays;
    backend.kept_photons(f.global, f.caustic);
    write_photon_file(opt.save_photons, f);
    stats.extra["photons_saved"] = true;
    return p;
}

}  // namespace vitrail::render::photon
