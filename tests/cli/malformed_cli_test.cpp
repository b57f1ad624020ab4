// Malformed inputs and options across every reader and option of the executable (issue 17):
// each run must end (no hang: run under `timeout`), without a crash, with exit code 2, exactly
// one line on stderr naming the file or the option, and no output file left behind.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <atomic>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "support/paths.h"

using namespace vitrail;
namespace fs = std::filesystem;
using nlohmann::json;
using test::slurp;

namespace {

struct Case {
    std::string args;    // after the executable; "{OUT}" is replaced by the case's output folder
    std::string needle;  // stderr must contain it (the file or the option)
};

struct Outcome {
    int status = 0;
    std::string err;
    std::vector<std::string> left;  // files in the output folder afterwards
};

std::string root() {
    static const std::string r = [] {
        // One folder per test program run (ctest runs this program's tests in parallel).
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        const std::string p = test::temp_dir() + "/malformed_" + (info ? info->name() : "main");
        fs::remove_all(p);
        fs::create_directories(p);
        return p;
    }();
    return r;
}

std::string put(const std::string& name, const std::string& bytes) {
    const std::string p = root() + "/" + name;
    fs::create_directories(fs::path(p).parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size()))
        s.replace(i, from.size(), to);
    return s;
}

Outcome run_case(const Case& c, size_t index) {
    const std::string out = root() + "/out/" + std::to_string(index);
    fs::create_directories(out);
    const std::string err = root() + "/err_" + std::to_string(index);
    const std::string cmd = "cd '" + out + "' && timeout -s KILL 20 '" + test::vitrail_exe() + "' " +
                            replace_all(c.args, "{OUT}", out) + " >/dev/null 2>'" + err + "' </dev/null";
    Outcome o;
    o.status = std::system(cmd.c_str());
    o.err = slurp(err);
    fs::remove(err);
    for (const auto& e : fs::directory_iterator(out)) o.left.push_back(e.path().filename().string());
    return o;
}

// --- Mesh files ---------------------------------------------------------------------------------

std::string ply_header(const std::string& format, int nv, int nf) {
    return "ply\nformat " + format + " 1.0\ncomment t\nelement vertex " + std::to_string(nv) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
           "\nproperty list uchar int vertex_indices\nend_header\n";
}

template <typename T>
void put_le(std::string& s, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
}

