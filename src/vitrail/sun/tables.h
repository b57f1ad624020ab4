#pragma once
// Internal: the numeric tables of the sun domain, read once from data/sun/ at first use
// (thread-safe static initialisation) and validated with file:line errors.
#include <string>
#include <vector>

namespace vitrail::sun::detail {

// A CSV file with a header row, kept as text cells; number() converts with a file:line error.
struct TextTable {
    std::string path;
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<int> line;                      // 1-based line number of each row
    int column(const std::string& name) const;  // throws if absent
    double number(size_t row, int col) const;
};
TextTable read_text_table(const std::string& data_relative_path);

// Reda & Andreas (2008) Table A4.2: one periodic series term A*cos(B + C*JME).
struct PeriodicTerm {
    double a, b, c;
};
struct EarthTerms {
    std::vector<PeriodicTerm> l[6], b[2], r[5];
};
const EarthTerms& earth_terms();

// Reda & Andreas (2008) Table A4.3: multipliers Y0..Y4 and coefficients a, b, c, d.
struct NutationTerm {
    double y[5];
    double a, b, c, d;
};
const std::vector<NutationTerm>& nutation_terms();

// Espenak & Meeus Delta T polynomial valid on [year_from, year_to): u = (y - u_offset)/u_scale.
struct DeltaTPiece {
    double year_from, year_to, u_offset, u_scale;
    std::vector<double> c;
};
const std::vector<DeltaTPiece>& delta_t_pieces_2006();
const std::vector<DeltaTPiece>& delta_t_pieces_2014();

// Bird & Riordan (1986) SPCTRAL2 table.
struct Spctral2Table {
    std::vector<double> wavelength_nm, et_W_m2_nm, ozone_abs_per_cm, water_abs_per_cm, mixed_gas_abs;
};
const Spctral2Table& spctral2_table();

// ASTM G173-03: wavelength and the three columns (extraterrestrial, global tilt, direct+circumsolar).
struct AstmG173 {
    std::vector<double> wavelength_nm, extraterrestrial, global_tilt, direct_circumsolar;
};
const AstmG173& astm_g173();

// Linear interpolation in a table with increasing x; 0 outside [x.front(), x.back()].
double lerp_table(const std::vector<double>& x, const std::vector<double>& y, double at);

}  // namespace vitrail::sun::detail
