#pragma once
// The sky divided into patches for daylight coefficients (docs/light-analysis.md): Tregenza's
// 145 patches (Tregenza 1987, Lighting Res. Technol. 19(1):13-14: seven 12-degree altitude
// bands of 30, 30, 24, 24, 18, 12 and 6 patches and a zenith cap above 84 degrees), each band
// split into m bands of m times as many patches as in Reinhart & Walkenhorst's "MF:m"
// subdivision (2001, Energy and Buildings 33:683-697): 144 m^2 + 1 patches. Azimuth from
// north, clockwise (east = +x, north = +y of the scene's ENU frame).
#include <cstdint>
#include <vector>

#include "vitrail/core/math.h"

namespace vitrail::analysis {

class SkyPatches {
public:
    explicit SkyPatches(int subdivision = 1);
    int subdivision() const { return m_m; }
    uint32_t count() const { return static_cast<uint32_t>(m_first.back() + 1); }
    // The patch of an upward direction (dir.z > 0).
    uint32_t index(Vec3f dir) const;
    double solid_angle(uint32_t patch) const;
    // n x n points of the patch spread evenly over its solid angle (for patch averages).
    std::vector<Vec3f> points(uint32_t patch, int n) const;

private:
    struct Band {
        double alt_lo, alt_hi;  // radians
        int count;
    };
    int m_m;
    std::vector<Band> m_bands;
    std::vector<int> m_first;  // first patch of each band; the last entry: the cap's
};

}  // namespace vitrail::analysis
