#pragma once
// Chromatic adaptation transforms (von Kries-type: scale cone-like responses by the ratio of the
// destination and source whites) and the white-balance setting.
//   Bradford: Lam 1985 (thesis, University of Bradford); matrix as in CIE 159:2004 / Lindbloom.
//   CAT02:    CIE 159:2004 "A colour appearance model for colour management systems: CIECAM02",
//             eq. 7 (M_CAT02).
//   von Kries: Hunt-Pointer-Estevez cone fundamentals normalised to D65 (M_HPE, Fairchild,
//             Color Appearance Models, 3rd ed. 2013, ch. 9; rows sum to D65 = (1,1,1)).
//   XYZ scaling: X, Y, Z themselves scaled (the identity as "cone" matrix; Lindbloom,
//             "Chromatic Adaptation"; Virtuelium's method="Scale").
//             (docs/color.md §2)
#include <optional>
#include <string>

#include "vitrail/color/matrix.h"
#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::color {

enum class Adaptation { None, Bradford, Cat02, VonKries, XyzScaling };
// "none", "bradford", "cat02", "vonkries" (or "von-kries"), "xyz-scaling"; InputError otherwise.
Adaptation parse_adaptation(const std::string& name);
const Mat3d& cone_matrix(Adaptation a);  // identity for None and XyzScaling

// XYZ -> XYZ matrix taking colours seen under src_white to the corresponding colours under
// dst_white (both XYZ, any common scale): M^-1 diag(M dst / M src) M.
Mat3d adaptation_matrix(Adaptation a, const Vec3d& src_white_xyz, const Vec3d& dst_white_xyz);

// White balance: "none" (no adaptation), "auto" (the scene's dominant illuminant, passed by the
// caller), the white's tristimulus values "X,Y,Z" (three numbers, Y > 0: Virtuelium's
// illumX/Y/Z), a CIE fluorescent illuminant "F1" ... "F12" (its tabulated white), or any
// illuminant_by_name form ("D65", "A", "D50", "3200K", a CSV path, ...): a spectrum's white for
// `observer`, the film's (the white's XYZ as the film would record it).
// Returns the source white's XYZ normalised to Y = 1, or nullopt for "none". InputError for
// "auto" without a scene illuminant, or a bad name.
std::optional<Vec3d> white_balance_source(
    const std::string& setting, const spectral::PiecewiseLinearSpectrum* scene_illuminant = nullptr,
    spectral::Observer::Kind observer = spectral::Observer::Kind::Cie1931_2deg);

}  // namespace vitrail::color
