// Readers for the sun domain's bundled tables (see data/sun/README.md for their provenance).
#include "vitrail/sun/tables.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"

namespace vitrail::sun::detail {

static std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::stringstream ss(line);
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
}

TextTable read_text_table(const std::string& data_relative_path) {
    TextTable t;
    t.path = data_file(data_relative_path).string();
    std::ifstream in(t.path);
    if (!in) input_error("{}: cannot open", t.path);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
        ++n;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        auto cells = split_csv_line(line);
        if (t.header.empty()) {
            t.header = std::move(cells);
            continue;
        }
        if (cells.size() != t.header.size())
            input_error("{}:{}: {} cells, the header has {}", t.path, n, cells.size(), t.header.size());
        t.rows.push_back(std::move(cells));
        t.line.push_back(n);
    }
    if (t.header.empty()) input_error("{}: empty file (no header row)", t.path);
    if (t.rows.empty()) input_error("{}: no data rows", t.path);
    return t;
}

int TextTable::column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return static_cast<int>(i);
    input_error("{}: missing column '{}'", path, name);
}

double TextTable::number(size_t row, int col) const {
    const std::string& s = rows[row][static_cast<size_t>(col)];
    double v = 0.0;
    const char* end = s.data() + s.size();
    auto [p, ec] = std::from_chars(s.data(), end, v);
    if (ec != std::errc() || p != end || !std::isfinite(v))
        input_error("{}:{}: column '{}': '{}' is not a number", path, line[row], header[col], s);
    return v;
}

const EarthTerms& earth_terms() {
    static const EarthTerms terms = [] {
        EarthTerms e;
        const TextTable t = read_text_table("sun/spa/earth_periodic_terms.csv");
        const int cs = t.column("series"), ca = t.column("A"), cb = t.column("B"), cc = t.column("C");
        for (size_t i = 0; i < t.rows.size(); ++i) {
            const std::string& s = t.rows[i][cs];
            const PeriodicTerm term{t.number(i, ca), t.number(i, cb), t.number(i, cc)};
            const int k = s.size() == 2 ? s[1] - '0' : -1;
            if (s.size() == 2 && s[0] == 'L' && k >= 0 && k < 6)
                e.l[k].push_back(term);
            else if (s.size() == 2 && s[0] == 'B' && k >= 0 && k < 2)
                e.b[k].push_back(term);
            else if (s.size() == 2 && s[0] == 'R' && k >= 0 && k < 5)
                e.r[k].push_back(term);
            else
                input_error("{}:{}: unknown series '{}'", t.path, t.line[i], s);
        }
        // Row counts of Reda & Andreas (2008) Table A4.2: catches a truncated copy.
        const size_t expect_l[6] = {64, 34, 20, 7, 3, 1}, expect_r[5] = {40, 10, 6, 2, 1};
        for (int k = 0; k < 6; ++k)
            if (e.l[k].size() != expect_l[k])
                input_error("{}: series L{} has {} rows, expected {}", t.path, k, e.l[k].size(), expect_l[k]);
        for (int k = 0; k < 5; ++k)
            if (e.r[k].size() != expect_r[k])
                input_error("{}: series R{} has {} rows, expected {}", t.path, k, e.r[k].size(), expect_r[k]);
        if (e.b[0].size() != 5 || e.b[1].size() != 2) input_error("{}: series B0/B1 must have 5/2 rows", t.path);
        return e;
    }();
    return terms;
}

const std::vector<NutationTerm>& nutation_terms() {
    static const std::vector<NutationTerm> terms = [] {
        const TextTable t = read_text_table("sun/spa/nutation_periodic_terms.csv");
        int cy[5];
        for (int j = 0; j < 5; ++j) cy[j] = t.column(fmt::format("Y{}", j));
        const int ca = t.column("a"), cb = t.column("b"), cc = t.column("c"), cd = t.column("d");
        std::vector<NutationTerm> v;
        for (size_t i = 0; i < t.rows.size(); ++i) {
            NutationTerm n{};
            for (int j = 0; j < 5; ++j) n.y[j] = t.number(i, cy[j]);
            n.a = t.number(i, ca);
            n.b = t.number(i, cb);
            n.c = t.number(i, cc);
            n.d = t.number(i, cd);
            v.push_back(n);
        }
        if (v.size() != 63) input_error("{}: {} rows, Table A4.3 has 63", t.path, v.size());
        return v;
    }();
    return terms;
}

