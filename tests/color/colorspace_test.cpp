// Output colour: matrices against the standards' published ones, adaptation, transfer
// functions, exposure, tone maps, false colour.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "vitrail/color/adaptation.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/color/illuminants.h"
#include "vitrail/color/tonemap.h"
#include "vitrail/core/error.h"
#include "support/paths.h"

using namespace vitrail;
using namespace vitrail::color;

namespace {
void expect_matrix_near(const Mat3d& a, const double (&b)[3][3], double tol) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(a[i][j], b[i][j], tol) << i << "," << j;
}
}  // namespace

TEST(ColorSpace, SrgbMatrixMatchesIec61966) {
    // IEC 61966-2-1:1999 eq. (F.8), XYZ -> linear sRGB (4 printed decimals).
    const double m[3][3] = {{3.2406, -1.5372, -0.4986}, {-0.9689, 1.8758, 0.0415}, {0.0557, -0.2040, 1.0570}};
    expect_matrix_near(RgbColorSpace::srgb().xyz_to_rgb(), m, 6e-4);
}

TEST(ColorSpace, Rec2020LuminanceRowIsBt2020LumaCoefficients) {
    // ITU-R BT.2020-2 Table 4: Y = 0.2627 R + 0.6780 G + 0.0593 B.
    const auto& m = RgbColorSpace::rec2020().rgb_to_xyz();
    EXPECT_NEAR(m[1][0], 0.2627, 1e-4);
    EXPECT_NEAR(m[1][1], 0.6780, 1e-4);
    EXPECT_NEAR(m[1][2], 0.0593, 1e-4);
}

TEST(ColorSpace, AcescgMatrixMatchesAcademyS2014004) {
    // Academy S-2014-004 (ACEScg), AP1 -> XYZ.
    const double m[3][3] = {{0.6624541811, 0.1340042065, 0.1561876870},
                            {0.2722287168, 0.6740817658, 0.0536895174},
                            {-0.0055746495, 0.0040607335, 1.0103391003}};
    expect_matrix_near(RgbColorSpace::acescg().rgb_to_xyz(), m, 1e-6);
}

TEST(ColorSpace, DisplayP3LuminanceRow) {
    // SMPTE EG 432-1 primaries with D65: Y = 0.2290 R + 0.6917 G + 0.0793 B.
    const auto& m = RgbColorSpace::display_p3().rgb_to_xyz();
    EXPECT_NEAR(m[1][0], 0.2290, 1e-4);
    EXPECT_NEAR(m[1][1], 0.6917, 1e-4);
    EXPECT_NEAR(m[1][2], 0.0793, 1e-4);
}

TEST(ColorSpace, WhiteMapsToOnesInEverySpace) {
    for (const auto& name : RgbColorSpace::names()) {
        const auto& cs = RgbColorSpace::by_name(name);
        const Vec3d rgb = cs.xyz_to_rgb() * cs.white_xyz();
        for (double v : rgb) EXPECT_NEAR(v, 1.0, 1e-12) << name;
    }
    EXPECT_THROW(RgbColorSpace::by_name("adobe"), InputError);
}

