// End-to-end tests of 'vitrail color': the ColorChecker under D65 against an independent
// summation written here, the chromaticities of D65 and A as emitters, and bad input files.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "support/paths.h"
#include "vitrail/core/paths.h"

using namespace vitrail;
using nlohmann::json;

namespace {
// A plain CSV reader for this test: header, then numeric rows.
std::vector<std::vector<double>> read_rows(const std::string& path, std::vector<std::string>* header = nullptr) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    if (header) {
        std::stringstream hs(line);
        std::string cell;
        while (std::getline(hs, cell, ',')) header->push_back(cell);
    }
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::stringstream ss(line);
        std::string cell;
        std::vector<double> r;
        while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
        rows.push_back(r);
    }
    return rows;
}

double lerp_at(const std::vector<std::vector<double>>& rows, int col, double l) {
    for (size_t i = 0; i + 1 < rows.size(); ++i)
        if (l >= rows[i][0] && l <= rows[i + 1][0]) {
            const double t = (l - rows[i][0]) / (rows[i + 1][0] - rows[i][0]);
            return rows[i][col] + t * (rows[i + 1][col] - rows[i][col]);
        }
    return 0.0;
}

json run_json(const std::string& args) {
    const auto r = test::run_vitrail("color " + args + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
}
}  // namespace

TEST(ColorCli, ColorCheckerUnderD65MatchesStraightforwardSummation) {
    std::vector<std::string> names;
    const auto chart = read_rows(data_file("reflectances/colorchecker_n_ohta_5nm.csv").string(), &names);
    const auto d65 = read_rows(data_file("illuminants/cie_illuminant_D65_5nm.csv").string());
    const auto cmf = read_rows(data_file("cie/cie1931_2deg_xyz_cmf_1nm.csv").string());
    ASSERT_EQ(names.size(), 25u);
    // IEC 61966-2-1 XYZ -> sRGB (its printed 4 decimals).
    const double m[3][3] = {{3.2406, -1.5372, -0.4986}, {-0.9689, 1.8758, 0.0415}, {0.0557, -0.2040, 1.0570}};
    const double first = chart.front()[0], last = chart.back()[0];  // 380-780 nm
    for (int p = 1; p <= 24; ++p) {
        std::ostringstream csv;
        csv << "wavelength_nm,reflectance\n";
        for (const auto& r : chart) csv << r[0] << "," << r[p] << "\n";
        const std::string file = test::write_temp("patch_" + std::to_string(p) + ".csv", csv.str());

        double X = 0, Y = 0, Z = 0, k = 0;
        for (const auto& c : cmf) {
            const double l = c[0];
            if (l < first || l > last) continue;
            const double s = lerp_at(d65, 1, l), r = lerp_at(chart, p, l);
            X += r * s * c[1];
            Y += r * s * c[2];
            Z += r * s * c[3];
            k += s * c[2];
        }
        X *= 100 / k;
        Y *= 100 / k;
        Z *= 100 / k;
        int ref8[3];
        for (int i = 0; i < 3; ++i) {
            double v = (m[i][0] * X + m[i][1] * Y + m[i][2] * Z) / 100.0;
            v = std::min(1.0, std::max(0.0, v));
            v = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
            ref8[i] = static_cast<int>(std::lround(v * 255));
        }
        const json j = run_json("--spectrum '" + file + "'");
        const double ref[3] = {X, Y, Z};
        for (int i = 0; i < 3; ++i) {
            EXPECT_NEAR(j["XYZ"][i].get<double>(), ref[i], 1e-3 * std::max(ref[i], 1e-3)) << names[p];
            EXPECT_NEAR(j["sRGB8"][i].get<int>(), ref8[i], 1) << names[p];
        }
        EXPECT_NEAR(j["xy"][0].get<double>(), X / (X + Y + Z), 1e-5) << names[p];
    }
}

TEST(ColorCli, D65AndAAsEmittersHaveTheirChromaticities) {
    const json d65 =
        run_json("--spectrum '" + data_file("illuminants/cie_illuminant_D65_5nm.csv").string() + "' --kind emission");
    EXPECT_NEAR(d65["xy"][0].get<double>(), 0.3127, 1e-4);
    EXPECT_NEAR(d65["xy"][1].get<double>(), 0.3290, 1e-4);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(d65["sRGB8"][i].get<int>(), 255);
    const json a =
        run_json("--spectrum '" + data_file("illuminants/cie_illuminant_A_1nm.csv").string() + "' --kind emission");
    EXPECT_NEAR(a["xy"][0].get<double>(), 0.4476, 1e-4);
    EXPECT_NEAR(a["xy"][1].get<double>(), 0.4074, 1e-4);
}