// u_definition is one of "y-Y0", "(y-Y0)/100", "y/100".
static void parse_u_definition(const TextTable& t, size_t row, const std::string& s, DeltaTPiece& p) {
    std::string d;
    for (char ch : s)
        if (ch != ' ') d += ch;
    p.u_scale = 1.0;
    if (d.size() > 4 && d.substr(d.size() - 4) == "/100") {
        p.u_scale = 100.0;
        d = d.substr(0, d.size() - 4);
    }
    if (d.size() > 2 && d.front() == '(' && d.back() == ')') d = d.substr(1, d.size() - 2);
    if (d == "y") {
        p.u_offset = 0.0;
        return;
    }
    if (d.size() > 2 && d[0] == 'y' && d[1] == '-') {
        double v = 0.0;
        auto [ptr, ec] = std::from_chars(d.data() + 2, d.data() + d.size(), v);
        if (ec == std::errc() && ptr == d.data() + d.size()) {
            p.u_offset = v;
            return;
        }
    }
    input_error("{}:{}: cannot read u_definition '{}'", t.path, t.line[row], s);
}

static std::vector<DeltaTPiece> read_delta_t(const std::string& file) {
    const TextTable t = read_text_table(file);
    const int cf = t.column("year_from"), ct = t.column("year_to"), cu = t.column("u_definition");
    std::vector<int> cc;
    for (int k = 0;; ++k) {
        auto it = std::find(t.header.begin(), t.header.end(), fmt::format("c{}", k));
        if (it == t.header.end()) break;
        cc.push_back(static_cast<int>(it - t.header.begin()));
    }
    std::vector<DeltaTPiece> v;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        DeltaTPiece p{};
        p.year_from = t.number(i, cf);
        p.year_to = t.number(i, ct);
        parse_u_definition(t, i, t.rows[i][cu], p);
        for (int c : cc) p.c.push_back(t.number(i, c));
        if (!(p.year_to > p.year_from)) input_error("{}:{}: year_to <= year_from", t.path, t.line[i]);
        if (!v.empty() && v.back().year_to != p.year_from)
            input_error("{}:{}: rows are not contiguous", t.path, t.line[i]);
        v.push_back(std::move(p));
    }
    return v;
}

const std::vector<DeltaTPiece>& delta_t_pieces_2006() {
    static const std::vector<DeltaTPiece> v = read_delta_t("sun/spa/delta_t_espenak_meeus_2006.csv");
    return v;
}
const std::vector<DeltaTPiece>& delta_t_pieces_2014() {
    static const std::vector<DeltaTPiece> v = read_delta_t("sun/spa/delta_t_espenak_2014_update.csv");
    return v;
}

static void check_increasing(const TextTable& t, const std::vector<double>& x) {
    for (size_t i = 1; i < x.size(); ++i)
        if (!(x[i] > x[i - 1])) input_error("{}:{}: wavelengths not strictly increasing", t.path, t.line[i]);
}

const Spctral2Table& spctral2_table() {
    static const Spctral2Table tab = [] {
        const TextTable t = read_text_table("sun/bird_riordan_1986_spctral2_table.csv");
        const int cw = t.column("wavelength_nm"), ce = t.column("extraterrestrial_W_m2_nm"),
                  co = t.column("ozone_abs_coeff_per_cm"), cwv = t.column("water_vapour_abs_coeff_per_cm"),
                  cm = t.column("mixed_gas_abs_coeff");
        Spctral2Table s;
        for (size_t i = 0; i < t.rows.size(); ++i) {
            s.wavelength_nm.push_back(t.number(i, cw));
            s.et_W_m2_nm.push_back(t.number(i, ce));
            s.ozone_abs_per_cm.push_back(t.number(i, co));
            s.water_abs_per_cm.push_back(t.number(i, cwv));
            s.mixed_gas_abs.push_back(t.number(i, cm));
        }
        check_increasing(t, s.wavelength_nm);
        return s;
    }();
    return tab;
}

const AstmG173& astm_g173() {
    static const AstmG173 tab = [] {
        const TextTable t = read_text_table("sun/astm_g173_03_reference_spectra.csv");
        const int cw = t.column("wavelength_nm"), ce = t.column("extraterrestrial_W_m2_nm"),
                  cg = t.column("global_tilt_37deg_W_m2_nm"), cd = t.column("direct_circumsolar_W_m2_nm");
        AstmG173 s;
        for (size_t i = 0; i < t.rows.size(); ++i) {
            s.wavelength_nm.push_back(t.number(i, cw));
            s.extraterrestrial.push_back(t.number(i, ce));
            s.global_tilt.push_back(t.number(i, cg));
            s.direct_circumsolar.push_back(t.number(i, cd));
        }
        check_increasing(t, s.wavelength_nm);
        return s;
    }();
    return tab;
}

double lerp_table(const std::vector<double>& x, const std::vector<double>& y, double at) {
    if (x.empty() || at < x.front() || at > x.back()) return 0.0;
    auto it = std::upper_bound(x.begin(), x.end(), at);
    if (it == x.end()) return y.back();
    const size_t i = static_cast<size_t>(it - x.begin());
    if (i == 0) return y.front();
    const double t = (at - x[i - 1]) / (x[i] - x[i - 1]);
    return y[i - 1] + t * (y[i] - y[i - 1]);
}

}  // namespace vitrail::sun::detail