TEST(ColorSpace, AdobeRgbAndProPhotoMatchPublishedMatrices) {
    // Adobe RGB (1998) v2005-05 §4.3.4.1 (XYZ -> RGB, its D65 as (0.3127, 0.3290)), printed
    // to 4 decimals there and to 7 in Lindbloom's tables (same numbers).
    const double adobe[3][3] = {
        {2.0413690, -0.5649464, -0.3446944}, {-0.9692660, 1.8760108, 0.0415560}, {0.0134474, -0.1183897, 1.0154096}};
    expect_matrix_near(RgbColorSpace::adobe_rgb().xyz_to_rgb(), adobe, 6e-4);
    // ROMM RGB, ISO 22028-2:2013 Annex A (RGB -> XYZ, D50).
    const double romm[3][3] = {
        {0.7976749, 0.1351917, 0.0313534}, {0.2880402, 0.7118741, 0.0000857}, {0.0, 0.0, 0.8252100}};
    expect_matrix_near(RgbColorSpace::prophoto_rgb().rgb_to_xyz(), romm, 6e-4);
    // Transfers: Adobe's pure gamma 563/256; ROMM's gamma 1.8 with 16 v below 1/512, continuous there.
    EXPECT_NEAR(adobe_rgb_encode(0.18), std::pow(0.18, 256.0 / 563.0), 1e-12);
    EXPECT_NEAR(adobe_rgb_encode(1.0), 1.0, 1e-12);
    EXPECT_NEAR(prophoto_encode(1.0 / 1024), 16.0 / 1024, 1e-12);
    EXPECT_NEAR(prophoto_encode(0.5), std::pow(0.5, 1 / 1.8), 1e-12);
    EXPECT_NEAR(prophoto_encode(1.0 / 512 - 1e-12), prophoto_encode(1.0 / 512), 1e-9);
    EXPECT_EQ(&RgbColorSpace::by_name("Adobe-RGB"), &RgbColorSpace::adobe_rgb());
    EXPECT_EQ(&RgbColorSpace::by_name("prophoto-rgb"), &RgbColorSpace::prophoto_rgb());
}

TEST(ColorSpace, AProfileFileIsItsMatrixWithItsWhiteAndBadFilesAreErrorsNamingThem) {
    const std::string dir = test::test_case_dir("colorspace");
    auto write = [&](const std::string& name, const std::string& text) {
        const std::string path = dir + "/" + name;
        std::ofstream(path) << text;
        return path;
    };
    // The sRGB matrix in Virtuelium's layout (comment lines start with '#'): sRGB's primaries
    // and D65 come back, linear.
    const auto& srgb = RgbColorSpace::srgb().xyz_to_rgb();
    std::string text = "# XYZ -> RGB\n#\n";
    for (int i = 0; i < 3; ++i) text += fmt::format("{:.9f} {:.9f} {:.9f}\n", srgb[i][0], srgb[i][1], srgb[i][2]);
    const auto& p = RgbColorSpace::from_profile(write("srgb.txt", text));
    EXPECT_EQ(p.transfer(), Transfer::Linear);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(p.primary(i).x, RgbColorSpace::srgb().primary(i).x, 1e-6) << i;
        EXPECT_NEAR(p.primary(i).y, RgbColorSpace::srgb().primary(i).y, 1e-6) << i;
        EXPECT_NEAR(p.white_xyz()[i], RgbColorSpace::srgb().white_xyz()[i], 1e-6) << i;
    }
    const Vec3d one = p.xyz_to_rgb() * p.white_xyz();
    for (double v : one) EXPECT_NEAR(v, 1.0, 1e-9);
    EXPECT_EQ(&RgbColorSpace::by_name_or_profile(dir + "/srgb.txt"), &p);  // loaded once
    // Virtuelium's own Adobe RGB profile is the named space.
    if (const std::string shared = test::shared_dir(); !shared.empty()) {
        const auto& a = RgbColorSpace::from_profile(shared + "/virtuelium/data/colorimetry/rgb/AdobeRGB_D65.txt");
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                EXPECT_NEAR(a.xyz_to_rgb()[i][j], RgbColorSpace::adobe_rgb().xyz_to_rgb()[i][j], 6e-4);
    } else {
        std::printf("../shared is absent: Virtuelium's AdobeRGB_D65.txt not compared\n");
    }
    for (const auto& [name, body, says] : std::vector<std::tuple<std::string, std::string, std::string>>{
             {"eight.txt", "1 0 0\n0 1 0\n0 1\n", "has 8"},
             {"word.txt", "1 0 0\n0 one 0\n0 0 1\n", "'one' is not a number"},
             {"singular.txt", "1 0 0\n1 0 0\n0 0 1\n", "singular"},
             {"comment.txt", "1 0 0 # identity\n0 1 0\n0 0 1\n", "'#' is not a number"}}) {
        const std::string path = write(name, body);
        try {
            RgbColorSpace::from_profile(path);
            ADD_FAILURE() << name << " was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(RgbColorSpace::by_name_or_profile(dir + "/absent.txt"), InputError);
}

TEST(ColorSpace, SrgbTransferFunction) {
    EXPECT_NEAR(srgb_encode(0.0031308), 0.04045, 1e-5);
    EXPECT_NEAR(srgb_encode(0.5), 0.735357, 1e-6);
    EXPECT_DOUBLE_EQ(srgb_encode(1.0), 1.0);
    for (double v : {0.001, 0.02, 0.18, 0.7}) EXPECT_NEAR(srgb_decode(srgb_encode(v)), v, 1e-12);
    EXPECT_EQ(to_8bit(srgb_encode(1.0)), 255);
    EXPECT_EQ(to_8bit(-0.2), 0);
    EXPECT_EQ(to_8bit(1.7), 255);
    EXPECT_EQ(to_8bit(0.5), 128);
    EXPECT_NEAR(rec2020_encode(1.0), 1.0, 1e-12);
}

TEST(ColorSpace, LabOfWhiteAndGrey) {
    const Vec3d w = RgbColorSpace::srgb().white_xyz();
    const Vec3d lab = xyz_to_lab(w, w);
    EXPECT_NEAR(lab[0], 100.0, 1e-12);
    EXPECT_NEAR(lab[1], 0.0, 1e-12);
    EXPECT_NEAR(lab[2], 0.0, 1e-12);
    // Y = 0.18 -> L* = 49.496
    EXPECT_NEAR(xyz_to_lab({w[0] * 0.18, 0.18, w[2] * 0.18}, w)[0], 49.496, 1e-3);
}

TEST(Adaptation, MapsSourceWhiteExactlyToDestinationWhite) {
    const Vec3d a = white_xyz(illuminant_a()), d65 = RgbColorSpace::srgb().white_xyz();
    const Vec3d d50 = white_xyz(illuminant_d50());
    for (Adaptation m : {Adaptation::Bradford, Adaptation::Cat02, Adaptation::VonKries, Adaptation::XyzScaling}) {
        for (const auto& [src, dst] : {std::pair{a, d65}, std::pair{d50, d65}, std::pair{d65, a}}) {
            const Vec3d out = adaptation_matrix(m, src, dst) * src;
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], dst[c], 1e-12);
        }
    }
    const Mat3d id = adaptation_matrix(Adaptation::Bradford, d65, d65);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(id[i][j], i == j ? 1.0 : 0.0, 1e-12);
}

