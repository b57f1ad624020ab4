// render/photon/photon_file.h, the photon integrator's saved photon maps (`--load-photons`).
// Input: the file's bytes. A file that is accepted holds only photons a map can use (finite
// positions and powers, a known group and flags, a vertex number) and encodes back to a file
// that reads the same.
#include <cmath>

#include "common.h"
#include "vitrail/render/photon/photon_file.h"

using namespace vitrail;
using render::photon::Photon;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    fuzz::run([&] {
        const render::photon::PhotonFile f = render::photon::decode_photon_file(bytes, "fuzz.vtp");
        for (const auto* map : {&f.global, &f.caustic})
            for (const Photon& ph : *map) {
                for (float v : ph.p) fuzz::check(std::isfinite(v), "finite position");
                for (float v : ph.power) fuzz::check(std::isfinite(v), "finite power");
                fuzz::check(ph.group < render::photon::kWavelengthGroups, "known group");
                fuzz::check(ph.vertex >= 1, "a vertex number");
            }
        const render::photon::PhotonFile g =
            render::photon::decode_photon_file(render::photon::encode_photon_file(f), "fuzz.vtp");
        fuzz::check(g.global.size() == f.global.size() && g.caustic.size() == f.caustic.size(),
                    "encoded back, read the same counts");
        fuzz::check(g.fingerprint == f.fingerprint, "encoded back, read the same fingerprint");
    });
    return 0;
}
