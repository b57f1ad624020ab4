// optics/ior: the refractiveindex.info database YAML reader (tabulated and formula blocks).
// A material that is accepted must have finite n and k on the whole dense grid.
#include <cmath>

#include "common.h"
#include "vitrail/optics/ior.h"

using namespace vitrail;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_file("fuzz.yml", data, size);
    fuzz::run([&] {
        const optics::ComplexIor ior = optics::load_refractiveindex_yaml(path);
        fuzz::check(std::isfinite(ior.n_spectrum().max_value()) && std::isfinite(ior.k_spectrum().max_value()),
                    "n and k are finite");
        (void)ior.to_string();
    });
    return 0;
}