TEST(Adaptation, BradfordD50ToD65MatchesLindbloom) {
    // B. Lindbloom, "Chromatic Adaptation" (brucelindbloom.com), Bradford D50 -> D65 with
    // D50 = (0.96422, 1, 0.82521) and D65 = (0.95047, 1, 1.08883).
    const double m[3][3] = {
        {0.9555766, -0.0230393, 0.0631636}, {-0.0282895, 1.0099416, 0.0210077}, {0.0122982, -0.0204830, 1.3299098}};
    expect_matrix_near(adaptation_matrix(Adaptation::Bradford, {0.96422, 1, 0.82521}, {0.95047, 1, 1.08883}), m, 1e-6);
}

TEST(Adaptation, WhiteBalanceSettings) {
    EXPECT_FALSE(white_balance_source("none").has_value());
    const Vec3d d65 = *white_balance_source("D65");
    EXPECT_NEAR(xyz_to_xy(d65).x, 0.3127, 1e-4);
    EXPECT_NEAR(d65[1], 1.0, 1e-12);
    const auto a = illuminant_a();
    const Vec3d aw = *white_balance_source("auto", &a);
    EXPECT_NEAR(xyz_to_xy(aw).x, 0.4476, 1e-4);
    const Vec3d k3200 = *white_balance_source("3200K");
    EXPECT_NEAR(xyz_to_xy(k3200).x, 0.4234, 1e-3);  // Planckian locus at 3200 K
    EXPECT_THROW(white_balance_source("auto"), InputError);
    try {
        white_balance_source("tungsten");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("auto, none"), std::string::npos) << e.what();
    }
    EXPECT_EQ(parse_adaptation("Bradford"), Adaptation::Bradford);
    EXPECT_EQ(parse_adaptation("XYZ-scaling"), Adaptation::XyzScaling);
    EXPECT_THROW(parse_adaptation("scale"), InputError);
    // A white as X,Y,Z: normalised to Y = 1; not three numbers, or Y <= 0, or a negative X or Z:
    // an error (three numbers are never taken for a file name).
    const Vec3d t = *white_balance_source(" 0.5, 0.5 ,0.25");
    EXPECT_EQ(t, (Vec3d{1.0, 1.0, 0.5}));
    for (const char* bad : {"1,0,1", "1,-1,1", "-1,1,1", "1,1,-0.5"}) {
        try {
            white_balance_source(bad);
            FAIL() << bad;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("needs Y > 0"), std::string::npos) << e.what();
        }
    }
    for (const char* not_xyz : {"1,1", "1,1,1,1", "1,1,x", "nan,1,1"})
        EXPECT_THROW(white_balance_source(not_xyz), InputError) << not_xyz;
}

