// The materials of issue 14 end to end through `vitrail render`: each example scene renders
// (exit 0, a PNG), and a bad parameter of each type is one line on stderr naming the file and
// the JSON pointer, exit code 2, and no image left behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/paths.h"

namespace fs = std::filesystem;
using namespace vitrail;

namespace {

fs::path examples_dir() { return fs::path(test::test_data("")) / ".." / ".." / "examples"; }

// The example scene `name` with its mesh path made absolute (so that it loads from anywhere;
// the callers replace the materials that name files relative to examples/).
nlohmann::json example(const std::string& name) {
    std::ifstream in(examples_dir() / (name + ".json"));
    nlohmann::json j = nlohmann::json::parse(in);
    j["meshes"][0]["file"] = (examples_dir() / "meshes" / "stage.obj").string();
    return j;
}

std::string folder() { return test::test_case_dir("materials_cli"); }

}  // namespace

TEST(MaterialsCli, EachNewMaterialRenders) {
    const std::string dir = folder();
    for (const char* name : {"pigment_layer", "layered", "varnished_diffuse", "anisotropic_conductor"}) {
        const std::string out = dir + "/" + name + ".png";
        const auto r = test::run_vitrail("render " + (examples_dir() / (std::string(name) + ".json")).string() +
                                         " -q --width 16 --height 12 --spp 2 -o " + out);
        EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
        EXPECT_TRUE(fs::is_regular_file(out)) << name;
    }
}

TEST(MaterialsCli, BadParametersAreOneLineAndExitTwo) {
    const std::string dir = folder();
    struct Case {
        const char* scene;
        const char* material;
        nlohmann::json entry;
        const char* pointer;
    };
    const std::vector<Case> cases = {
        {"pigment_layer",
         "panel",
         {{"type", "pigment_layer"}, {"layers", {{{"K", 1}, {"S", -2}}}}},
         "/materials/panel/layers/0/S"},
        {"layered",
         "block",
         {{"type", "layered"}, {"layers", {{{"ior", 1.4}, {"thickness_m", 1e-7}}}}, {"base", {{"type", "metal"}}}},
         "/materials/block/base/type"},
        {"varnished_diffuse", "block", {{"type", "varnished_diffuse"}, {"ior", 0.5}}, "/materials/block/ior"},
        {"anisotropic_conductor",
         "panel",
         {{"type", "anisotropic_conductor"}, {"material", "gold"}, {"alpha_y", -1}},
         "/materials/panel/alpha_y"},
        {"anisotropic_conductor",
         "block",
         {{"type", "alloy"},
          {"metals", {{{"material", "gold"}, {"fraction", 0.5}}, {{"material", "gold"}, {"fraction", 0.4}}}}},
         "/materials/block/metals"},
    };
    for (const Case& c : cases) {
        nlohmann::json j = example(c.scene);
        for (const char* m : {"floor", "panel", "block"}) j["materials"][m] = {{"type", "diffuse"}};
        j["materials"][c.material] = c.entry;
        const std::string scene = dir + "/bad.json", out = dir + "/bad.png";
        std::ofstream(scene) << j.dump(2);
        const auto r = test::run_vitrail("render " + scene + " -q --width 8 --height 6 --spp 1 -o " + out);
        EXPECT_EQ(r.exit_code, 2) << c.pointer << ": " << r.err;
        EXPECT_NE(r.err.find(c.pointer), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.pointer;
    }
}
