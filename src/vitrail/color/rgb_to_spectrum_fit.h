#pragma once
// The optimiser that builds an RgbToSpectrumTable (Jakob & Hanika 2019 §4-5): for each table
// entry, Gauss-Newton on the three coefficients minimising the CIELAB difference (under the
// colour space's white) between the target RGB and the RGB of the sigmoid spectrum, with the
// reflectance integrated against illuminant x CMF on the 1 nm grid 360-830 nm. Entries are
// solved along the brightness axis from z = 0.2 up and down, each starting from its neighbour's
// solution (paper §5). Used by tools/rgb2spec; tests run it on a few entries only.
#include <array>

#include "vitrail/color/rgb_to_spectrum.h"
#include "vitrail/spectral/observer.h"

namespace vitrail::color {

class RgbToSpectrumFitter {
public:
    RgbToSpectrumFitter(const RgbColorSpace& space, const spectral::PiecewiseLinearSpectrum& illuminant,
                        const spectral::Observer& observer = spectral::Observer::cie1931());

    // The space the fit targets (primaries of `space`, white of the illuminant).
    const RgbColorSpace& space() const { return m_space; }

    // Coefficients are of the normalised wavelength t = (lambda - 360) / 470 while fitting.
    using Coeffs = std::array<double, 3>;
    struct Result {
        Coeffs coeffs;
        double residual = 0;  // |Delta Lab| at the end
        int iterations = 0;
    };
    // Fits one RGB (in [0,1]^3), starting from `start`.
    Result fit(const Vec3d& rgb, Coeffs start, int max_iterations = 30) const;
    // RGB (in space()) of the reflectance with normalised-wavelength coefficients c.
    Vec3d rgb_of(const Coeffs& c) const;
    // Converts normalised-wavelength coefficients to coefficients of lambda in nm.
    static SigmoidPolynomial to_nm(const Coeffs& c);

    // The whole table, res x res ratio nodes by res_z brightness nodes (threads >= 1). Prints
    // nothing; returns the worst residual in *worst.
    RgbToSpectrumTable build(int res, int res_z, int threads, double* worst = nullptr) const;

private:
    void eval(const Coeffs& c, Vec3d& xyz, std::array<Vec3d, 3>* jacobian) const;
    RgbColorSpace m_space;
    std::vector<double> m_t;                 // normalised wavelength per 1 nm sample
    std::vector<std::array<double, 3>> m_w;  // illuminant x CMF / sum(illuminant ybar)
    Vec3d m_white;
};

}  // namespace vitrail::color
