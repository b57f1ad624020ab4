// Optical constants: formulas 1-9, tabulated data, CSV, library names, range clamping, errors.
#include "vitrail/optics/ior.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include <string>

#include "support/paths.h"
#include "vitrail/core/error.h"

namespace vitrail::optics {
namespace {

using test::test_data;
using test::write_temp;

std::string formula_yaml(int type, const std::string& coefficients, const std::string& range = "0.3 2.0") {
    return "DATA:\n  - type: formula " + std::to_string(type) + "\n    wavelength_range: " + range +
           "\n    coefficients: " + coefficients + "\n";
}

ComplexIor load_text(const std::string& name, const std::string& text) {
    return load_refractiveindex_yaml(write_temp(name, text));
}

// Expected values below were computed by hand (Python, double precision) from the formulas of
// the database document "Dispersion formulas" (2014-06-29), lambda in um.
TEST(Ior, DatabaseFormulaFiles) {
    // Formula 1, fused silica (Malitson 1965): n_d(587.56 nm) = 1.45846 (Malitson's table: 1.4585).
    EXPECT_NEAR(
        refractiveindex_formula(1, {0, 0.6961663, 0.0684043, 0.4079426, 0.1162414, 0.8974794, 9.896161}, 0.5875618),
        1.458463687, 1e-9);
    const ComplexIor silica = load_refractiveindex_yaml(test_data("optics/main_SiO2_Malitson.yml"));
    EXPECT_NEAR(silica.n(587.56f), 1.45846, 2e-5);
    // Formula 1, sapphire e-ray at 500 nm: 1.76604997.
    EXPECT_NEAR(load_refractiveindex_yaml(test_data("optics/main_Al2O3_Malitson-e.yml")).n(500.0f), 1.7660500, 2e-6);
    // Formula 2, barium gallogermanate at 1000 nm: 1.73182610.
    EXPECT_NEAR(load_refractiveindex_yaml(test_data("optics/glass_misc_BGG_Zelmon.yml")).n(1000.0f), 1.7318261, 2e-6);
    // Formula 5 (Cauchy) + tabulated k, Rubin window glass at 500 nm:
    // 1.5130 - 0.003169 * 0.25 + 0.003962 / 0.25 = 1.52805575; k(500 nm) = 1.492e-7.
    const ComplexIor rubin = load_refractiveindex_yaml(test_data("optics/glass_misc_soda-lime_Rubin-clear.yml"));
    EXPECT_NEAR(rubin.n(500.0f), 1.52805575, 2e-6);
    EXPECT_NEAR(rubin.k(500.0f), 1.492e-7, 1e-12);
    EXPECT_TRUE(rubin.is_dispersive());
    EXPECT_TRUE(rubin.is_absorbing());
    // Formula 6 (gases), argon at 0 C, 500 nm: 1 + 6.7867e-5 + 3.0182943e-2 / (144 - 4) = 1.00028345945.
    EXPECT_NEAR(load_refractiveindex_yaml(test_data("optics/main_Ar_Peck-0C.yml")).n(500.0f), 1.00028346, 2e-7);
}

TEST(Ior, SyntheticFormulas) {
    // Formula 2 (Sellmeier-2), N-BK7: n_d = 1.5168000 (SCHOTT catalogue 1.51680).
    EXPECT_NEAR(load_text("f2.yml",
                          formula_yaml(2, "0 1.03961212 0.00600069867 0.231792344 0.0200179144 1.01046945 103.560653"))
                    .n(587.5618f),
                1.51680, 2e-6);
    // Formula 3: n^2 = 2.25 + 0.01 l^-2 - 0.002 l^2; at 0.5 um: sqrt(2.2895) = 1.51310938.
    EXPECT_NEAR(load_text("f3.yml", formula_yaml(3, "2.25 0.01 -2 -0.002 2")).n(500.0f), 1.51310938, 2e-6);
    // Formula 4: n^2 = 2 + 0.5 l^2 / (l^2 - 0.1^1) + 0.02 l^2 / (l^2 - 3^2) + 0.001 l^2 = 2.83300...
    EXPECT_NEAR(load_text("f4.yml", formula_yaml(4, "2.0 0.5 2 0.1 1 0.02 2 3 2 0.001 2", "0.4 2.0")).n(500.0f),
                1.68315534, 2e-6);
    // Formula 5: Cauchy as in Rubin.
    EXPECT_NEAR(load_text("f5.yml", formula_yaml(5, "1.5130 -0.003169 2 0.003962 -2")).n(500.0f), 1.52805575, 2e-6);
    // Formula 6 with the argon coefficients.
    EXPECT_NEAR(load_text("f6.yml", formula_yaml(6, "6.7867E-5 3.0182943E-2 144")).n(500.0f), 1.00028346, 2e-7);
    // Formula 7 (Herzberger): 1.5 + 0.005 L + 1e-4 L^2 - 0.001 l^2 + 1e-5 l^4, L = 1 / (l^2 - 0.028).
    EXPECT_NEAR(load_text("f7.yml", formula_yaml(7, "1.5 0.005 0.0001 -0.001 0.00001 0")).n(500.0f), 1.52430220, 2e-6);
    // Formula 8 (Retro): A = 0.3 + 0.01 l^2 / (l^2 - 0.01) - 0.001 l^2, n = sqrt((1 + 2A) / (1 - A)).
    EXPECT_NEAR(load_text("f8.yml", formula_yaml(8, "0.3 0.01 0.01 -0.001")).n(500.0f), 1.53260450, 2e-6);
    // Formula 9 (Exotic): n^2 = 2.2 + 0.02 / (l^2 - 0.01) + 0.05 (l - 0.3) / ((l - 0.3)^2 + 0.01).
    EXPECT_NEAR(load_text("f9.yml", formula_yaml(9, "2.2 0.02 0.01 0.05 0.3 0.01")).n(500.0f), 1.57585955, 2e-6);
}

TEST(Ior, SellmeierAndCauchyHelpers) {
    const IorSpectrum bk7 =
        sellmeier({1.03961212, 0.231792344, 1.01046945}, {0.00600069867, 0.0200179144, 103.560653}, 300.0f, 2500.0f);
    EXPECT_NEAR(bk7(587.5618f), 1.51680, 2e-6);
    EXPECT_NEAR(bk7(486.1327f), 1.52238, 1e-5);                         // n_F (SCHOTT: 1.52238)
    EXPECT_NEAR(bk7(656.2725f), 1.51432, 1e-5);                         // n_C (SCHOTT: 1.51432)
    const IorSpectrum c = cauchy({1.5130, 0.003962}, 310.0f, 4600.0f);  // without the l^2 term
    EXPECT_NEAR(c(500.0f), 1.5130 + 0.003962 / 0.25, 2e-6);
    EXPECT_THROW(cauchy({-1.0}, 300.0f, 800.0f), InputError);
}

TEST(Ior, AFormulaThatOverflowsAFloatInItsRangeIsAnInputError) {
    // Formula 5 (Cauchy) n = C1 + C2 lambda^C3 with C3 = 144 over [0.4679, 2.0587] um: 4e43 at
    // the long end, finite as a double, infinite as the float the spectrum keeps (a fuzz finding).
    EXPECT_THROW(load_text("f5_overflow.yml", formula_yaml(5, "6.7867E-5 3.0182943E-2 144", "0.4679 2.0587")),
                 InputError);
    // The same formula over a range where it stays finite loads.
    EXPECT_NO_THROW(load_text("f5_finite.yml", formula_yaml(5, "6.7867E-5 3.0182943E-2 144", "0.4679 1.5")));
}

TEST(Ior, TabulatedNkIsInterpolatedLinearly) {
    // Johnson & Christy gold rows 548.6 nm (0.43, 2.455) and 582.1 nm (0.29, 2.863):
    // at 550 nm t = 1.4 / 33.5, n = 0.424149, k = 2.472051.
    const ComplexIor au = load_refractiveindex_yaml(test_data("optics/main_Au_Johnson.yml"));
    EXPECT_NEAR(au.n(550.0f), 0.424149, 1e-5);
    EXPECT_NEAR(au.k(550.0f), 2.472051, 1e-5);
    EXPECT_NEAR(au.n_spectrum().min_nm(), 187.9f, 1e-3);
    // The CSV copy of McPeak gold: on its 10 nm grid the value is the row.
    const ComplexIor& mc = named_material("metal/Au");
    EXPECT_NEAR(mc.n(550.0f), 0.323930966, 1e-6);
    EXPECT_NEAR(mc.k(550.0f), 2.597158307, 1e-6);
    EXPECT_NEAR(mc.n(555.0f), 0.5 * (0.323930966 + mc.n(560.0f)), 1e-6);
}

TEST(Ior, CsvWithNOnly) {
    const ComplexIor m = load_ior_csv(write_temp("n_only.csv", "wavelength_nm,n\n400,1.6\n800,1.5\n"));
    EXPECT_NEAR(m.n(600.0f), 1.55, 1e-6);
    EXPECT_EQ(m.k(600.0f), 0.0f);
    EXPECT_FALSE(m.is_absorbing());
}

TEST(Ior, OutOfRangeClampsWithOneWarning) {
    const std::string path = write_temp("clamp.csv", "wavelength_nm,n,k\n400,1.6,0.1\n800,1.5,0.2\n");
    const ComplexIor m = load_ior_csv(path);
    testing::internal::CaptureStderr();
    const float below = m.n(300.0f);
    const float above = m.k(900.0f);
    m.n(250.0f);
    m.n(1000.0f);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_FLOAT_EQ(below, 1.6f);
    EXPECT_FLOAT_EQ(above, 0.2f);
    EXPECT_NE(err.find(path), std::string::npos) << err;
    EXPECT_NE(err.find("400-800 nm"), std::string::npos) << err;
    size_t count = 0;
    for (size_t p = err.find("warning"); p != std::string::npos; p = err.find("warning", p + 1)) ++count;
    EXPECT_EQ(count, 1u) << err;
    // A formula block warns with its own range too.
    const ComplexIor rubin = load_refractiveindex_yaml(test_data("optics/glass_misc_soda-lime_Rubin-clear.yml"));
    testing::internal::CaptureStderr();
    const float n300 = rubin.n(300.0f);
    rubin.n(305.0f);
    const std::string err2 = testing::internal::GetCapturedStderr();
    EXPECT_NEAR(n300, rubin.n(310.0f), 1e-7f);
    EXPECT_NE(err2.find("Rubin-clear.yml"), std::string::npos) << err2;
    EXPECT_NE(err2.find("310-4600 nm"), std::string::npos) << err2;
}

TEST(Ior, LibraryNamesAndAliases) {
    EXPECT_EQ(&named_material("gold"), &named_material("metal/Au"));
    EXPECT_EQ(&named_material("silver"), &named_material("metal/Ag"));
    EXPECT_EQ(&named_material("copper"), &named_material("metal/Cu"));
    EXPECT_EQ(&named_material("aluminium"), &named_material("aluminum"));
    EXPECT_EQ(&named_material("aluminium"), &named_material("metal/Al"));
    EXPECT_EQ(&named_material("lead"), &named_material("metal/Pb"));
    EXPECT_EQ(&named_material("iron"), &named_material("metal/Fe"));
    EXPECT_EQ(&named_material("N-BK7"), &named_material("glass/BK7"));
    EXPECT_EQ(&named_material("n-bk7"), &named_material("glass/BK7"));
    // BK7 from the bundled file: n_d and its tiny k (SCHOTT: 6.9658e-9 at 546 nm).
    const ComplexIor& bk7 = named_material("glass/BK7");
    EXPECT_NEAR(bk7.n(587.5618f), 1.51680, 2e-6);
    EXPECT_NEAR(bk7.k(546.0f), 6.9658e-9, 1e-13);
    EXPECT_NEAR(named_material("glass/fused-silica").n(587.56f), 1.45846, 2e-5);
    EXPECT_NEAR(named_material("glass/soda-lime").n(589.3f), 1.5233, 1e-4);
    // Iron: J&C 1974 at 550 nm, n 2.950, k 2.932 (../shared/data/README.md).
    EXPECT_NEAR(named_material("iron").n(550.0f), 2.950, 1e-3);
    EXPECT_NEAR(named_material("iron").k(550.0f), 2.932, 1e-3);
    // Any file path works.
    EXPECT_NEAR(named_material(test_data("optics/main_Ar_Peck-0C.yml")).n(500.0f), 1.00028346, 2e-7);
}

// Runs f, expects an InputError whose message contains every one of `parts`.
template <typename F>
void expect_input_error(F&& f, std::initializer_list<std::string> parts) {
    try {
        f();
        ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
}

TEST(Ior, BadInputNamesFileAndField) {
    expect_input_error([] { named_material("unobtainium"); }, {"unknown material 'unobtainium'", "metal/Au"});
    expect_input_error([] { load_refractiveindex_yaml("/nonexistent/x.yml"); }, {"/nonexistent/x.yml", "not found"});
    // Only regular files are opened: a device or a FIFO is refused at once, never read.
    expect_input_error([] { load_refractiveindex_yaml("/dev/zero"); }, {"/dev/zero", "not a regular file"});
    const std::string fifo = test::temp_dir() + "/ior_fifo.yml";
    std::filesystem::remove(fifo);
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
    expect_input_error([&] { load_refractiveindex_yaml(fifo); }, {fifo, "FIFO"});
    // A value finite as a double but not as a float.
    const std::string huge =
        test::write_temp("huge_n.yml", "DATA:\n  - type: tabulated n\n    data: |\n      0.5 1e39\n");
    expect_input_error([&] { load_refractiveindex_yaml(huge); }, {"huge_n.yml:4", "single-precision"});
    expect_input_error([] { named_material("/nonexistent/x.csv"); }, {"/nonexistent/x.csv"});
    const std::string f10 = write_temp("f10.yml", formula_yaml(10, "1 2 3"));
    expect_input_error([&] { load_refractiveindex_yaml(f10); }, {f10 + ":2:", "DATA[0].type", "formula 10"});
    const std::string neg_n =
        write_temp("neg_n.yml", "DATA:\n  - type: tabulated n\n    data: |\n        0.4 1.5\n        0.5 -1.5\n");
    expect_input_error([&] { load_refractiveindex_yaml(neg_n); }, {neg_n + ":5:", "DATA[0].data", "n = -1.5", "> 0"});
    const std::string neg_k = write_temp(
        "neg_k.yml", "DATA:\n  - type: tabulated nk\n    data: |\n        0.4 1.5 0.1\n        0.5 1.5 -0.1\n");
    expect_input_error([&] { load_refractiveindex_yaml(neg_k); }, {neg_k + ":5:", "k = -0.1", ">= 0"});
    const std::string empty = write_temp("empty.yml", "DATA:\n  - type: tabulated k\n    data: |\n\n");
    expect_input_error([&] { load_refractiveindex_yaml(empty); }, {empty, "DATA[0].data", "empty table"});
    const std::string bad =
        write_temp("bad.yml", "DATA:\n  - type: formula 2\n    coefficients: [1, 2\n  wavelength_range: 0.3 0.4\n");
    expect_input_error([&] { load_refractiveindex_yaml(bad); }, {bad + ":", "malformed YAML"});
    const std::string no_range = write_temp("no_range.yml", "DATA:\n  - type: formula 2\n    coefficients: 0 1 0.01\n");
    expect_input_error([&] { load_refractiveindex_yaml(no_range); }, {no_range, "wavelength_range"});
    const std::string only_k = write_temp("only_k.yml", "DATA:\n  - type: tabulated k\n    data: |\n        0.4 0.1\n");
    expect_input_error([&] { load_refractiveindex_yaml(only_k); }, {only_k, "no refractive index n"});
    const std::string nonpos = write_temp("nonpos.yml", formula_yaml(2, "-5 0.1 0.01"));
    expect_input_error([&] { load_refractiveindex_yaml(nonpos); }, {nonpos + ":4:", "DATA[0].coefficients"});
    const std::string csv_k = write_temp("neg_k.csv", "wavelength_nm,n,k\n400,1.5,0.1\n500,1.5,-0.1\n");
    expect_input_error([&] { load_ior_csv(csv_k); }, {csv_k, "row 2", "k = -0.1"});
    const std::string csv_n = write_temp("zero_n.csv", "wavelength_nm,n,k\n400,0,0.1\n");
    expect_input_error([&] { load_ior_csv(csv_n); }, {csv_n, "row 1", "n = 0"});
    const std::string csv_nocol = write_temp("nocol.csv", "wavelength_nm,value\n400,1.5\n");
    expect_input_error([&] { load_ior_csv(csv_nocol); }, {csv_nocol, "no column 'n'"});
    expect_input_error([] { load_ior_file("material.txt"); }, {"material.txt", "unknown optical-constants file type"});
}

}  // namespace
}  // namespace vitrail::optics
