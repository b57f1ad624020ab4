// End to end: `vitrail render --save-photons / --load-photons` (the photon integrator's maps in a
// file, render/photon/photon_file.h) and `-o X.mhdri` (Virtuelium's spectral image, io/mhdri.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/io/mhdri.h"
#include "vitrail/io/spectral_exr.h"

using vitrail::test::run_vitrail;
using vitrail::test::slurp;
namespace fs = std::filesystem;

namespace {

// The render of these tests with `changed` options in place of its own (CLI11 takes an option once).
std::string photon_render(const std::string& changed = {}) {
    std::string cmd = "render -q --width 16 --height 12 ";
    for (const char* o :
         {"--bays 2", "--spp 2", "--integrator photon", "--photons 6000", "--final-gather 3", "--seed 5"}) {
        const std::string opt = std::string(o).substr(0, std::string(o).find(' ') + 1);
        if (changed.find(opt) == std::string::npos) cmd += std::string(o) + " ";
    }
    return cmd + changed + " ";
}
const std::string kRender = photon_render();

std::string dir_for(const std::string& name) { return vitrail::test::fresh_scratch_dir("photon_file_cli", name); }

void expect_refused(const std::string& args, const std::string& needle, const std::string& file = {}) {
    const auto r = run_vitrail(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\n" << r.err;
    if (!file.empty()) {
        EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    }
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST(PhotonFileCli, LoadedPhotonsGiveTheSavedRendersImageBitForBit) {
    const std::string d = dir_for("photon_file");
    const std::string saved = d + "/saved.mhdri", photons = d + "/maps.vtph", stats = d + "/saved.json";
    auto r =
        run_vitrail(kRender + "--bins 8 --threads 2 -o " + saved + " --save-photons " + photons + " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(photons));
    const nlohmann::json js = nlohmann::json::parse(slurp(stats));
    ASSERT_GT(js.at("photons_stored_global").get<uint64_t>(), 0u);
    // Nothing else is left in the folder (written through a temporary and a rename).
    EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 3);

    for (const char* threads : {"1", "2"}) {
        const std::string loaded = d + "/loaded" + threads + ".mhdri", ls = d + "/loaded.json";
        r = run_vitrail(kRender + "--bins 8 --threads " + threads + " -o " + loaded + " --load-photons " + photons +
                        " --stats " + ls);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(slurp(loaded), slurp(saved)) << "--threads " << threads;
        const nlohmann::json jl = nlohmann::json::parse(slurp(ls));
        EXPECT_TRUE(jl.at("photons_loaded").get<bool>());
        EXPECT_EQ(jl.at("photons_stored_global"), js.at("photons_stored_global"));
        EXPECT_EQ(jl.at("photons_stored_caustic"), js.at("photons_stored_caustic"));
        EXPECT_EQ(jl.at("photons_rejected"), js.at("photons_rejected"));
    }
    // The file itself does not depend on the thread count (photons sorted by key).
    const std::string photons1 = d + "/maps1.vtph";
    r = run_vitrail(kRender + "--bins 8 --threads 1 -o " + d + "/again.mhdri --save-photons " + photons1);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(slurp(photons1), slurp(photons));
    // The gathering settings are not the photon pass's: the maps are reused with other ones.
    r = run_vitrail(photon_render("--final-gather 6 --spp 1") + "-o " + d + "/other.png --load-photons " + photons);
    EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(PhotonFileCli, FilesOfAnotherSceneOrSettingsAreRefused) {
    const std::string d = dir_for("photon_file_refused");
    const std::string photons = d + "/maps.vtph", out = d + "/out.png";
    ASSERT_EQ(run_vitrail(kRender + "-o " + out + " --save-photons " + photons).exit_code, 0);
    const std::string load = "-o " + out + " --load-photons " + photons;
    expect_refused(photon_render("--seed 6") + load, "seed 5 there, 6 here", photons);
    expect_refused(photon_render("--photons 7000") + load, "photons 6000 there, 7000 here", photons);
    expect_refused(photon_render("--bays 3") + load, "another scene or settings", photons);
    expect_refused(photon_render("--wavelengths 380,780") + load, "wavelengths_nm", photons);
    expect_refused(photon_render("--max-depth 3") + load, "max_depth", photons);
    expect_refused(photon_render("--final-gather 0") + load, "another scene or settings", photons);
    // Options that make no sense with them.
    expect_refused(photon_render("--integrator sppm --passes 1") + load, "only with the photon integrator");
    expect_refused(photon_render("--domains 2") + load, "not with a domain decomposition");
    expect_refused(photon_render("--memory-budget 64") + load, "not with a domain decomposition");
    expect_refused(kRender + "-o " + out + " --save-photons " + out, "is the output image");
    expect_refused(kRender + "-o " + out + " --save-photons " + photons + " --load-photons " + photons,
                   "give one of them");
    expect_refused(kRender + "-o " + out + " --load-photons " + d + "/none.vtph", "none.vtph");
    expect_refused(kRender + "-o " + out + " --save-photons " + d + "/nofolder/maps.vtph", "does not exist");
    EXPECT_FALSE(fs::exists(d + "/nofolder"));
    // Damaged files: one line naming the file.
    const std::string bytes = slurp(photons);
    const std::string damaged = d + "/damaged.vtph";
    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x10;
    std::ofstream(damaged, std::ios::binary) << flipped;
    expect_refused(kRender + "-o " + out + " --load-photons " + damaged, "corrupt", damaged);
    std::ofstream(damaged, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 100);
    expect_refused(kRender + "-o " + out + " --load-photons " + damaged, "truncated", damaged);
    std::ofstream(damaged, std::ios::binary | std::ios::trunc) << "MHDRI\n1\t1\t1\n";
    expect_refused(kRender + "-o " + out + " --load-photons " + damaged, "not a vitrail photon file", damaged);
}

TEST(MhdriCli, RenderWritesTheFilmsSpectralRadiance) {
    const std::string d = dir_for("mhdri_cli");
    const std::string base = "render -q --bays 2 --width 10 --height 6 --spp 2 --integrator direct --bins 5 -o ";
    ASSERT_EQ(run_vitrail(base + d + "/img.mhdri").exit_code, 0);
    ASSERT_EQ(run_vitrail(base + d + "/img.exr --spectral").exit_code, 0);
    const std::string bytes = slurp(d + "/img.mhdri");
    ASSERT_EQ(bytes.rfind("MHDRI\n10\t6\t5\n", 0), 0u) << bytes.substr(0, 40);
    const vitrail::io::SpectralImage m = vitrail::io::read_spectral_mhdri(d + "/img.mhdri");
    const vitrail::io::SpectralExr e = vitrail::io::read_spectral_exr(d + "/img.exr");
    // The same bins and the same radiance values as the spectral EXR of the same render.
    EXPECT_EQ(m.wavelengths_nm, e.image.wavelengths_nm);
    EXPECT_EQ(m.data, e.image.data);
    EXPECT_GT(*std::max_element(m.data.begin(), m.data.end()), 0.0f);
    // Channel names are the bin centres in nm: 5 bins over 360-830 nm.
    EXPECT_NE(bytes.find("\n407nm\n"), std::string::npos);
    EXPECT_NE(bytes.find("\n783nm\n"), std::string::npos);
    expect_refused(base + d + "/img.png --spectral", "--spectral");
    expect_refused(base + d + "/img.tif", ".mhdri");
}