TEST(Adaptation, NamedWhitesAreTheFilmObserversWhites) {
    // A named white is the illuminant's white for the film's observer: A and D65 computed from
    // their spectra against CIE 15:2004's tabulated chromaticities (1931: A 0.44757, 0.40745;
    // 1964: A 0.45117, 0.40594, D65 0.31382, 0.33100), F1-F12 from those tables (F2, F12 here).
    using K = spectral::Observer::Kind;
    auto xy = [](const Vec3d& w) { return std::pair{w[0] / (w[0] + w[1] + w[2]), w[1] / (w[0] + w[1] + w[2])}; };
    struct Case {
        const char* name;
        K observer;
        double x, y, tol;
    };
    for (const Case& c : {Case{"A", K::Cie1931_2deg, 0.44757, 0.40745, 2e-4}, Case{"A", K::Cie1964_10deg, 0.45117, 0.40594, 2e-4},
                          Case{"D65", K::Cie1964_10deg, 0.31382, 0.33100, 2e-4},
                          Case{"F2", K::Cie1931_2deg, 0.37208, 0.37529, 1e-12},
                          Case{"f2", K::Cie1964_10deg, 0.37925, 0.36733, 1e-12},
                          Case{"F12", K::Cie1964_10deg, 0.44256, 0.39717, 1e-12}}) {
        const auto w = white_balance_source(c.name, nullptr, c.observer);
        ASSERT_TRUE(w.has_value()) << c.name;
        EXPECT_DOUBLE_EQ((*w)[1], 1.0);
        const auto [x, y] = xy(*w);
        EXPECT_NEAR(x, c.x, c.tol) << c.name;
        EXPECT_NEAR(y, c.y, c.tol) << c.name;
    }
    for (const char* not_f : {"F0", "F13", "F01", "F", "Fx"}) EXPECT_THROW(white_balance_source(not_f), InputError) << not_f;
}

TEST(Adaptation, XyzScalingScalesEachTristimulusByTheWhitesRatio) {
    // Lindbloom, "Chromatic Adaptation": XYZ scaling is M_A = I, so the transform is
    // diag(X_d/X_s, Y_d/Y_s, Z_d/Z_s) and nothing mixes the components.
    const Vec3d src{1.0985, 1.0, 0.35585}, dst{0.95047, 1.0, 1.08883};
    const Mat3d m = adaptation_matrix(Adaptation::XyzScaling, src, dst);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], i == j ? dst[i] / src[i] : 0.0, 1e-15);
}

TEST(Tonemap, CurvesAtKnownPoints) {
    EXPECT_DOUBLE_EQ(tonemap_reinhard(1.0), 0.5);
    EXPECT_DOUBLE_EQ(tonemap_reinhard(0.0), 0.0);
    EXPECT_DOUBLE_EQ(tonemap_aces(0.0), 0.0);
    EXPECT_NEAR(tonemap_aces(0.18), 0.086724 / 0.324932, 1e-6);
    EXPECT_DOUBLE_EQ(tonemap_aces(100.0), 1.0);
    EXPECT_EQ(parse_tonemap("clip"), Tonemap::None);
    EXPECT_THROW(parse_tonemap("filmic"), InputError);
}