TEST(ColorCli, EmissionIsAbsolute) {
    // 0.01 W m^-2 sr^-1 nm^-1 flat over 360-830 nm: Y = 683 * 0.01 * sum(ybar) cd/m^2.
    const std::string f = test::write_temp("flat_emission.csv", "wavelength_nm,radiance\n360,0.01\n830,0.01\n");
    const json j = run_json("--spectrum '" + f + "' --kind emission");
    EXPECT_NEAR(j["XYZ"][1].get<double>(), 683 * 0.01 * 106.856895, 0.5);
}

TEST(ColorCli, PerfectReflectorUnderAIsWhiteAfterBradford) {
    const std::string f = test::write_temp("white.csv", "wavelength_nm,value\n300,1\n900,1\n");
    const json j = run_json("--spectrum '" + f + "' --illuminant A");
    EXPECT_NEAR(j["XYZ"][1].get<double>(), 100.0, 1e-9);
    EXPECT_NEAR(j["xy"][0].get<double>(), 0.4476, 1e-4);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(j["sRGB_linear"][i].get<double>(), 1.0, 1e-9);
        EXPECT_EQ(j["sRGB8"][i].get<int>(), 255);
    }
    // The readable table, with the 10 degree observer (whose D65 white is not the 2 degree
    // one the sRGB matrix assumes, hence not exactly neutral).
    const auto r = test::run_vitrail("color --spectrum '" + f + "' --observer 10");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("CIE 1964 10 deg"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("XYZ          94.81"), std::string::npos) << r.out;  // X10 of D65: 94.811
    EXPECT_NE(r.out.find("sRGB8"), std::string::npos) << r.out;
}

TEST(ColorCli, BadFilesExitWithCode2AndOneLine) {
    struct Case {
        const char* name;
        const char* text;
        const char* expect;
    };
    const Case cases[] = {
        {"no_header.csv", "400,0.5\n500,0.5\n", "missing header"},
        {"unsorted.csv", "wavelength_nm,value\n500,0.5\n400,0.5\n", "not sorted"},
        {"duplicate.csv", "wavelength_nm,value\n400,0.5\n400,0.6\n", "duplicate wavelength"},
        {"negative.csv", "wavelength_nm,value\n400,0.5\n500,-0.1\n", "negative value"},
        {"no_overlap.csv", "wavelength_nm,value\n900,0.5\n1000,0.5\n", "no data between 360 and 830 nm"},
        {"not_number.csv", "wavelength_nm,value\n400,0.5\n500,abc\n", "not a number"},
        {"three_columns.csv", "wavelength_nm,a,b\n400,0.5,1\n500,0.5,1\n", "expected 2 columns"},
        {"float_overflow.csv", "wavelength_nm,value\n400,1e39\n500,0.5\n", "not a finite single-precision number"},
        {"far_wavelength.csv", "wavelength_nm,value\n400,0.5\n1e39,0.5\n", "1e39"},
    };
    for (const auto& c : cases) {
        const std::string f = test::write_temp(c.name, c.text);
        const auto r = test::run_vitrail("color --spectrum '" + f + "'");
        EXPECT_EQ(r.exit_code, 2) << c.name;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
        EXPECT_NE(r.err.find(c.name), std::string::npos) << c.name << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
    }
    const auto missing = test::run_vitrail("color --spectrum /nonexistent/x.csv");
    EXPECT_EQ(missing.exit_code, 2);
    const std::string ok = test::write_temp("ok.csv", "wavelength_nm,value\n400,0.5\n700,0.5\n");
    EXPECT_EQ(test::run_vitrail("color --spectrum '" + ok + "' --kind glow").exit_code, 2);
    EXPECT_EQ(test::run_vitrail("color --spectrum '" + ok + "' --observer 5").exit_code, 2);
    const auto bad_illum = test::run_vitrail("color --spectrum '" + ok + "' --illuminant F7");
    EXPECT_EQ(bad_illum.exit_code, 2);
    EXPECT_NE(bad_illum.err.find("<T>K"), std::string::npos) << bad_illum.err;
}
