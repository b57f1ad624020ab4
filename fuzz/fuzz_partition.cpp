// ddm/partition, ddm/binary_file, ddm/replicated_file: the files of a partition folder. At
// start-up the target partitions examples/dielectric.json into K = 2 sub-domains (a valid
// folder). Input: one mode byte, then the bytes of one file of that folder:
//   mode % 3 == 0: partition.json; the directory is read, then the sub-models and the
//                  replicated part it names (the valid ones, unless the fuzzer renamed them);
//   mode % 3 == 1: the sub-model file of sub-domain (mode >> 2) & 1;
//   mode % 3 == 2: replicated.vsm, then the replicated scene is loaded with it.
// With mode & 0x80 the header of a binary file is mended first (scene hash, K, payload size
// and checksum as the directory expects), so that the fuzzer reaches the payload readers.
// VITRAIL_FUZZ_WRITE_SEEDS=DIR writes one input of each kind, from the valid folder, to DIR.
#include <cstring>
#include <fstream>
#include <sstream>

#include "common.h"
#include "vitrail/ddm/binary_file.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/ddm/replicated_file.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;
namespace fs = std::filesystem;

namespace {
constexpr int kDomains = 2;

fs::path source_scene() { return fuzz::source_path("examples") / "dielectric.json"; }

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct Folders {
    fs::path seed, dir_mode, file_mode;  // the valid folder; the folders modes 0 and 1/2 write into
    ddm::Directory directory;            // of the valid folder
    Folders() {
        seed = fuzz::scratch_dir() / "seed";
        scene::LoadRecord record;
        scene::LoadOptions lo;
        lo.record = &record;
        scene::Scene s = scene::load_scene_file(source_scene().string(), lo);
        ddm::Partition p = ddm::partition_scene(s, kDomains);
        p.replicated = ddm::make_replicated_part(std::move(s), std::move(record));
        p.directory.source = {{"scene", "examples/dielectric.json"}};  // as cmd_partition records it; not read
        ddm::write_partition(p, seed);
        directory = ddm::read_directory(seed);
        dir_mode = fuzz::scratch_dir() / "dir";
        file_mode = fuzz::scratch_dir() / "file";
        for (const auto& f : {dir_mode, file_mode}) fs::copy(seed, f, fs::copy_options::recursive);
    }
};

Folders& folders() {
    static Folders f;
    return f;
}

void write_bytes(const fs::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void write_seeds(const fs::path& out) {
    const Folders& f = folders();
    fs::create_directories(out);
    write_bytes(out / "directory", std::string(1, '\0') + read_all(f.seed / "partition.json"));
    for (int sd = 0; sd < kDomains; ++sd)
        write_bytes(out / fmt::format("sub_model_{}", sd),
                    std::string(1, static_cast<char>(1 + 4 * sd)) + read_all(f.seed / f.directory.sub_models[sd].file));
    write_bytes(out / "replicated", std::string(1, '\2') + read_all(f.seed / f.directory.replicated_file));
}

// Mends the header of a binary file so that read_binary_file accepts it.
void mend_header(std::string& bytes, const ddm::Directory& d) {
    ddm::BinaryHeader h;
    if (bytes.size() < sizeof h) return;
    std::memcpy(&h, bytes.data(), sizeof h);
    h.scene_hash = d.scene_hash;
    h.domains = static_cast<uint32_t>(d.domains);
    h.payload_bytes = bytes.size() - sizeof h;
    h.payload_hash = ddm::payload_hash(bytes.data() + sizeof h, bytes.size() - sizeof h);
    std::memcpy(bytes.data(), &h, sizeof h);
}

scene::Scene load_source(const scene::LoadOptions& lo) { return scene::load_scene_file(source_scene().string(), lo); }

void read_folder(const fs::path& dir) {
    const ddm::Directory d = ddm::read_directory(dir);
    (void)ddm::describe_partition(dir);
    // A renamed file is read only if it is a regular file in the folder: the fuzzer is not to
    // wander the file system (e.g. block on /dev/stdin).
    auto inside = [&](const std::string& name) {
        std::error_code ec;
        return !name.empty() && !fs::path(name).has_parent_path() && fs::is_regular_file(dir / name, ec);
    };
    for (int sd = 0; sd < d.domains && sd < 4; ++sd)
        if (inside(d.sub_models[sd].file)) (void)ddm::read_sub_model(dir, d, sd);
    if (inside(d.replicated_file)) (void)ddm::read_replicated_file(dir, d);
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    if (const char* out = std::getenv("VITRAIL_FUZZ_WRITE_SEEDS")) write_seeds(out);
    (void)folders();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1 || size > (1u << 20)) return 0;
    Folders& f = folders();
    const uint8_t mode = data[0];
    std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
    fuzz::run([&] {
        switch (mode % 3) {
            case 0:
                write_bytes(f.dir_mode / "partition.json", bytes);
                read_folder(f.dir_mode);
                break;
            case 1: {
                const int sd = (mode >> 2) & 1;
                if (mode & 0x80) mend_header(bytes, f.directory);
                write_bytes(f.file_mode / f.directory.sub_models[sd].file, bytes);
                const auto m = ddm::read_sub_model(f.file_mode, f.directory, sd);
                fuzz::check(m->sd == sd, "the sub-model read is the one asked for");
                break;
            }
            case 2:
                if (mode & 0x80) mend_header(bytes, f.directory);
                write_bytes(f.file_mode / f.directory.replicated_file, bytes);
                (void)ddm::load_replicated_scene(f.file_mode, f.directory, load_source);
                break;
        }
    });
    return 0;
}
