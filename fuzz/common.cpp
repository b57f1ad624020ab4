#include "common.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "vitrail/core/log.h"

namespace vitrail::fuzz {
namespace fs = std::filesystem;

namespace {
bool lenient() {
    static const bool l = [] {
        const char* e = std::getenv("VITRAIL_FUZZ_LENIENT");
        return e && *e && std::string(e) != "0";
    }();
    return l;
}

struct Scratch {
    fs::path dir;
    Scratch() {
        // In memory when possible: the targets write a file per input.
        std::string base = "/tmp";
        std::error_code ec;
        if (const char* t = std::getenv("TMPDIR"); t && *t)
            base = t;
        else if (fs::is_directory("/dev/shm", ec))
            base = "/dev/shm";
        std::string templ = base + "/vitrail-fuzz-XXXXXX";
        if (!mkdtemp(templ.data())) {
            std::perror("vitrail fuzz: mkdtemp");
            std::abort();
        }
        dir = templ;
    }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};
}  // namespace

const fs::path& scratch_dir() {
    static Scratch s;
    return s.dir;
}

std::string write_file(const std::string& name, const uint8_t* data, size_t size) {
    const fs::path p = scratch_dir() / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
        std::fprintf(stderr, "vitrail fuzz: cannot write %s\n", p.c_str());
        std::abort();
    }
    return p.string();
}

void check(bool ok, const char* what) {
    if (ok || lenient()) return;
    std::fprintf(stderr, "vitrail fuzz: check failed: %s\n", what);
    std::abort();
}

void unexpected_exception(const char* what) {
    if (lenient()) return;
    std::fprintf(stderr, "vitrail fuzz: exception that is not an InputError (exit 1 in vitrail): %s\n", what);
    std::abort();
}

fs::path source_path(const std::string& relative) { return fs::path(VITRAIL_FUZZ_SOURCE_DIR) / relative; }

}  // namespace vitrail::fuzz
