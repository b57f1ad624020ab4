#pragma once
// Renders a test scene over 300-1000 nm, the flat wavelength pdf with which each sample's
// estimate of a flat spectrum is exact (docs/color.md §1), into `bins` bands: the mean radiance
// per band and pixel. Shared by the analytic tests of the ambient term and the normal maps.
#include <cstdint>

#include "support/scenes.h"
#include "vitrail/render/renderer.h"

namespace vitrail::test {

inline ImageF render_flat_pdf(scene::Scene s, int bins, uint64_t* checksum = nullptr) {
    s.settings.wavelengths = {300.0f, 1000.0f};
    render::RenderOptions o;
    o.spectral_bins = bins;
    render::RenderStats st;
    auto film = render::render_image(s, o, st);
    if (checksum) *checksum = film->checksum();
    return film->spectral(s.settings.spp);
}

}  // namespace vitrail::test
