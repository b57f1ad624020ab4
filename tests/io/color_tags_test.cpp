// The colour tags of image outputs (io/image_io.h): a PNG or EXR says which RGB space its
// pixels are in, so that a viewer shows an Adobe RGB or ProPhoto image as such.
#include <gtest/gtest.h>

#include <fstream>

#include "support/cli.h"
#include "vitrail/core/error.h"
#include "vitrail/io/image_io.h"
#include "vitrail/io/spectral_exr.h"

using namespace vitrail;

namespace {

std::string tmp(const std::string& name) { return test::fresh_scratch("color_tags", name); }

ImageF grey(int channels) {
    ImageF img(4, 3, channels);
    for (float& v : img.data) v = 0.5f;
    return img;
}

// The tag's r, g, b and white chromaticities are the space's, to the precision of the file
// (PNG cHRM: 1e-5; EXR: float).
void expect_chromaticities(const io::ColorTags& t, const color::RgbColorSpace& cs, double tol) {
    ASSERT_TRUE(t.chromaticities.has_value());
    const auto& c = *t.chromaticities;
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(c[i].x, cs.primary(i).x, tol) << cs.name() << " primary " << i;
        EXPECT_NEAR(c[i].y, cs.primary(i).y, tol) << cs.name() << " primary " << i;
    }
    const color::Chromaticity w = color::xyz_to_xy(cs.white_xyz());
    EXPECT_NEAR(c[3].x, w.x, tol) << cs.name() << " white";
    EXPECT_NEAR(c[3].y, w.y, tol) << cs.name() << " white";
}

}  // namespace

TEST(ColorTags, PngIsSrgbByDefaultAndOtherSpacesCarryTheirPrimariesWhiteAndGamma) {
    const std::string srgb = tmp("srgb.png");
    io::write_png8(srgb, grey(3));
    const io::ColorTags s = io::read_png_color_tags(srgb);
    EXPECT_TRUE(s.srgb);
    ASSERT_TRUE(s.gamma.has_value());
    EXPECT_NEAR(*s.gamma, 0.45455, 1e-5);  // what the sRGB chunk comes with (PNG 1.2 §4.2.2.3)

    struct Case {
        const color::RgbColorSpace* cs;
        double gamma;
    } cases[] = {{&color::RgbColorSpace::adobe_rgb(), 256.0 / 563.0},
                 {&color::RgbColorSpace::prophoto_rgb(), 1.0 / 1.8},
                 {&color::RgbColorSpace::display_p3(), 1.0 / 2.2},
                 {&color::RgbColorSpace::rec2020(), 0.45}};
    std::string prophoto;
    for (const Case& c : cases) {
        const std::string path = tmp(c.cs->name() + ".png");
        if (c.cs == &color::RgbColorSpace::prophoto_rgb()) prophoto = path;
        io::write_png8(path, grey(3), c.cs);
        const io::ColorTags t = io::read_png_color_tags(path);
        EXPECT_FALSE(t.srgb) << c.cs->name();
        ASSERT_TRUE(t.gamma.has_value()) << c.cs->name();
        EXPECT_NEAR(*t.gamma, c.gamma, 1e-5) << c.cs->name();
        expect_chromaticities(t, *c.cs, 1e-5);
    }
    // ProPhoto's white is D50, Adobe RGB's D65: the tags differ where the spaces do.
    const auto pro = io::read_png_color_tags(prophoto);
    EXPECT_NEAR((*pro.chromaticities)[3].x, 0.3457, 1e-4);
    EXPECT_NEAR((*pro.chromaticities)[0].x, 0.7347, 1e-4);
}

TEST(ColorTags, APngInASpaceCHrmCannotHoldIsWrittenWithGammaOnly) {
    // ACES AP0 (SMPTE ST 2065-1): its blue primary has y = -0.0770, outside what cHRM holds. The
    // picture is written all the same, with gAMA and without cHRM; the EXR keeps them all.
    color::Mat3d ap0;
    ap0[0] = {1.0498110175, 0.0, -0.0000974845};
    ap0[1] = {-0.4959030231, 1.3733130458, 0.0982400361};
    ap0[2] = {0.0, 0.0, 0.9912520182};
    const color::RgbColorSpace cs = color::RgbColorSpace::from_matrix("ap0", ap0, color::Transfer::Linear);
    ASSERT_LT(cs.primary(2).y, 0.0);
    const std::string png = tmp("ap0.png"), exr = tmp("ap0.exr");
    io::write_png8(png, grey(3), &cs);
    const io::ColorTags t = io::read_png_color_tags(png);
    EXPECT_FALSE(t.chromaticities.has_value());
    EXPECT_FALSE(t.srgb);
    ASSERT_TRUE(t.gamma.has_value());
    EXPECT_NEAR(*t.gamma, 1.0, 1e-5);
    io::write_exr(exr, grey(3), {}, &cs);
    expect_chromaticities(io::read_exr_color_tags(exr), cs, 1e-6);
}

TEST(ColorTags, ExrRgbCarriesChromaticitiesAndOtherChannelsDoNot) {
    const std::string srgb = tmp("srgb.exr"), adobe = tmp("adobe.exr"), lum = tmp("lum.exr");
    io::write_exr(srgb, grey(3));
    io::write_exr(adobe, grey(3), {}, &color::RgbColorSpace::adobe_rgb());
    io::write_exr(lum, grey(1), {"Y"}, &color::RgbColorSpace::adobe_rgb());
    expect_chromaticities(io::read_exr_color_tags(srgb), color::RgbColorSpace::srgb(), 1e-6);
    expect_chromaticities(io::read_exr_color_tags(adobe), color::RgbColorSpace::adobe_rgb(), 1e-6);
    EXPECT_NEAR((*io::read_exr_color_tags(adobe).chromaticities)[1].x, 0.21, 1e-6);
    EXPECT_FALSE(io::read_exr_color_tags(lum).chromaticities.has_value()) << "a luminance map has no RGB to tag";

    // A spectral EXR's RGB preview is tagged like an RGB EXR.
    io::SpectralImage si(4, 3, {450.0f, 550.0f, 650.0f});
    for (float& v : si.data) v = 1.0f;
    const ImageF rgb = grey(3);
    const std::string spec = tmp("spec.exr"), spec_bare = tmp("spec_bare.exr");
    io::write_spectral_exr(spec, si, &rgb, &color::RgbColorSpace::prophoto_rgb());
    expect_chromaticities(io::read_exr_color_tags(spec), color::RgbColorSpace::prophoto_rgb(), 1e-6);
    io::write_spectral_exr(spec_bare, si);
    EXPECT_FALSE(io::read_exr_color_tags(spec_bare).chromaticities.has_value()) << "no preview, no RGB to tag";
}

TEST(ColorTags, ReadingTagsOfABadFileIsAnInputErrorNamingIt) {
    const std::string bad = tmp("not_an_image.png");
    { std::ofstream(bad) << "plain text"; }
    for (auto read : {io::read_png_color_tags, io::read_exr_color_tags}) {
        try {
            read(bad);
            FAIL() << "no error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
}
