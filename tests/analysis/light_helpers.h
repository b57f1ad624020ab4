#pragma once
// Closed-form photometry shared by the analysis tests.
#include "vitrail/spectral/observer.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::test {

// 683 lm/W x Int s(lambda) ybar(lambda) dlambda on the CIE 1931 table's 1 nm grid (lux for an irradiance).
inline double lux_of(const spectral::DenseSpectrum& s) {
    const auto& t = spectral::Observer::cie1931().table();
    double y = 0;
    for (int l = spectral::Observer::kFirstNm; l <= spectral::Observer::kLastNm; ++l)
        y += s(float(l)) * t[l - spectral::Observer::kFirstNm][1];
    return spectral::kMaxLuminousEfficacy * y;
}

}  // namespace vitrail::test
