// A Virtuelium .mhdri image as a spectral texture (scene/texture.h load_spectral_texture picks
// io/mhdri.h by extension): the same texture as the spectral EXR of the same values.
#include <gtest/gtest.h>

#include "support/paths.h"
#include "vitrail/core/error.h"
#include "vitrail/io/mhdri.h"
#include "vitrail/io/spectral_exr.h"
#include "vitrail/scene/texture.h"

using namespace vitrail;

TEST(MhdriTexture, SameTexelsAsTheSpectralExrOfTheSameImage) {
    io::SpectralImage im(3, 2, {400, 500, 600, 700});
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x)
            for (int b = 0; b < 4; ++b) im.pixel(x, y)[b] = 0.05f * static_cast<float>(1 + b + 4 * x + 12 * y) / 2.0f;
    const std::string mhdri = test::temp_dir() + "/texture.mhdri", exr = test::temp_dir() + "/texture_same.exr";
    io::write_mhdri(mhdri, im);
    io::write_spectral_exr(exr, im);
    const scene::SpectralTexture a =
        scene::load_spectral_texture(mhdri, 1.0f, scene::TextureFilter::kNearest, scene::TextureWrap::kClamp);
    const scene::SpectralTexture b =
        scene::load_spectral_texture(exr, 1.0f, scene::TextureFilter::kNearest, scene::TextureWrap::kClamp);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x)
            for (float l : {400.0f, 450.0f, 600.0f, 700.0f}) {
                EXPECT_EQ(a.texel(x, y, l), b.texel(x, y, l)) << x << "," << y << " " << l;
                if (l == 600.0f) {
                    EXPECT_FLOAT_EQ(a.texel(x, y, l), im.pixel(x, y)[2]);
                }
            }
    // A .mhdri whose channels are not wavelengths is refused naming the file.
    io::MhdriImage rgb;
    rgb.width = rgb.height = 1;
    rgb.channels = {"R", "G", "B"};
    rgb.data = {0.1f, 0.2f, 0.3f};
    const std::string bad = test::temp_dir() + "/texture_rgb.mhdri";
    io::write_mhdri(bad, rgb);
    try {
        scene::load_spectral_texture(bad, 1.0f, scene::TextureFilter::kNearest, scene::TextureWrap::kClamp);
        ADD_FAILURE() << "an RGB .mhdri was accepted as a spectral texture";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).find(bad), 0u) << e.what();
    }
}
