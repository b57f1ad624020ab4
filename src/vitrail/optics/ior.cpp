#include "vitrail/optics/ior.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/core/log.h"
#include "vitrail/core/paths.h"

namespace vitrail::optics {

using spectral::DenseSpectrum;
using spectral::kMaxWavelengthNm;

// --- IorSpectrum, ComplexIor ------------------------------------------------------------------

IorSpectrum::IorSpectrum(float constant) : m_dense(constant), m_constant(true), m_source("constant") {}

IorSpectrum::IorSpectrum(DenseSpectrum values, float min_nm, float max_nm, std::string source)
    : m_dense(std::move(values)),
      m_min_nm(min_nm),
      m_max_nm(max_nm),
      m_constant(m_dense.is_constant()),
      m_source(std::move(source)) {}

void IorSpectrum::warn_out_of_range(float lambda_nm) const {
    if (m_warned->load(std::memory_order_relaxed)) return;
    m_warned->store(true, std::memory_order_relaxed);
    log::warning_once(fmt::format("optics-range:{}:{}:{}", m_source, m_min_nm, m_max_nm),
                      fmt::format("{}: wavelength {:g} nm is outside the data range {:g}-{:g} nm; "
                                  "using the value at the nearest end (warned once)",
                                  m_source, lambda_nm, m_min_nm, m_max_nm));
}

ComplexIor::ComplexIor(IorSpectrum n, IorSpectrum k, std::string name)
    : m_n(std::move(n)), m_k(std::move(k)), m_name(std::move(name)) {}

ComplexIor ComplexIor::constant(float n, float k) {
    return ComplexIor(IorSpectrum(n), IorSpectrum(k), fmt::format("constant n={:g} k={:g}", n, k));
}

std::string ComplexIor::to_string() const {
    return fmt::format("ComplexIor[{}: n(550 nm)={:.5g} k(550 nm)={:.5g}, range n {:g}-{:g} nm]", m_name,
                       m_n.dense()(550.0f), m_k.dense()(550.0f), m_n.min_nm(), m_n.max_nm());
}

// --- Formulas ---------------------------------------------------------------------------------

namespace {

// Samples f(lambda_um) on the dense grid, holding the end values outside [min_nm, max_nm].
// Returns the first wavelength (nm) where f is not a positive number finite as a float (the
// type the spectrum keeps), or 0.
template <typename F>
DenseSpectrum dense_from_formula(F&& f, float min_nm, float max_nm, float* bad_nm) {
    *bad_nm = 0.0f;
    auto check = [&](double lambda_nm) {
        const double v = f(lambda_nm * 1e-3);
        if (!(v > 0.0) || !std::isfinite(static_cast<float>(v))) {
            if (*bad_nm == 0.0f) *bad_nm = static_cast<float>(lambda_nm);
            return 1.0;
        }
        return v;
    };
    check(min_nm);
    check(max_nm);
    return DenseSpectrum::from_function(
        [&](float lambda_nm) { return check(std::clamp<double>(lambda_nm, min_nm, max_nm)); });
}

}  // namespace

double refractiveindex_formula(int type, const std::vector<double>& coefficients, double l) {
    // C[1..17] as in the document; missing coefficients are zero.
    double c[18] = {};
    for (size_t i = 0; i < coefficients.size() && i < 17; ++i) c[i + 1] = coefficients[i];
    const double l2 = l * l;
    double n2 = 0.0;
    switch (type) {
        case 1:  // Sellmeier: n^2 - 1 = C1 + sum C_{2i} l^2 / (l^2 - C_{2i+1}^2)
            n2 = 1.0 + c[1];
            for (int i = 2; i <= 16; i += 2) n2 += c[i] * l2 / (l2 - c[i + 1] * c[i + 1]);
            break;
        case 2:  // Sellmeier-2: n^2 - 1 = C1 + sum C_{2i} l^2 / (l^2 - C_{2i+1})
            n2 = 1.0 + c[1];
            for (int i = 2; i <= 16; i += 2) n2 += c[i] * l2 / (l2 - c[i + 1]);
            break;
        case 3:  // Polynomial: n^2 = C1 + sum C_{2i} l^C_{2i+1}
            n2 = c[1];
            for (int i = 2; i <= 16; i += 2) n2 += c[i] * std::pow(l, c[i + 1]);
            break;
        case 4:  // RefractiveIndex.INFO: two generalised poles, then a polynomial
            n2 = c[1] + c[2] * std::pow(l, c[3]) / (l2 - std::pow(c[4], c[5])) +
                 c[6] * std::pow(l, c[7]) / (l2 - std::pow(c[8], c[9]));
            for (int i = 10; i <= 16; i += 2) n2 += c[i] * std::pow(l, c[i + 1]);
            break;
        case 5: {  // Cauchy: n = C1 + sum C_{2i} l^C_{2i+1}
            double n = c[1];
            for (int i = 2; i <= 10; i += 2) n += c[i] * std::pow(l, c[i + 1]);
            return n;
        }
        case 6: {  // Gases: n - 1 = C1 + sum C_{2i} / (C_{2i+1} - l^-2)
            double n = 1.0 + c[1];
            for (int i = 2; i <= 10; i += 2)
                if (c[i] != 0.0) n += c[i] / (c[i + 1] - 1.0 / l2);
            return n;
        }
        case 7: {  // Herzberger: L = 1 / (l^2 - 0.028)
            const double L = 1.0 / (l2 - 0.028);
            return c[1] + c[2] * L + c[3] * L * L + c[4] * l2 + c[5] * l2 * l2 + c[6] * l2 * l2 * l2;
        }
        case 8: {  // Retro: (n^2 - 1) / (n^2 + 2) = C1 + C2 l^2 / (l^2 - C3) + C4 l^2 = A
            const double a = c[1] + c[2] * l2 / (l2 - c[3]) + c[4] * l2;
            n2 = (1.0 + 2.0 * a) / (1.0 - a);
            break;
        }
        case 9:  // Exotic: n^2 = C1 + C2 / (l^2 - C3) + C4 (l - C5) / ((l - C5)^2 + C6)
            n2 = c[1] + c[2] / (l2 - c[3]) + c[4] * (l - c[5]) / ((l - c[5]) * (l - c[5]) + c[6]);
            break;
        default: return std::nan("");
    }
    return n2 > 0.0 ? std::sqrt(n2) : std::nan("");
}

IorSpectrum sellmeier(const std::vector<double>& b, const std::vector<double>& c_um2, float min_nm, float max_nm,
                      const std::string& source) {
    if (b.size() != c_um2.size() || b.empty())
        input_error("{}: Sellmeier needs as many B as C coefficients ({} vs {})", source, b.size(), c_um2.size());
    std::vector<double> coef{0.0};
    for (size_t i = 0; i < b.size(); ++i) {
        coef.push_back(b[i]);
        coef.push_back(c_um2[i]);
    }
    float bad = 0.0f;
    DenseSpectrum d =
        dense_from_formula([&](double l) { return refractiveindex_formula(2, coef, l); }, min_nm, max_nm, &bad);
    if (bad != 0.0f) input_error("{}: Sellmeier coefficients give n <= 0 at {:g} nm", source, bad);
    return IorSpectrum(std::move(d), min_nm, max_nm, source);
}

IorSpectrum cauchy(const std::vector<double>& coefficients, float min_nm, float max_nm, const std::string& source) {
    if (coefficients.empty()) input_error("{}: Cauchy needs at least one coefficient", source);
    float bad = 0.0f;
    DenseSpectrum d = dense_from_formula(
        [&](double l) {
            double n = 0.0;
            for (size_t i = 0; i < coefficients.size(); ++i)
                n += coefficients[i] * std::pow(l, -2.0 * static_cast<double>(i));
            return n;
        },
        min_nm, max_nm, &bad);
    if (bad != 0.0f) input_error("{}: Cauchy coefficients give n <= 0 at {:g} nm", source, bad);
    return IorSpectrum(std::move(d), min_nm, max_nm, source);
}

// --- CSV --------------------------------------------------------------------------------------

namespace {

IorSpectrum tabulated(const std::vector<float>& lambda_nm, const std::vector<float>& v, const std::string& source) {
    spectral::PiecewiseLinearSpectrum pl(lambda_nm, v);
    return IorSpectrum(DenseSpectrum(pl), lambda_nm.front(), lambda_nm.back(), source);
}

}  // namespace

ComplexIor load_ior_csv(const std::string& path) {
    const spectral::CsvTable t = spectral::read_csv_table(path, /*allow_negative=*/true);
    const int in = t.column_index("n");
    const int ik = t.column_index("k");
    if (in < 0) input_error("{}: no column 'n' (expected a header 'wavelength_nm,n,k' or 'wavelength_nm,n')", path);
    std::vector<float> lambda, n, k;
    for (size_t r = 0; r < t.rows.size(); ++r) {
        const auto& row = t.rows[r];
        if (row[in] <= 0.0) input_error("{}: row {} ({:g} nm): n = {:g} must be > 0", path, r + 1, row[0], row[in]);
        if (ik >= 0 && row[ik] < 0.0)
            input_error("{}: row {} ({:g} nm): k = {:g} must be >= 0", path, r + 1, row[0], row[ik]);
        lambda.push_back(static_cast<float>(row[0]));
        n.push_back(static_cast<float>(row[in]));
        k.push_back(ik >= 0 ? static_cast<float>(row[ik]) : 0.0f);
    }
    IorSpectrum ns = tabulated(lambda, n, path);
    IorSpectrum ks = ik >= 0 ? tabulated(lambda, k, path) : IorSpectrum(0.0f);
    return ComplexIor(std::move(ns), std::move(ks), path);
}

// --- refractiveindex.info YAML -----------------------------------------------------------------

namespace {

int line_of(const YAML::Node& node) { return node.Mark().line + 1; }

struct TableColumns {
    std::vector<float> lambda_nm;
    std::vector<std::vector<float>> cols;
};

// Rows "lambda_um v1 [v2]" of a block scalar; `first_line` is the file line of its first row.
TableColumns parse_table(const std::string& path, const std::string& field, const YAML::Node& data, int ncols) {
    TableColumns t;
    t.cols.resize(ncols);
    // A literal block scalar's mark is on its indicator line; rows start on the next line.
    int line = line_of(data) + 1;
    std::istringstream in(data.as<std::string>());
    std::string text;
    for (; std::getline(in, text); ++line) {
        std::istringstream ls(text);
        std::vector<double> v;
        std::string tok;
        while (ls >> tok) {
            char* end = nullptr;
            const double x = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
                input_error("{}:{}: {}: '{}' is not a number", path, line, field, tok);
            if (std::fabs(x) > static_cast<double>(std::numeric_limits<float>::max()))
                input_error("{}:{}: {}: '{}' is not a finite single-precision number", path, line, field, tok);
            v.push_back(x);
        }
        if (v.empty()) continue;
        if (static_cast<int>(v.size()) != ncols + 1)
            input_error("{}:{}: {}: expected {} numbers per row, found {}", path, line, field, ncols + 1, v.size());
        const double lnm = v[0] * 1000.0;  // the database's wavelengths are in micrometres
        if (!(lnm > 0.0)) input_error("{}:{}: {}: wavelength {:g} um must be positive", path, line, field, v[0]);
        if (!t.lambda_nm.empty() && !(lnm > t.lambda_nm.back()))
            input_error("{}:{}: {}: wavelengths not strictly increasing ({:g} um)", path, line, field, v[0]);
        t.lambda_nm.push_back(static_cast<float>(lnm));
        for (int c = 0; c < ncols; ++c) t.cols[c].push_back(static_cast<float>(v[c + 1]));
    }
    if (t.lambda_nm.empty()) input_error("{}:{}: {}: empty table", path, line_of(data), field);
    return t;
}

void check_values(const std::string& path, const std::string& field, const YAML::Node& data, const TableColumns& t,
                  int col, bool is_n) {
    for (size_t i = 0; i < t.lambda_nm.size(); ++i) {
        const float v = t.cols[col][i];
        if (is_n ? !(v > 0.0f) : !(v >= 0.0f))
            input_error("{}:{}: {}: {} = {:g} at {:g} um must be {}", path, line_of(data) + 1 + i, field,
                        is_n ? "n" : "k", v, t.lambda_nm[i] * 1e-3, is_n ? "> 0" : ">= 0");
    }
}

}  // namespace

ComplexIor load_refractiveindex_yaml(const std::string& path) {
    // A regular file of bounded size and line length (core/input_file.h).
    const std::string text = read_text_input(path, "YAML file");
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        input_error("{}:{}: malformed YAML: {}", path, e.mark.line + 1, e.msg);
    } catch (const YAML::BadFile&) {
        input_error("{}: cannot open file", path);
    }
    if (!root.IsMap()) input_error("{}: expected a refractiveindex.info file (a map with DATA)", path);
    const YAML::Node data = root["DATA"];
    if (!data) input_error("{}: missing field DATA", path);
    if (!data.IsSequence() || data.size() == 0)
        input_error("{}:{}: DATA must be a non-empty list of blocks", path, line_of(data));

