#pragma once
// Clear-sky spectral radiance: the SPCTRAL2 diffuse horizontal spectrum D_h(lambda) spread over
// the upper hemisphere by the CIE standard clear sky (CIE S 011/E:2003 = ISO 15469:2004,
// type 12: "CIE standard clear sky, low luminance turbidity"), factorised as
//     L(w, lambda) = D_h(lambda) g(w) / Int_{upper hemisphere} g(w') cos(theta') dw'
// so that the irradiance it gives a horizontal plane equals D_h at every wavelength. The
// angular shape g is achromatic (a known simplification: the real clear sky is bluer near the
// zenith and whiter near the horizon). Below the horizon (dir.z <= 0) the radiance is zero,
// and so is the whole sky when the sun is below the horizon (no twilight).
//
// g(w) = f(chi) phi(Z) with Z the zenith angle of w and chi its angle to the sun:
//   gradation  phi(Z) = 1 + a exp(b / cos Z)                          (phi(90 deg) = 1)
//   indicatrix f(chi) = 1 + c (exp(d chi) - exp(d pi/2)) + e cos^2 chi
//   type 12: a = -1, b = -0.32, c = 10, d = -3, e = 0.45.
//
// Other skies (docs/light-analysis.md): the 15 CIE general skies of the same standard (SkySpec
// cie:N, parameters cie_general_sky()) and the CIE standard overcast sky of Moon & Spencer
// (1942), adopted by the CIE in 1955: L(Z) = L_z (1 + 2 cos Z) / 3, whatever the sun.
#include <optional>
#include <string>

#include "vitrail/core/math.h"
#include "vitrail/spectral/sampled.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::sun {

struct CieSkyParameters {
    double a = -1.0, b = -0.32, c = 10.0, d = -3.0, e = 0.45;  // CIE S 011 type 12
    bool moon_spencer = false;  // the CIE standard overcast sky (1 + 2 cos Z) / 3 instead of f phi
};

// Which sky a "sun" entry lights (scene key sun.sky, --sky clear|overcast|cie:N).
//  - clear: CIE type 12 with SPCTRAL2's diffuse spectrum and the direct beam (as before);
//  - overcast: the CIE standard overcast sky, no direct beam;
//  - cie:N: CIE general sky N (1-15); the direct beam only for N >= 7 (the sun is out).
// Every kind has SPCTRAL2's diffuse horizontal spectrum for the hour as its spectral shape;
// its absolute level is horizontal_illuminance_lux when given, else SPCTRAL2's for the skies
// with the sun out, else (overcast, cie:1-6) Krochmann & Seidl's overcast horizontal
// illuminance 300 + 21000 sin(gamma_s) lux (docs/light-analysis.md).
struct SkySpec {
    enum class Kind { Clear, Overcast, Cie } kind = Kind::Clear;
    int cie_type = 12;
    std::optional<double> horizontal_illuminance_lux;
    bool sun_out() const { return kind == Kind::Clear || (kind == Kind::Cie && cie_type >= 7); }
    bool overcast() const { return kind == Kind::Overcast; }
    CieSkyParameters parameters() const;
    std::string name() const;  // "clear", "overcast", "cie:N"
};
// "clear", "overcast" or "cie:N" (1 <= N <= 15); InputError naming `what` otherwise.
SkySpec parse_sky_kind(const std::string& text, const std::string& what);
// CIE S 011/E:2003 table 1: gradation (a, b) and indicatrix (c, d, e) of general sky `type` 1-15.
CieSkyParameters cie_general_sky(int type);
// Krochmann & Seidl (1974): horizontal illuminance of the overcast sky, lux, sun at elevation
// gamma_s (0 below the horizon).
double overcast_horizontal_illuminance_lux(double sun_elevation_deg);

class SkyModel {
public:
    SkyModel() = default;  // a black sky
    // sun_dir_enu: unit vector to the (apparent) sun. diffuse_horizontal: W m^-2 nm^-1.
    SkyModel(Vec3f sun_dir_enu, const spectral::PiecewiseLinearSpectrum& diffuse_horizontal,
             const CieSkyParameters& p = {});

    // W m^-2 sr^-1 nm^-1 towards the observer from direction dir_enu (unit, pointing at the sky).
    float radiance(Vec3f dir_enu, float lambda_nm) const {
        const float g = relative(dir_enu);
        return g == 0.0f ? 0.0f : m_diffuse(lambda_nm) * g;
    }
    template <int N>
    spectral::SampledSpectrumN<N> radiance(Vec3f dir_enu, const spectral::SampledWavelengthsN<N>& w) const {
        spectral::SampledSpectrumN<N> r;
        const float g = relative(dir_enu);
        for (int i = 0; i < N; ++i) r.v[i] = g == 0.0f ? 0.0f : m_diffuse(w.lambda[i]) * g;
        return r;
    }
    // g(w) / Int g cos, in sr^-1 (zero below the horizon or for a black sky).
    float relative(Vec3f dir_enu) const {
        if (!m_active || dir_enu.z <= 0.0f) return 0.0f;
        return static_cast<float>(shape(dir_enu) * m_inv_norm);
    }
    // The unnormalised CIE shape g(w) for a direction above the horizon.
    double shape(Vec3f dir_enu) const;
    double normalisation() const { return m_norm; }  // Int g cos dw (sr)
    const spectral::DenseSpectrum& diffuse_horizontal() const { return m_diffuse; }
    Vec3f sun_direction() const { return m_sun; }
    bool active() const { return m_active; }

private:
    Vec3f m_sun{0, 0, 1};
    CieSkyParameters m_p;
    spectral::DenseSpectrum m_diffuse;
    double m_norm = 0.0, m_inv_norm = 0.0;
    double m_indicatrix_offset = 0.0;  // exp(d pi/2)
    bool m_active = false;
};

}  // namespace vitrail::sun
