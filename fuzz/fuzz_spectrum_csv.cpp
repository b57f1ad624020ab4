// spectral/spectrum and optics/ior CSV readers. Input: one byte choosing the reader (and its
// column / sign options), then the CSV file. A table that is accepted must be usable: sorted
// finite wavelengths, finite values (a float, as the renderer uses them).
#include <cmath>

#include "common.h"
#include "vitrail/optics/ior.h"
#include "vitrail/spectral/spectrum.h"

using namespace vitrail;

namespace {
void check_spectrum(const spectral::PiecewiseLinearSpectrum& s) {
    const auto& l = s.lambdas();
    const auto& v = s.values();
    fuzz::check(!l.empty() && l.size() == v.size(), "spectrum has as many values as wavelengths");
    for (size_t i = 0; i < l.size(); ++i) {
        fuzz::check(std::isfinite(l[i]) && std::isfinite(v[i]), "spectrum wavelengths and values are finite");
        if (i) fuzz::check(l[i] > l[i - 1], "spectrum wavelengths strictly increase");
    }
    const spectral::DenseSpectrum d(s);
    fuzz::check(std::isfinite(d.max_value()), "dense spectrum is finite");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const uint8_t mode = data[0];
    const std::string path = fuzz::write_file("fuzz.csv", data + 1, size - 1);
    fuzz::run([&] {
        switch (mode % 3) {
            case 0: check_spectrum(spectral::read_spectrum_csv(path, 1 + (mode >> 2) % 3, (mode & 0x80) != 0)); break;
            case 1: {
                const spectral::CsvTable t = spectral::read_csv_table(path, (mode & 0x80) != 0);
                for (int c = 1; c < static_cast<int>(t.header.size()) && c <= 4; ++c) check_spectrum(t.column(c));
                break;
            }
            case 2: {
                const optics::ComplexIor ior = optics::load_ior_csv(path);
                fuzz::check(std::isfinite(ior.n_spectrum().max_value()) && std::isfinite(ior.k_spectrum().max_value()),
                            "n and k are finite");
                break;
            }
        }
    });
    return 0;
}