    std::unique_ptr<IorSpectrum> n, k;
    for (size_t b = 0; b < data.size(); ++b) {
        const YAML::Node block = data[b];
        const std::string where = fmt::format("DATA[{}]", b);
        if (!block.IsMap()) input_error("{}:{}: {}: expected a map", path, line_of(block), where);
        const YAML::Node type_node = block["type"];
        if (!type_node || !type_node.IsScalar())
            input_error("{}:{}: {}: missing field 'type'", path, line_of(block), where);
        const std::string type = type_node.as<std::string>();
        auto set = [&](std::unique_ptr<IorSpectrum>& dst, IorSpectrum s, const char* what) {
            if (dst)
                input_error("{}:{}: {}.type: a second block defines {} ('{}')", path, line_of(type_node), where, what,
                            type);
            dst = std::make_unique<IorSpectrum>(std::move(s));
        };
        if (type.rfind("tabulated ", 0) == 0) {
            const std::string what = type.substr(10);
            const YAML::Node table = block["data"];
            const std::string field = where + ".data";
            if (!table || !table.IsScalar())
                input_error("{}:{}: {}: missing field 'data'", path, line_of(block), where);
            if (what == "n" || what == "k") {
                TableColumns t = parse_table(path, field, table, 1);
                check_values(path, field, table, t, 0, what == "n");
                set(what == "n" ? n : k, tabulated(t.lambda_nm, t.cols[0], path), what.c_str());
            } else if (what == "nk") {
                TableColumns t = parse_table(path, field, table, 2);
                check_values(path, field, table, t, 0, true);
                check_values(path, field, table, t, 1, false);
                set(n, tabulated(t.lambda_nm, t.cols[0], path), "n");
                set(k, tabulated(t.lambda_nm, t.cols[1], path), "k");
            } else {
                input_error(
                    "{}:{}: {}.type: unsupported type '{}' (supported: tabulated n, tabulated k, "
                    "tabulated nk, formula 1-9)",
                    path, line_of(type_node), where, type);
            }
        } else if (type.rfind("formula ", 0) == 0) {
            int ftype = 0;
            try {
                size_t used = 0;
                ftype = std::stoi(type.substr(8), &used);
                if (used != type.size() - 8) ftype = 0;
            } catch (const std::exception&) {
                ftype = 0;
            }
            if (ftype < 1 || ftype > 9)
                input_error("{}:{}: {}.type: unsupported formula '{}' (supported: formula 1-9)", path,
                            line_of(type_node), where, type);
            const YAML::Node range = block["wavelength_range"];
            const YAML::Node coef = block["coefficients"];
            if (!range) input_error("{}:{}: {}: missing field 'wavelength_range'", path, line_of(block), where);
            if (!coef) input_error("{}:{}: {}: missing field 'coefficients'", path, line_of(block), where);
            auto numbers = [&](const YAML::Node& node, const std::string& field) {
                std::vector<double> v;
                std::istringstream in(node.as<std::string>());
                std::string tok;
                while (in >> tok) {
                    char* end = nullptr;
                    const double x = std::strtod(tok.c_str(), &end);
                    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
                        input_error("{}:{}: {}: '{}' is not a number", path, line_of(node), field, tok);
                    v.push_back(x);
                }
                return v;
            };
            if (!range.IsScalar() || !coef.IsScalar())
                input_error("{}:{}: {}: wavelength_range and coefficients must be lists of numbers on one line", path,
                            line_of(block), where);
            const std::vector<double> r = numbers(range, where + ".wavelength_range");
            const std::vector<double> c = numbers(coef, where + ".coefficients");
            if (r.size() != 2 || !(r[0] > 0.0) || !(r[1] > r[0]) || r[1] > kMaxWavelengthNm * 1e-3)
                input_error("{}:{}: {}.wavelength_range: expected two increasing positive wavelengths in um", path,
                            line_of(range), where);
            if (c.empty() || c.size() > 17)
                input_error("{}:{}: {}.coefficients: expected 1 to 17 numbers, found {}", path, line_of(coef), where,
                            c.size());
            const float min_nm = static_cast<float>(r[0] * 1000.0);
            const float max_nm = static_cast<float>(r[1] * 1000.0);
            float bad = 0.0f;
            DenseSpectrum d = dense_from_formula([&](double l) { return refractiveindex_formula(ftype, c, l); }, min_nm,
                                                 max_nm, &bad);
            if (bad != 0.0f)
                input_error("{}:{}: {}.coefficients: formula {} gives no positive n at {:g} um", path, line_of(coef),
                            where, ftype, bad * 1e-3);
            set(n, IorSpectrum(std::move(d), min_nm, max_nm, path), "n");
        } else {
            input_error(
                "{}:{}: {}.type: unsupported type '{}' (supported: tabulated n, tabulated k, "
                "tabulated nk, formula 1-9)",
                path, line_of(type_node), where, type);
        }
    }
    if (!n) input_error("{}: DATA defines no refractive index n (only k)", path);
    return ComplexIor(std::move(*n), k ? std::move(*k) : IorSpectrum(0.0f), path);
}

