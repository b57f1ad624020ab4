// vitrail color: the CIE XYZ, chromaticity and sRGB of a measured spectrum (docs/color.md).
//   vitrail color --spectrum FILE.csv [--kind reflectance|emission] [--illuminant D65|A|D50|E|FILE]
//                 [--observer 2|10] [--json]
// JSON on stdout: {"XYZ": [X,Y,Z], "xy": [x,y], "sRGB_linear": [r,g,b], "sRGB8": [R,G,B]}.
#include <cctype>
#include <cstdio>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "vitrail/color/illuminants.h"
#include "vitrail/color/spectrum_color.h"
#include "vitrail/core/error.h"

namespace vitrail::app {

namespace {
struct ColorOptions {
    std::string spectrum;
    std::string kind = "reflectance";
    std::string illuminant = "D65";
    std::string observer = "2";
    bool json = false;
};

void run_color(const ColorOptions& o) {
    using namespace vitrail::color;
    SpectrumKind kind;
    if (o.kind == "reflectance")
        kind = SpectrumKind::Reflectance;
    else if (o.kind == "emission")
        kind = SpectrumKind::Emission;
    else
        input_error("--kind '{}': expected reflectance or emission", o.kind);
    const spectral::Observer* obs = nullptr;
    if (o.observer == "2")
        obs = &spectral::Observer::get(spectral::Observer::Kind::Cie1931_2deg);
    else if (o.observer == "10")
        obs = &spectral::Observer::get(spectral::Observer::Kind::Cie1964_10deg);
    else
        input_error("--observer '{}': expected 2 (CIE 1931) or 10 (CIE 1964)", o.observer);

    const spectral::CsvTable t = spectral::read_csv_table(o.spectrum);
    if (t.header.size() != 2)
        input_error("{}: expected 2 columns (wavelength_nm,value), found {}", o.spectrum, t.header.size());
    const spectral::PiecewiseLinearSpectrum s = t.column(1);
    std::string illum_name = o.illuminant;
    for (char& c : illum_name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const bool is_d65 = illum_name == "D65";
    const spectral::PiecewiseLinearSpectrum illum = illuminant_by_name(o.illuminant);
    const SpectrumColor c = spectrum_color(s, kind, illum, is_d65, *obs, o.spectrum);

    if (o.json) {
        nlohmann::ordered_json j;  // keys in the documented order
        j["XYZ"] = {c.xyz[0], c.xyz[1], c.xyz[2]};
        j["xy"] = {c.xy.x, c.xy.y};
        j["sRGB_linear"] = {c.srgb_linear[0], c.srgb_linear[1], c.srgb_linear[2]};
        j["sRGB8"] = {c.srgb8[0], c.srgb8[1], c.srgb8[2]};
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    const char* obs_name = o.observer == "2" ? "CIE 1931 2 deg" : "CIE 1964 10 deg";
    std::string what =
        kind == SpectrumKind::Reflectance
            ? fmt::format("reflectance under {}, {}, Y = 100 for the perfect reflector", o.illuminant, obs_name)
            : fmt::format("emission (radiance, W m^-2 sr^-1 nm^-1), {}, Y in cd/m^2", obs_name);
    std::printf("%s", fmt::format("spectrum     {}\n"
                                  "             {}\n"
                                  "XYZ          {:.6g}  {:.6g}  {:.6g}\n"
                                  "xy           {:.5f}  {:.5f}\n"
                                  "sRGB linear  {:.6f}  {:.6f}  {:.6f}{}\n"
                                  "sRGB8        {}  {}  {}\n",
                                  o.spectrum, what, c.xyz[0], c.xyz[1], c.xyz[2], c.xy.x, c.xy.y, c.srgb_linear[0],
                                  c.srgb_linear[1], c.srgb_linear[2],
                                  kind == SpectrumKind::Emission ? "  (at unit luminance)"
                                  : is_d65                       ? ""
                                                                 : "  (Bradford-adapted to D65)",
                                  c.srgb8[0], c.srgb8[1], c.srgb8[2])
                          .c_str());
}
}  // namespace

void add_color_command(CLI::App& app) {
    auto opts = std::make_shared<ColorOptions>();
    auto* cmd = app.add_subcommand("color", "CIE XYZ, xy and sRGB of a measured spectrum (CSV)");
    cmd->add_option("--spectrum", opts->spectrum, "CSV file: a header row, then wavelength_nm,value rows")->required();
    cmd->add_option("--kind", opts->kind, "reflectance (default) or emission (radiance, W m^-2 sr^-1 nm^-1)");
    cmd->add_option("--illuminant", opts->illuminant,
                    "for a reflectance: D65 (default), A, D50, E, D<nn>, <T>K or a CSV file");
    cmd->add_option("--observer", opts->observer, "2 (CIE 1931, default) or 10 (CIE 1964)");
    cmd->add_flag("--json", opts->json, "print one JSON object on stdout");
    cmd->callback([opts] { run_color(*opts); });
}

}  // namespace vitrail::app
