#include "vitrail/spectral/spectrum.h"

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"

namespace vitrail::spectral {

PiecewiseLinearSpectrum::PiecewiseLinearSpectrum(std::vector<float> lambda_nm, std::vector<float> values)
    : m_lambda(std::move(lambda_nm)), m_values(std::move(values)) {
    assert(!m_lambda.empty() && m_lambda.size() == m_values.size());
}

PiecewiseLinearSpectrum PiecewiseLinearSpectrum::constant(float c) {
    return PiecewiseLinearSpectrum({DenseSpectrum::kDenseMinNm, DenseSpectrum::kDenseMaxNm}, {c, c});
}

float PiecewiseLinearSpectrum::operator()(float l) const {
    if (l <= m_lambda.front()) return m_values.front();
    if (l >= m_lambda.back()) return m_values.back();
    const auto it = std::upper_bound(m_lambda.begin(), m_lambda.end(), l);
    const size_t i = static_cast<size_t>(it - m_lambda.begin()) - 1;
    const float t = (l - m_lambda[i]) / (m_lambda[i + 1] - m_lambda[i]);
    return m_values[i] + t * (m_values[i + 1] - m_values[i]);
}

void PiecewiseLinearSpectrum::scale(float s) {
    for (float& v : m_values) v *= s;
}

DenseSpectrum::DenseSpectrum(float c) : m_v(kDenseCount, c), m_max(c) {}

DenseSpectrum::DenseSpectrum(const PiecewiseLinearSpectrum& s) : m_v(kDenseCount) {
    for (int i = 0; i < kDenseCount; ++i) m_v[i] = s(kDenseMinNm + static_cast<float>(i));
    update_max();
}

void DenseSpectrum::update_max() { m_max = *std::max_element(m_v.begin(), m_v.end()); }

bool DenseSpectrum::is_constant() const {
    return std::all_of(m_v.begin(), m_v.end(), [&](float x) { return x == m_v.front(); });
}

DenseSpectrum& DenseSpectrum::operator*=(float s) {
    for (float& x : m_v) x *= s;
    update_max();
    return *this;
}

DenseSpectrum DenseSpectrum::operator*(const DenseSpectrum& b) const {
    DenseSpectrum r(*this);
    for (int i = 0; i < kDenseCount; ++i) r.m_v[i] *= b.m_v[i];
    r.update_max();
    return r;
}

double DenseSpectrum::integrate(float a, float b) const {
    // Trapezoid over 1 nm steps between a and b (both rounded onto the grid).
    const int ia = std::max(0, static_cast<int>(std::lround(a - kDenseMinNm)));
    const int ib = std::min(kDenseCount - 1, static_cast<int>(std::lround(b - kDenseMinNm)));
    double sum = 0.0;
    for (int i = ia; i < ib; ++i) sum += 0.5 * (static_cast<double>(m_v[i]) + m_v[i + 1]);
    return sum;
}

static std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream ss(line);
    while (std::getline(ss, cell, ',')) {
        // trim
        const auto b = cell.find_first_not_of(" \t\r");
        const auto e = cell.find_last_not_of(" \t\r");
        out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

static bool parse_double(const std::string& s, double& out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && errno != ERANGE;
}

CsvTable read_csv_table(const std::string& path, bool allow_negative) {
    // A regular file of bounded size and line length (a FIFO or /dev/zero is refused at once).
    std::istringstream in(read_text_input(path, "spectrum file"));
    constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());
    CsvTable t;
    t.path = path;
    std::string line;
    int line_no = 0;
    bool have_header = false;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        if (line[line.find_first_not_of(" \t")] == '#') continue;
        auto cells = split_csv_line(line);
        if (!have_header) {
            double dummy;
            if (parse_double(cells[0], dummy))
                input_error("{}:{}: missing header row (expected e.g. 'wavelength_nm,value')", path, line_no);
            if (cells.size() < 2) input_error("{}:{}: header needs at least two columns", path, line_no);
            t.header = cells;
            have_header = true;
            continue;
        }
        if (cells.size() != t.header.size())
            input_error("{}:{}: expected {} columns, found {}", path, line_no, t.header.size(), cells.size());
        std::vector<double> row(cells.size());
        for (size_t i = 0; i < cells.size(); ++i) {
            if (!parse_double(cells[i], row[i])) input_error("{}:{}: '{}' is not a number", path, line_no, cells[i]);
            // Values are used as floats: finite as a double is not enough (1e39 is inf as a float).
            if (!std::isfinite(row[i]) || std::fabs(row[i]) > kFloatMax)
                input_error("{}:{}: value '{}' is not a finite single-precision number", path, line_no, cells[i]);
            if (i > 0 && !allow_negative && row[i] < 0)
                input_error("{}:{}: negative value {} in column '{}'", path, line_no, cells[i], t.header[i]);
        }
        if (row[0] <= 0) input_error("{}:{}: wavelength {} nm must be positive", path, line_no, cells[0]);
        if (row[0] > kMaxWavelengthNm)
            input_error("{}:{}: wavelength {} nm is beyond {} nm (is the column in nm?)", path, line_no, cells[0],
                        kMaxWavelengthNm);
        if (!t.rows.empty()) {
            if (row[0] == t.rows.back()[0] || static_cast<float>(row[0]) == static_cast<float>(t.rows.back()[0]))
                input_error("{}:{}: duplicate wavelength {} nm", path, line_no, cells[0]);
            if (row[0] < t.rows.back()[0])
                input_error("{}:{}: wavelengths not sorted ({} nm after {} nm)", path, line_no, cells[0],
                            t.rows.back()[0]);
        }
        t.rows.push_back(std::move(row));
    }
    if (!have_header) input_error("{}: empty file (expected a header row and data rows)", path);
    if (t.rows.empty()) input_error("{}: no data rows after the header", path);
    return t;
}

PiecewiseLinearSpectrum CsvTable::column(int i) const {
    std::vector<float> l, v;
    l.reserve(rows.size());
    v.reserve(rows.size());
    for (const auto& r : rows) {
        l.push_back(static_cast<float>(r[0]));
        v.push_back(static_cast<float>(r[static_cast<size_t>(i)]));
    }
    return PiecewiseLinearSpectrum(std::move(l), std::move(v));
}

int CsvTable::column_index(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return static_cast<int>(i);
    return -1;
}

PiecewiseLinearSpectrum read_spectrum_csv(const std::string& path, int column, bool allow_negative) {
    CsvTable t = read_csv_table(path, allow_negative);
    // One value column only: a wider table is refused rather than read by position (which
    // column is meant cannot be told from the file; docs/scene-format.md, "Spectrum files").
    // The one wider layout read by position is the optical constants' wavelength_nm,n,k (docs/
    // materials.md), whose first value column is the real index by name.
    if (t.header.size() != 2 && t.header[1] != "n") {
        std::string names;
        for (size_t i = 1; i < t.header.size(); ++i) names += (i > 1 ? ", " : "") + t.header[i];
        input_error("{}: {} value columns ({}); a spectrum file has exactly one: 'wavelength_nm,value'", path,
                    t.header.size() - 1, names);
    }
    if (column != 1) input_error("{}: no value column {} (the file has one)", path, column);
    return t.column(column);
}

}  // namespace vitrail::spectral