std::string binary_ply(int nv_decl, int nf_decl, std::vector<int> idx = {0, 1, 2, 0, 2, 3}) {
    std::string s = ply_header("binary_little_endian", nv_decl, nf_decl);
    const float v[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
    for (const auto& p : v)
        for (float f : p) put_le(s, f);
    for (size_t f = 0; f + 2 < idx.size(); f += 3) {
        s += char(3);
        for (size_t k = 0; k < 3; ++k) put_le<int32_t>(s, idx[f + k]);
    }
    return s;
}

std::string ascii_ply(const std::string& body, int nv = 4, int nf = 2) { return ply_header("ascii", nv, nf) + body; }
const std::string kAsciiBody = "0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2\n3 0 2 3\n";

std::string glb(uint32_t declared_total, uint32_t chunk_len, const std::string& chunk, bool magic = true) {
    std::string s = magic ? "glTF" : "gLTF";
    put_le<uint32_t>(s, 2);
    put_le<uint32_t>(s, declared_total);
    put_le<uint32_t>(s, chunk_len);
    s += "JSON";
    s += chunk;
    return s;
}

// --- Scenes ---------------------------------------------------------------------------------------

json base_scene() {
    return json{{"camera", {{"eye", {1, -5, 1.5}}, {"look_at", {1, 1.5, 0}}, {"width", 8}, {"height", 8}}},
                {"render", {{"spp", 1}}},
                {"materials", {{"m", {{"type", "diffuse"}, {"reflectance", 0.5}}}}},
                {"meshes", {{{"file", test::test_data("models/tri.ply")}, {"material", "m"}}}}};
}

const std::string kRender = "render -q --width 8 --height 8 --spp 1 -o {OUT}/out.png ";

class Generator {
public:
    std::vector<Case> cases;
    int counter = 0;

    void add(const std::string& args, const std::string& needle) { cases.push_back({args, needle}); }
    std::string file(const std::string& ext, const std::string& bytes) {
        return put("in/f" + std::to_string(counter++) + ext, bytes);
    }
    // A mesh file: rendered bare, and as a scene's mesh; both must name it.
    void mesh(const std::string& ext, const std::string& bytes) {
        const std::string p = file(ext, bytes);
        add(kRender + "'" + p + "'", fs::path(p).filename().string());
    }
    void scene(const json& j) { scene_text(j.dump()); }
    void scene_text(const std::string& text, const std::string& needle = "") {
        const std::string p = file(".json", text);
        add(kRender + "'" + p + "'", needle.empty() ? fs::path(p).filename().string() : needle);
    }
};

std::string fifo(const std::string& name) {
    const std::string p = root() + "/" + name;
    ::mkfifo(p.c_str(), 0644);
    return p;
}

std::vector<Case> generate() {
    Generator g;
    const std::string good_bin = binary_ply(4, 2);
    const size_t body = good_bin.find("end_header\n") + 11;

    // PLY, binary: a cut after every header word and at every few body bytes.
    for (size_t i = 1; i < body; ++i)
        if (good_bin[i] == ' ' || good_bin[i] == '\n' || i % 7 == 0) g.mesh(".ply", good_bin.substr(0, i));
    for (size_t i = body; i < good_bin.size(); i += 3) g.mesh(".ply", good_bin.substr(0, i));
    // Counts larger than the file, indices out of range and negative.
    // (5 would be a valid file: the fifth vertex takes face bytes, leaving an empty face and (0 2 3).)
    for (int nv : {6, 100, 1000000, 2000000000}) g.mesh(".ply", binary_ply(nv, 2));
    for (int nf : {3, 1000, 2000000000}) g.mesh(".ply", binary_ply(4, nf));
    for (int bad : {4, 5, 1000, -1, -2147483647, 2147483647}) {
        g.mesh(".ply", binary_ply(4, 2, {0, 1, 2, 0, 2, bad}));
        g.mesh(".ply", binary_ply(4, 2, {bad, 1, 2, 0, 2, 3}));
    }
    {
        std::string s = good_bin;
        s[body + 48] = char(255);  // a list of 255 indices
        g.mesh(".ply", s);
        s = good_bin;
        const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
        std::memcpy(&s[body], &nan, 4);
        g.mesh(".ply", s);
        s = good_bin;
        std::memcpy(&s[body + 20], &inf, 4);
        g.mesh(".ply", s);
    }
    // PLY, ascii.
    const std::string good_ascii = ascii_ply(kAsciiBody);
    for (size_t i = 1; i < good_ascii.size() - 1; i += 5)
        if (good_ascii[i] != '\n' && good_ascii[i - 1] != '\n') g.mesh(".ply", good_ascii.substr(0, i));
    for (const char* b :
         {"0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 4\n3 0 2 3\n", "0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 -1 2\n3 0 2 3\n",
          "0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2.5\n3 0 2 3\n", "0 0 x\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2\n3 0 2 3\n",
          "nan 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2\n3 0 2 3\n", "1e39 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2\n3 0 2 3\n",
          "0 0 0\n2 0 0\n2 3 0\n0 3 0\n9 0 1 2\n3 0 2 3\n", "0 0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2\n3 0 2 3\n",
          "0 0 0\n2 0 0\n2 3 0\n0 3 0\n-3 0 1 2\n3 0 2 3\n", "0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 0 0\n3 1 1 1\n"})
        g.mesh(".ply", ascii_ply(b));
    for (const char* h :
         {"ply\nformat ascii 1.0\nelem", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nend_he",
          "ply\nformat ascii 1.0\nelement vertex -4\nend_header\n", "ply\nformat binary 1.0\nend_header\n",
          "ply\nformat ascii 1.0\nelement vertex 4\nproperty quad x\nend_header\n", "", "ply\n",
          "PLY\nformat ascii 1.0\nend_header\n", "\x00\x01\x02\x03", "ply\nformat ascii 1.0\nend_header\n"})
        g.mesh(".ply", h);
    // OBJ.
    for (const char* o :
         {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n",
          "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "v 0 0 0\nv 1 0 0\n", "",
          "\x7f\x45\x4c\x46\x02\x01\x01", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n", "f 1 2 3\n",
          "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "mtllib nope.mtl\nv 0 0 0\nv 1 0 0\nf 1 2 1\n"})
        g.mesh(".obj", o);
    // glTF and GLB.
    for (const char* t : {"{", "{}", R"({"asset":{"version":"2.0"}})",
                          R"({"asset":{"version":"2.0"},"buffers":[{"uri":"nope.bin","byteLength":36}]})",
                          R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":7}}]}]})",
                          "not json at all", R"({"asset":{"version":"9.0"}})"})
        g.mesh(".gltf", t);
    g.mesh(".glb", glb(0x7FFFFFF0, 0x7FFFFFF0, "{}  "));
    g.mesh(".glb", glb(24, 0x7FFFFFF0, "{}  "));
    g.mesh(".glb", glb(24, 4, "{}  ", false));
    g.mesh(".glb", glb(1000, 4, "{}  "));
    g.mesh(".glb", "glTF");
    g.mesh(".glb", glb(24, 4, "{}  "));
    g.mesh(".stl3", "solid x\n");
    g.mesh(".xyz", "");
    // Not regular files.
    const std::string dir_ply = root() + "/in/dir.ply";
    fs::create_directories(dir_ply);
    g.add(kRender + dir_ply, "dir.ply");
    const std::string fifo_ply = fifo("in/fifo.ply"), fifo_json = fifo("in/fifo.json"), fifo_csv = fifo("in/fifo.csv");
    const std::string fifo_yml = fifo("in/fifo.yml"), fifo_png = fifo("in/fifo.png"), fifo_obj = fifo("in/fifo.obj");
    g.add(kRender + fifo_ply, "fifo.ply");
    g.add(kRender + fifo_obj, "fifo.obj");
    g.add(kRender + fifo_json, "fifo.json");
    g.add(kRender + "/dev/zero", "/dev/zero");
    g.add(kRender + "{OUT}/missing.json", "missing.json");

    // Scene JSON: type errors, overflowing numbers, out-of-range values, in every section.
    const json bads[] = {"x", json::array(), json::object(), nullptr, true, -1, 1e39, 0};
    const char* cam_fields[] = {"eye", "look_at", "up", "fov_deg", "width", "height"};
    for (const char* f : cam_fields)
        for (const auto& b : bads) {
            if ((std::string(f) == "eye" || std::string(f) == "look_at" || std::string(f) == "up") && b.is_number() &&
                b.get<double>() == 0)
                continue;
            json j = base_scene();
            j["camera"][f] = b;
            if (std::string(f) == "up" && b.is_null()) continue;
            g.scene(j);
        }
    for (const char* f : {"spp", "max_depth", "integrator", "seed"})
        for (const auto& b : {json("x"), json(-5), json(1e39), json::array(), json(0.5)}) {
            json j = base_scene();
            j["render"][f] = b;
            g.scene(j);
        }
    for (const auto& b : {json("nope"), json(-0.5), json(2.0), json(1e39), json::array({1, 2}), json::object()}) {
        json j = base_scene();
        j["materials"]["m"]["reflectance"] = b;
        g.scene(j);
    }
    {
        json j = base_scene();
        j["meshes"][0]["file"] = root() + "/in/no_such.obj";
        g.scene(j);
        j["meshes"][0]["file"] = fifo_ply;
        g.add(kRender + "'" + g.file(".json", j.dump()) + "'", "fifo.ply");
        j["meshes"][0]["file"] = dir_ply;
        g.add(kRender + "'" + g.file(".json", j.dump()) + "'", "dir.ply");
        j["meshes"][0]["file"] = 42;
        g.scene(j);
    }
    const std::string scene_text = base_scene().dump();
    g.scene_text(replace_all(scene_text, "\"width\":8", "\"width\":1e400"));
    g.scene_text(replace_all(scene_text, "\"width\":8", "\"width\":1e400,\"fov_deg\":1e400"));
    g.scene_text(replace_all(scene_text, "\"spp\":1", "\"spp\":-1e400"));
    g.scene_text(replace_all(scene_text, "\"width\":8", "\"width\":99999999999999999999999"));
    g.scene_text(replace_all(scene_text, "\"width\":8", "\"fov_deg\":1e39"));
    g.scene_text(replace_all(scene_text, "\"width\":8", "\"fov_deg\":1e400"));
    g.scene_text(replace_all(scene_text, "\"width\":8", "\"width\":8,"));
    g.scene_text(scene_text.substr(0, scene_text.size() / 2));
    g.scene_text("");
    g.scene_text("[1, 2, 3]");
    g.scene_text(std::string(3 << 20, ' ') + "{}");  // a 3 MB line
    g.scene_text("\xff\xfe{}");

    // Spectrum CSV files, as a reflectance in a scene and through `vitrail color`.
    const std::vector<std::string> csvs = {"wavelength_nm,value\n400,1e39\n700,0.5\n",
                                           "wavelength_nm,value\n1e39,0.5\n",
                                           "wavelength_nm,value\n400,0.5\n1e39,0.5\n",
                                           "wavelength_nm,a,b\n400,0.1,0.9\n700,0.1,0.9\n",
                                           "wavelength_nm,value\n400,nan\n",
                                           "wavelength_nm,value\n400,x\n",
                                           "wavelength_nm,value\n500,0.5\n400,0.5\n",
                                           "wavelength_nm,value\n400,0.5\n400,0.6\n",
                                           "400,0.5\n",
                                           "",
                                           "wavelength_nm,value\n",
                                           "wavelength_nm,value\n400,-0.5\n",
                                           "wavelength_nm,value\n400,0.5,0.2\n",
                                           "wavelength_nm,value\n-400,0.5\n",
                                           "wavelength_nm,value\n400.0000001,0.5\n400.00000011,0.5\n",
                                           "wavelength_nm,value\n400," + std::string(2 << 20, '5') + "\n"};
    for (const auto& c : csvs) {
        const std::string p = g.file(".csv", c);
        json j = base_scene();
        j["materials"]["m"]["reflectance"] = p;
        g.add(kRender + "'" + g.file(".json", j.dump()) + "'", fs::path(p).filename().string());
        g.add("color --spectrum '" + p + "'", fs::path(p).filename().string());
    }
    for (const std::string& p : {fifo_csv, std::string("/dev/zero"), root() + "/in", root() + "/in/none.csv"}) {
        json j = base_scene();
        j["materials"]["m"]["reflectance"] = p;
        g.add(kRender + "'" + g.file(".json", j.dump()) + "'", p);
        g.add("color --spectrum '" + p + "'", p);
    }

    // refractiveindex.info YAML through `vitrail fresnel --material` and a scene's conductor.
    const std::vector<std::string> ymls = {
        "DATA: [",
        "- just a list\n",
        "REFERENCES: x\n",
        "DATA: 5\n",
        "DATA:\n  - type: tabulated n\n",
        "DATA:\n  - type: tabulated n\n    data: |\n      0.5 x\n",
        "DATA:\n  - type: tabulated n\n    data: |\n      0.5 1e39\n",
        "DATA:\n  - type: tabulated nk\n    data: |\n      0.5 1.5\n",
        "DATA:\n  - type: formula 42\n",
        "DATA:\n  - type: formula 1\n    wavelength_range: 0.3 1e39\n    coefficients: 0 1\n",
        "DATA:\n  - type: tabulated k\n    data: |\n      0.5 0.1\n",
        "DATA:\n  - type: tabulated n\n    data: |\n      0.6 1.5\n      0.5 1.5\n",
        "DATA:\n  - type: tabulated n\n    data: |\n      0.5 -1.5\n",
        "DATA:\n  - type: something\n",
        "DATA:\n  - {type: tabulated n, data: [1, 2]}\n"};
    for (const auto& y : ymls) {
        const std::string p = g.file(".yml", y);
        g.add("fresnel --material '" + p + "' --wavelength 500 --angle 10", fs::path(p).filename().string());
    }
    for (const std::string& p : {fifo_yml, root() + "/in/none.yml"})
        g.add("fresnel --material '" + p + "' --wavelength 500 --angle 10", p);
    g.add("fresnel --material metal/Au --wavelength 4600 --angle 10", "--wavelength");
    g.add("fresnel --material metal/Au --wavelength 100 --angle 10", "--wavelength");
    g.add("fresnel --material metal/Au --wavelength 1e39 --angle 10", "--wavelength");

    // Textures.
    for (const std::string& p : {fifo_png, std::string("/dev/zero"), root() + "/in", root() + "/in/none.png",
                                 g.file(".png", "\x89PNG\r\n\x1a\n garbage"), g.file(".png", "")}) {
        json j = base_scene();
        j["materials"]["m"]["reflectance"] = {{"texture", p}};
        g.add(kRender + "'" + g.file(".json", j.dump()) + "'", p == "/dev/zero" ? p : fs::path(p).filename().string());
    }

    // Options out of range (render, fresnel, color, sun, partition, info).
    const std::vector<std::pair<std::string, std::string>> opts = {
        {"--threads -1", "--threads"},
        {"--threads x", "--threads"},
        {"--spp -1", "--spp"},
        {"--spp 0", "--spp"},
        {"--spp 99999999999", "--spp"},
        {"--width -8", "--width"},
        {"--height 0", "--height"},
        {"--width 99999", "--width"},
        {"--max-depth 0", "--max-depth"},
        {"--max-depth 100000", "--max-depth"},
        {"--fov 0", "fov"},
        {"--fov 1e39", "fov"},
        {"--fov 180", "fov"},
        {"--camera-eye 1,2", "--camera-eye"},
        {"--camera-eye 1,2,nan", "--camera-eye"},
        {"--camera-up 0,0,0", "camera"},
        {"--integrator x", "--integrator"},
        {"--wavelengths 100,200", "--wavelengths"},
        {"--wavelengths 500,400", "--wavelengths"},
        {"--wavelengths x", "--wavelengths"},
        {"--up x", "--up"},
        {"--photons 1e11", "--photons"},
        {"--photons 0", "--photons"},
        {"--photons -5", "--photons"},
        {"--alpha 1", "--alpha"},
        {"--knn -1", "--knn"},
        {"--passes 0", "--passes"},
        {"--time-limit -1", "--time-limit"},
        {"--noise-target 2", "--noise-target"},
        {"--gather-radius -1", "--gather-radius"},
        {"--memory-budget -5", "--memory-budget"},
        {"--domains 0", "--domains"},
        {"--domains 5000", "--domains"},
        {"--exposure x", "--exposure"},
        {"--tonemap x", "--tonemap"},
        {"--colorspace x", "--colorspace"},
        {"--adaptation x", "--adaptation"},
        {"--white-balance x", "--white-balance"},
        {"--bins 0", "--bins"},
        {"--observer 5", "--observer"},
        {"--falsecolor-range 5,1", "--falsecolor-range"},
        {"--falsecolor {OUT}/x.exr", "--falsecolor"},
        {"--luminance-map {OUT}/x.png", "--luminance-map"},
        {"--spectral", "--spectral"},
        {"--time 999999999-06-21T12:00:00Z", "--time"},
        {"--time 2020-13-01T12:00:00Z", "--time"},
        {"--time 2020-01-01", "--time"},
        {"--time -999999-01-01T00:00:00Z", "--time"},
        {"--time-range 2020-01-01T00:00:00Z 2019-01-01T00:00:00Z 1h", "--time-range"},
        {"--time-range 2020-01-01T00:00:00Z 2020-01-02T00:00:00Z 0s", "--time-range"},
        {"--stats {OUT}", "--stats"},
        {"--stats /nonexistent_dir/s.json", "--stats"},
        {"--stats /dev/null", "--stats"},
        {"--luminance-map {OUT}", "--luminance-map"},
        {"--luminance-map {OUT}/l.exr.d/", "--luminance-map"},
        {"--bays -3", "--bays"},
        {"--seed -1", "--seed"},
        {"--frobnicate", "frobnicate"}};
    for (const auto& [o, needle] : opts) g.add(kRender + o, needle);
    g.add("render -q --width 8 --height 8 --spp 1 -o {OUT}", "-o");
    g.add("render -q --width 8 --height 8 --spp 1 -o /dev/null", "/dev/null");
    g.add("render -q --width 8 --height 8 --spp 1 -o " + fifo_png, "fifo.png");
    g.add("render -q --width 8 --height 8 --spp 1 -o {OUT}/x.jpg", "x.jpg");
    g.add("render -q --width 8 --height 8 --spp 1 -o /nonexistent_dir/x.png", "/nonexistent_dir");
    for (const auto& [o, needle] : std::vector<std::pair<std::string, std::string>>{
             {"fresnel --n -1 --angle 10", "--n"},
             {"fresnel --n 1.5 --angle 91", "--angle"},
             {"fresnel --n 1.5 --k -1 --angle 10", "--k"},
             {"fresnel --n 1.5 --angle 10 --outside 0", "--outside"},
             {"fresnel --angle 10", "--n"},
             {"fresnel --n nan --angle 10", "--n"},
             {"fresnel --material nope --wavelength 500 --angle 10", "nope"},
             {"fresnel --material metal/Au --angle 10", "--wavelength"},
             {"color --kind x --spectrum " + test::test_data("../../data/illuminants/cie_illuminant_A_5nm.csv"),
              "--kind"},
             {"color --observer 3 --spectrum " + test::test_data("../../data/illuminants/cie_illuminant_A_5nm.csv"),
              "--observer"},
             {"sun --lat 45 --lon 5 --time 999999999-06-21T12:00:00Z", "time"},
             {"sun --lat 45 --lon 5 --time x", "time"},
             {"sun --lat 95 --lon 5 --time 2020-06-21T12:00:00Z", "lat"},
             {"partition --domains 0 -o {OUT}/p", "--domains"},
             {"partition --domains 5000 -o {OUT}/p", "--domains"},
             {"partition " + test::test_data("models/tri.ply") + " --domains 2 -o /dev/null", "/dev/null"},
             {"info " + root() + "/in/none.json", "none.json"},
             {"info /dev/zero", "/dev/zero"}})
        g.add(o, needle);

    // Partition folders edited or truncated (made by the test's set-up, see PartitionCases).
    return g.cases;
}

void check(const Case& c, const Outcome& o, int& crashes, int& hangs) {
    const bool signaled = WIFSIGNALED(o.status);
    const int code = WIFEXITED(o.status) ? WEXITSTATUS(o.status) : -1;
    if (code == 124 || code == 137 || (signaled && WTERMSIG(o.status) == SIGKILL))
        ++hangs;
    else if (signaled || code > 128)
        ++crashes;
    EXPECT_EQ(code, 2) << c.args << "\nstderr: " << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << c.args << "\nstderr: " << o.err;
    EXPECT_NE(o.err.find(c.needle), std::string::npos) << c.args << "\nexpected '" << c.needle << "' in: " << o.err;
    EXPECT_TRUE(o.left.empty()) << c.args << ": left behind " << (o.left.empty() ? "" : o.left[0]);
}

void run_all(const std::vector<Case>& cases, int& crashes, int& hangs) {
    std::vector<Outcome> outcomes(cases.size());
    std::atomic<size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < 3; ++t)
        pool.emplace_back([&] {
            for (size_t i = next++; i < cases.size(); i = next++) outcomes[i] = run_case(cases[i], i);
        });
    for (auto& t : pool) t.join();
    for (size_t i = 0; i < cases.size(); ++i) check(cases[i], outcomes[i], crashes, hangs);
}

}  // namespace

TEST(Malformed, EveryReaderAndOption) {
    const std::vector<Case> cases = generate();
    int crashes = 0, hangs = 0;
    run_all(cases, crashes, hangs);
    std::printf("malformed inputs and options: %zu runs, %d crashes, %d hangs\n", cases.size(), crashes, hangs);
    EXPECT_GE(cases.size(), 300u);
    EXPECT_EQ(crashes, 0);
    EXPECT_EQ(hangs, 0);
}

TEST(Malformed, PartitionFoldersEditedOrTruncated) {
    const std::string base = root() + "/part";
    fs::remove_all(base);
    fs::create_directories(base);
    const std::string good = base + "/good";
    const std::string make = "'" + test::vitrail_exe() + "' partition -q " + test::test_data("models/tri.ply") +
                             " --domains 2 -o " + good + " 2>&1";
    ASSERT_EQ(std::system(make.c_str()), 0);
    ASSERT_TRUE(fs::exists(good + "/partition.json"));
    ASSERT_EQ(std::system(("'" + test::vitrail_exe() + "' info " + good + " >/dev/null").c_str()), 0);
    const json dir = json::parse(slurp(good + "/partition.json"));
    std::vector<Case> cases;
    int n = 0;
    auto variant = [&](const std::function<void(const std::string&)>& edit, const std::string& needle) {
        const std::string d = base + "/v" + std::to_string(n++);
        fs::copy(good, d, fs::copy_options::recursive);
        edit(d);
        cases.push_back({"info " + d, needle});
        cases.push_back({kRender + d, needle});
    };
    auto edit_json = [&](const std::function<void(json&)>& f) {
        return [&, f](const std::string& d) {
            json j = dir;
            f(j);
            std::ofstream(d + "/partition.json") << j.dump(1);
        };
    };
    const std::string sd0 = dir["sub_models"][0]["file"];
    variant(
        edit_json([](json& j) { j["sub_models"][0]["triangles"] = j["sub_models"][0]["triangles"].get<int>() + 1; }),
        "partition.json");
    variant(edit_json([](json& j) { j["scene_triangles"] = 7; }), "partition.json");
    variant(edit_json([](json& j) { j["root"] = {{0.1, 0.1, 0.1}, {0.2, 0.2, 0.2}}; }), "partition.json");
    variant(edit_json([](json& j) { j["root"] = {{0, 0, 0}, {1e39, 0, 0}}; }), "partition.json");
    variant(edit_json([](json& j) { j["domains"] = 3; }), "partition.json");
    variant(edit_json([](json& j) { j["sub_models"][0]["file"] = "../../etc/passwd"; }), "partition.json");
    variant(edit_json([](json& j) { j["nodes"] = json::array(); }), "partition.json");
    variant(edit_json([](json& j) { j["eps_assign"] = "x"; }), "partition.json");
    variant([&](const std::string& d) { fs::resize_file(d + "/" + sd0, fs::file_size(d + "/" + sd0) / 2); }, sd0);
    variant([&](const std::string& d) { fs::resize_file(d + "/" + sd0, 10); }, sd0);
    variant([&](const std::string& d) { fs::remove(d + "/" + sd0); }, sd0);
    variant(
        [&](const std::string& d) {
            std::string s = slurp(d + "/" + sd0);
            s[s.size() - 5] ^= 0x55;
            std::ofstream(d + "/" + sd0, std::ios::binary) << s;
        },
        sd0);
    variant([&](const std::string& d) { std::ofstream(d + "/partition.json") << "{\"format\": "; }, "partition.json");
    variant([&](const std::string& d) { fs::remove(d + "/replicated.vsm"); }, "replicated");
    int crashes = 0, hangs = 0;
    run_all(cases, crashes, hangs);
    EXPECT_EQ(crashes, 0);
    EXPECT_EQ(hangs, 0);
    std::printf("partition folders: %zu runs, %d crashes, %d hangs\n", cases.size(), crashes, hangs);
}

TEST(Malformed, RepartitioningKeepsTheOldPartitionUntilTheNewOneIsComplete) {
    const std::string base = root() + "/repart";
    fs::remove_all(base);
    fs::create_directories(base);
    const std::string dir = base + "/p";
    const std::string exe = "'" + test::vitrail_exe() + "' partition -q " + test::test_data("models/tri.ply");
    ASSERT_EQ(std::system((exe + " --domains 2 -o " + dir).c_str()), 0);
    ASSERT_EQ(std::system((exe + " --domains 1 -o " + dir).c_str()), 0);
    // The new partition whole (no sd_0001 of the old one), and nothing beside it.
    EXPECT_TRUE(fs::exists(dir + "/sd_0000.vsm"));
    EXPECT_FALSE(fs::exists(dir + "/sd_0001.vsm"));
    size_t entries = 0;
    for (const auto& e : fs::directory_iterator(base)) entries += e.path() != dir;
    EXPECT_EQ(entries, 0u) << "temporary folders left beside the partition";
    EXPECT_EQ(json::parse(slurp(dir + "/partition.json"))["domains"], 1);
}

TEST(Malformed, StatsThatCannotBeWrittenIsAnError) {
    // A file-size limit (ulimit -f, 1 KiB) makes the stats JSON's write fail as a full disk
    // would: exit 2, one line naming the file, no stats file and no temporary left.
    const std::string out = root() + "/fsize";
    fs::remove_all(out);
    fs::create_directories(out);
    // SIGXFSZ ignored (inherited through exec), so write() fails with EFBIG instead of a kill.
    const std::string cmd = "trap '' XFSZ; ulimit -f 1; '" + test::vitrail_exe() +
                            "' render -q --width 4 --height 4 --spp 1 -o " + out + "/x.png --stats " + out +
                            "/s.json 2>" + out + "/../fsize.err";
    const int status = std::system(cmd.c_str());
    const std::string err = slurp(out + "/../fsize.err");
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 2) << err;
    EXPECT_NE(err.find("s.json"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(out + "/s.json"));
    for (const auto& e : fs::directory_iterator(out))
        EXPECT_EQ(e.path().filename(), "x.png") << "left behind: " << e.path();
}