ComplexIor load_ior_file(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (ext == ".csv") return load_ior_csv(path);
    if (ext == ".yml" || ext == ".yaml") {
        try {
            return load_refractiveindex_yaml(path);
        } catch (const YAML::Exception& e) {
            input_error("{}:{}: malformed YAML: {}", path, e.mark.line + 1, e.msg);
        }
    }
    input_error("{}: unknown optical-constants file type '{}' (expected .csv, .yml or .yaml)", path, ext);
}

// --- Library ------------------------------------------------------------------------------------

const std::vector<NamedMaterialEntry>& material_library() {
    // data/materials/README.md says why each dataset was chosen.
    static const std::vector<NamedMaterialEntry> lib = {
        {"metal/Au", "materials/metals/au_mcpeak_2015.csv", "gold,Au"},
        {"metal/Ag", "materials/metals/ag_mcpeak_2015.csv", "silver,Ag"},
        {"metal/Cu", "materials/metals/cu_mcpeak_2015.csv", "copper,Cu"},
        {"metal/Al", "materials/metals/al_mcpeak_2015.csv", "aluminium,aluminum,Al"},
        {"metal/Pb", "materials/metals/pb_mathewson_myers_1971_298K.csv", "lead,Pb"},
        {"metal/Fe", "materials/metals/fe_johnson_christy_1974.csv", "iron,Fe"},
        {"metal/Au-Johnson", "materials/metals/au_johnson_christy_1972.csv", ""},
        {"metal/Ag-Johnson", "materials/metals/ag_johnson_christy_1972.csv", ""},
        {"metal/Cu-Johnson", "materials/metals/cu_johnson_christy_1972.csv", ""},
        {"glass/BK7", "materials/glass/n_bk7_schott.yml", "N-BK7,BK7"},
        {"glass/fused-silica", "materials/glass/fused_silica_malitson_1965.yml", "fused-silica,silica"},
        {"glass/soda-lime", "materials/glass/soda_lime_rubin_1985_clear.yml", "soda-lime,window-glass"},
        {"glass/soda-lime-green", "materials/glass/soda_lime_rubin_1985_green.yml", ""},
    };
    return lib;
}

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return std::tolower(ch); });
    return s;
}