namespace {
ImageF uniform_xyz(const Vec3d& xyz, int w = 4, int h = 3) {
    ImageF img(w, h, 3);
    for (size_t i = 0; i < img.data.size(); i += 3)
        for (int c = 0; c < 3; ++c) img.data[i + c] = static_cast<float>(xyz[c]);
    return img;
}
}  // namespace

TEST(Develop, AutoExposureMapsLogAverageToKey) {
    const Vec3d w = RgbColorSpace::srgb().white_xyz();
    const double L = 250.0;  // cd/m^2
    const ImageF img = uniform_xyz({w[0] * L, L, w[2] * L});
    DevelopSettings s;
    s.tonemap = Tonemap::None;
    double ev = 0;
    const ImageF out = develop(img, s, &ev);
    EXPECT_NEAR(ev, std::log2((L + 1e-4) / (1.2 * 0.18)), 1e-5);
    for (float v : out.data) EXPECT_NEAR(v, srgb_encode(0.18), 1e-5);
}

TEST(Develop, FixedExposureAndCompensation) {
    const Vec3d w = RgbColorSpace::srgb().white_xyz();
    const double ev = 10.0, L = 1.2 * std::exp2(ev);  // maps to exactly 1
    DevelopSettings s;
    s.tonemap = Tonemap::None;
    s.exposure_ev100 = ev;
    s.compensation_ev = -1.0;
    const ImageF out = develop(uniform_xyz({w[0] * L, L, w[2] * L}), s);
    for (float v : out.data) EXPECT_NEAR(v, srgb_encode(0.5), 1e-5);
    // Linear output keeps absolute units.
    const ImageF lin = to_linear_rgb(uniform_xyz({w[0] * L, L, w[2] * L}), s);
    for (float v : lin.data) EXPECT_NEAR(v, L, L * 1e-5);
}

TEST(Develop, WhiteBalanceTurnsTheSourceWhiteNeutral) {
    const Vec3d a = white_xyz(illuminant_a());
    DevelopSettings s;
    s.white_balance_xyz = a;
    s.exposure_ev100 = 0.0;
    s.tonemap = Tonemap::Reinhard;
    const ImageF out = develop(uniform_xyz({a[0] * 0.6, 0.6, a[2] * 0.6}), s);
    EXPECT_NEAR(out.data[0], out.data[1], 1e-5);
    EXPECT_NEAR(out.data[1], out.data[2], 1e-5);
    // Without white balance, the same pixel is orange.
    s.white_balance_xyz.reset();
    const ImageF raw = develop(uniform_xyz({a[0] * 0.6, 0.6, a[2] * 0.6}), s);
    EXPECT_GT(raw.data[0], raw.data[2] + 0.1f);
}

TEST(Falsecolor, ScaleEndsAndLegend) {
    ImageF lum(64, 200, 1);
    for (int y = 0; y < lum.height; ++y)
        for (int x = 0; x < lum.width; ++x) lum.pixel(x, y)[0] = x < 32 ? 1.0f : 1000.0f;
    const ImageF fc = falsecolor(lum, 1.0f, 1000.0f);
    EXPECT_GT(fc.width, lum.width + 40);
    EXPECT_EQ(fc.height, lum.height);
    EXPECT_EQ(fc.channels, 3);
    // min -> the palette's dark blue, max -> white
    EXPECT_FLOAT_EQ(fc.pixel(0, 0)[2], 0.5f);
    EXPECT_FLOAT_EQ(fc.pixel(0, 0)[0], 0.0f);
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(fc.pixel(63, 10)[c], 1.0f);
    // The legend area has white label pixels and a coloured bar.
    int white = 0;
    for (int y = 0; y < fc.height; ++y)
        for (int x = lum.width; x < fc.width; ++x) {
            const float* p = fc.pixel(x, y);
            white += p[0] == 1.0f && p[1] == 1.0f && p[2] == 1.0f;
        }
    EXPECT_GT(white, 100);
    EXPECT_THROW(falsecolor(lum, 0.0f, 10.0f), InputError);
    EXPECT_THROW(falsecolor(lum, 10.0f, 10.0f), InputError);
}
