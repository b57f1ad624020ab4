// io/mhdri.h, Virtuelium's .mhdri spectral images. Input: the file. An image that is accepted must
// be consistent (its values as many as width x height x channels, all finite) and, when its
// channels are wavelengths, readable as a spectral image and written back to the same bytes.
#include <cmath>

#include "common.h"
#include "vitrail/core/input_file.h"
#include "vitrail/io/mhdri.h"

using namespace vitrail;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_file("fuzz.mhdri", data, size);
    fuzz::run([&] {
        const io::MhdriImage m = io::read_mhdri(path);
        fuzz::check(m.width >= 1 && m.height >= 1 && !m.channels.empty(), "sizes are positive");
        fuzz::check(m.data.size() == size_t(m.width) * size_t(m.height) * m.channels.size(), "value count");
        for (float v : m.data) fuzz::check(std::isfinite(v), "values are finite");
        const io::SpectralImage s = io::to_spectral_image(m, path);
        for (int b = 1; b < s.bins(); ++b)
            fuzz::check(s.wavelengths_nm[size_t(b)] > s.wavelengths_nm[size_t(b) - 1], "wavelengths increase");
        const std::string again = io::encode_mhdri(m, path);
        fuzz::check(io::decode_mhdri(again, path).data == m.data, "written back, read the same");
    });
    return 0;
}
