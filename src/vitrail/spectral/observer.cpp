#include "vitrail/spectral/observer.h"

#include <cmath>

#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::spectral {

Observer::Observer(Kind kind, const std::string& file) : m_kind(kind), m_table(kCount) {
    const CsvTable t = read_csv_table(data_file(file).string());
    if (t.header.size() != 4 || t.rows.size() != static_cast<size_t>(kCount) || t.rows.front()[0] != kFirstNm ||
        t.rows.back()[0] != kLastNm)
        input_error("{}: expected 1 nm CMF rows 360-830 nm with columns wavelength,x,y,z", t.path);
    for (int i = 0; i < kCount; ++i) {
        for (int c = 0; c < 3; ++c) m_table[i][c] = static_cast<float>(t.rows[i][c + 1]);
        m_ybar_sum += t.rows[i][2];
    }
}

const Observer& Observer::get(Kind kind) {
    if (kind == Kind::Cie1964_10deg) {
        static const Observer o(kind, "cie/cie1964_10deg_xyz_cmf_1nm.csv");
        return o;
    }
    static const Observer o(kind, "cie/cie1931_2deg_xyz_cmf_1nm.csv");
    return o;
}

std::array<float, 3> Observer::cmf(float lambda_nm) const {
    const float x = lambda_nm - kFirstNm;
    if (!(x >= 0.0f) || x > kCount - 1) return {0, 0, 0};
    const int i = std::min(static_cast<int>(x), kCount - 2);
    const float t = x - static_cast<float>(i);
    const auto& a = m_table[i];
    const auto& b = m_table[i + 1];
    return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}

}  // namespace vitrail::spectral
