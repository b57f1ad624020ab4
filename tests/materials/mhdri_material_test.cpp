// A Virtuelium .mhdri spectral image as a material's reflectance texture (material_loader picks
// it like a spectral EXR): the texel spectra come back, interpolated between the bands.
#include <gtest/gtest.h>

#include "support/paths.h"
#include "vitrail/core/error.h"
#include "vitrail/core/params.h"
#include "vitrail/io/mhdri.h"
#include "vitrail/scene/material_loader.h"

using namespace vitrail;
using namespace vitrail::scene;

TEST(MhdriMaterial, ReflectanceTextureFromAnMhdri) {
    io::SpectralImage im(1, 2, {400, 700});
    im.pixel(0, 0)[0] = 0.1f, im.pixel(0, 0)[1] = 0.7f;  // top row
    im.pixel(0, 1)[0] = 0.5f, im.pixel(0, 1)[1] = 0.5f;  // bottom row
    io::write_mhdri(test::temp_dir() + "/refl.mhdri", im);
    const Json j = {{"type", "diffuse"}, {"reflectance", {{"texture", "refl.mhdri"}, {"filter", "nearest"}}}};
    JsonObject o(j, "test.json", "/materials/m");
    const Material m = parse_material(o, "m", test::temp_dir());
    SampledWavelengths w;
    w.lambda = {400, 550, 700, 700};
    w.pdf.fill(1.0f / 470.0f);
    const SampledSpectrum top = m.eval({0, 0, 1}, {0, 0, 1}, w, {0.5f, 0.9f}) * kPi;
    const SampledSpectrum bottom = m.eval({0, 0, 1}, {0, 0, 1}, w, {0.5f, 0.1f}) * kPi;
    EXPECT_NEAR(top[0], 0.1f, 1e-5f);
    EXPECT_NEAR(top[1], 0.4f, 1e-5f);
    EXPECT_NEAR(top[2], 0.7f, 1e-5f);
    EXPECT_NEAR(bottom[1], 0.5f, 1e-5f);
}
