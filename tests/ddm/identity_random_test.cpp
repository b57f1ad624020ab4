// Randomized bit-identity of the decomposed renderer against the one-domain renderer: many
// seeds, image sizes and sub-domain counts K in [2, 16], on the built-in nave and the glass
// example scenes. The cases are drawn from a fixed generator so a failure names a case that
// can be run again (scene, size, spp, seed, K in the message).
//
// The nave's list starts with the render of issue 15 (160 x 120, 8 spp, seed 2, K = 8): one
// shadow ray grazed a wall's edge by 1e-7 and Embree's own triangle test answered it
// differently in the whole scene's BVH and in sub-model 0's (docs/ddm.md, determinism).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ddm/ddm_helpers.h"
#include "support/paths.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;

struct Case {
    int width, height, spp, K;
    uint64_t seed;
};

std::string describe(const std::string& name, const Case& c) {
    return name + " " + std::to_string(c.width) + "x" + std::to_string(c.height) + " spp " + std::to_string(c.spp) +
           " seed " + std::to_string(c.seed) + " K " + std::to_string(c.K);
}

// `count` cases with sizes in [w_lo, w_hi] (height 3/4 of the width, at least 4), spp in
// [1, spp_hi], seeds below 1000 and K in [2, 16].
std::vector<Case> random_cases(uint32_t generator_seed, int count, int w_lo, int w_hi, int spp_hi) {
    std::mt19937 g(generator_seed);
    std::vector<Case> cases;
    for (int i = 0; i < count; ++i) {
        Case c;
        c.width = std::uniform_int_distribution<int>(w_lo, w_hi)(g);
        c.height = std::max(4, c.width * 3 / 4 + std::uniform_int_distribution<int>(-3, 3)(g));
        c.spp = std::uniform_int_distribution<int>(1, spp_hi)(g);
        c.seed = std::uniform_int_distribution<uint64_t>(0, 999)(g);
        c.K = std::uniform_int_distribution<int>(2, 16)(g);
        cases.push_back(c);
    }
    return cases;
}

// Renders `s` for each case with one domain and with K sub-domains and compares the films.
void expect_identical(scene::Scene& s, const std::string& name, const std::vector<Case>& cases) {
    for (const Case& c : cases) {
        s.camera.width = c.width;
        s.camera.height = c.height;
        ASSERT_STREQ(s.camera.prepare(), "") << describe(name, c);
        s.settings.spp = c.spp;
        s.settings.seed = c.seed;
        const uint64_t ref = test::reference_checksum(s, 2);
        const test::DdmRun r = test::ddm_render(s, c.K, test::ddm_options(), 2);
        EXPECT_EQ(r.checksum, ref) << describe(name, c);
        EXPECT_EQ(r.counters.created, r.counters.retired) << describe(name, c);
    }
}

TEST(DdmIdentityRandom, BuiltInNaveManySeedsSizesAndK) {
    scene::Scene s = scene::load_builtin_nave(6);
    s.settings.integrator = scene::IntegratorKind::Path;
    std::vector<Case> cases = {{160, 120, 8, 8, 2}};  // issue 15's render
    for (const Case& c : random_cases(15, 32, 8, 48, 3)) cases.push_back(c);
    expect_identical(s, "nave", cases);
}

TEST(DdmIdentityRandom, GlassExamplesManySeedsSizesAndK) {
    const fs::path dir = fs::path(test::test_data("")) / ".." / ".." / "examples";
    const char* files[] = {"dielectric.json", "thin_glass.json", "stained_glass.json", "dielectric_rough.json"};
    uint32_t generator = 100;
    for (const char* f : files) {
        const fs::path p = dir / f;
        ASSERT_TRUE(fs::exists(p)) << p;
        scene::Scene s = scene::load_scene_file(p.string());
        s.settings.integrator = scene::IntegratorKind::Path;
        expect_identical(s, f, random_cases(generator++, 6, 8, 32, 2));
    }
}

}  // namespace
}  // namespace vitrail
