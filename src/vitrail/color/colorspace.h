#pragma once
// RGB colour spaces defined by their primaries and white point, CIE XYZ <-> RGB matrices derived
// in code from those (SMPTE RP 177-1993, "Derivation of Basic Television Color Equations"), the
// transfer functions used to encode them, and CIELAB (CIE 015:2018 §8.2.1).
//
// Primaries and whites (CIE 1931 xy):
//   sRGB        IEC 61966-2-1:1999 (= ITU-R BT.709-6)  R .640 .330  G .300 .600  B .150 .060  D65
//   Display P3  SMPTE EG 432-1:2010 (DCI-P3 primaries)  R .680 .320  G .265 .690  B .150 .060  D65
//   Rec.2020    ITU-R BT.2020-2                          R .708 .292  G .170 .797  B .131 .046  D65
//   ACEScg      SMPTE ST 2065-1 / Academy S-2014-004 (AP1)
//                                                        R .713 .293  G .165 .830  B .128 .044
//               white ACES (x, y) = (0.32168, 0.33767)
//   Adobe RGB  Adobe RGB (1998) Color Image Encoding v2005-05 §4.3, §4.2
//                                                        R .64 .33    G .21 .71    B .15 .06    D65
//   ProPhoto   ROMM RGB, ISO 22028-2:2013 / ANSI/I3A IT10.7666:2003
//                                                        R .7347 .2653  G .1596 .8404  B .0366 .0001
//               white D50 (0.3457, 0.3585)
//   D65 white (0.3127, 0.3290) as in IEC 61966-2-1 and BT.709.
// And any matrix profile: nine numbers, the XYZ -> linear RGB matrix row by row (Virtuelium's
// rgbProfile files, docs/virtuelium.md), whose white is the XYZ of RGB (1, 1, 1); linear.
#include <string>
#include <vector>

#include "vitrail/color/matrix.h"

namespace vitrail::color {

struct Chromaticity {
    double x = 0, y = 0;
};

// XYZ with luminance Y of a chromaticity; chromaticity of an XYZ (0,0 for black).
Vec3d xy_to_xyz(Chromaticity c, double Y = 1.0);
Chromaticity xyz_to_xy(const Vec3d& xyz);

// AdobeRgb: a pure gamma of 563/256 (Adobe RGB (1998) §4.3.4.2); ProPhoto: ROMM's gamma 1.8
// with a linear segment 16 v below v = 1/512 (ISO 22028-2 §5.3.2).
enum class Transfer { Srgb, Rec2020, Linear, AdobeRgb, ProPhoto };

class RgbColorSpace {
public:
    // white_xyz is the white with Y = 1; rgb (1,1,1) maps to it.
    RgbColorSpace(std::string name, Chromaticity r, Chromaticity g, Chromaticity b, Vec3d white_xyz, Transfer transfer);

    static const RgbColorSpace& srgb();
    static const RgbColorSpace& display_p3();
    static const RgbColorSpace& rec2020();
    static const RgbColorSpace& acescg();
    static const RgbColorSpace& adobe_rgb();
    static const RgbColorSpace& prophoto_rgb();
    // "srgb", "display-p3", "rec2020", "acescg", "adobe-rgb", "prophoto-rgb" (case-insensitive);
    // InputError otherwise.
    static const RgbColorSpace& by_name(const std::string& name);
    static std::vector<std::string> names();
    // A matrix profile file (see above; '#' starts a comment line), kept for the process (one
    // space per path and content: the reference stays valid); InputError naming the file when it
    // is not nine finite numbers or the matrix is singular.
    static const RgbColorSpace& from_profile(const std::string& path);
    // A name, else a profile file (what --colorspace takes).
    static const RgbColorSpace& by_name_or_profile(const std::string& choice);
    // The space whose XYZ -> RGB matrix is `xyz_to_rgb` (primaries and white derived from it).
    static RgbColorSpace from_matrix(std::string name, const Mat3d& xyz_to_rgb, Transfer transfer);

    const std::string& name() const { return m_name; }
    const Vec3d& white_xyz() const { return m_white; }
    const Mat3d& rgb_to_xyz() const { return m_rgb_to_xyz; }
    const Mat3d& xyz_to_rgb() const { return m_xyz_to_rgb; }
    Transfer transfer() const { return m_transfer; }
    Chromaticity primary(int i) const { return m_primaries[i]; }

private:
    std::string m_name;
    Chromaticity m_primaries[3];
    Vec3d m_white;
    Mat3d m_rgb_to_xyz, m_xyz_to_rgb;
    Transfer m_transfer;
};

// sRGB electro-optical encoding, IEC 61966-2-1:1999 §5.2 (linear [0,1] -> encoded [0,1]), and
// its inverse.
double srgb_encode(double linear);
double srgb_decode(double encoded);
// ITU-R BT.2020-2 Table 4 OETF (alpha = 1.09929682680944, beta = 0.018053968510807).
double rec2020_encode(double linear);
double adobe_rgb_encode(double linear);
double prophoto_encode(double linear);
double encode(Transfer t, double linear);
// Encoded [0,1] -> 8 bits, rounded to nearest and clipped to 0..255.
int to_8bit(double encoded);

// CIE 1976 L*a*b* of XYZ relative to the white XYZ (same scale as xyz).
Vec3d xyz_to_lab(const Vec3d& xyz, const Vec3d& white_xyz);

}  // namespace vitrail::color