const NamedMaterialEntry* find_entry(const std::string& name) {
    const std::string key = lower(name);
    for (const auto& e : material_library()) {
        if (lower(e.name) == key) return &e;
        std::istringstream aliases(e.aliases);
        std::string a;
        while (std::getline(aliases, a, ','))
            if (lower(a) == key) return &e;
    }
    return nullptr;
}

}  // namespace

const ComplexIor& named_material(const std::string& name_or_path) {
    static std::mutex mutex;
    static std::map<std::string, std::unique_ptr<ComplexIor>> cache;
    std::string file;
    if (const NamedMaterialEntry* e = find_entry(name_or_path)) {
        file = data_file(e->file).string();
    } else {
        std::error_code ec;
        const std::string ext = lower(std::filesystem::path(name_or_path).extension().string());
        if (!std::filesystem::is_regular_file(name_or_path, ec) && ext != ".csv" && ext != ".yml" && ext != ".yaml") {
            std::string names;
            for (const auto& entry : material_library()) names += (names.empty() ? "" : ", ") + std::string(entry.name);
            input_error("unknown material '{}' (known: {}; or give a path to a .csv or .yml file)", name_or_path,
                        names);
        }
        file = name_or_path;
    }
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(file);
    if (it != cache.end()) return *it->second;
    auto ior = std::make_unique<ComplexIor>(load_ior_file(file));
    return *cache.emplace(file, std::move(ior)).first->second;
}

}  // namespace vitrail::optics
