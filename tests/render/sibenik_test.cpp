// The Sibenik cathedral from ../shared/scenes (optional: skipped with a message when absent).
#include <gtest/gtest.h>

#include <filesystem>

#include "support/paths.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

using namespace vitrail;

TEST(Sibenik, LoadsAndRendersFromInside) {
    const std::string dir = test::shared_dir();
    const std::string obj = dir + "/scenes/sibenik/sibenik.obj";
    if (dir.empty() || !std::filesystem::exists(obj)) GTEST_SKIP() << "../shared/scenes/sibenik not found";
    scene::BareModelOptions bo;
    bo.up_axis = 'y';
    scene::Scene s = scene::load_bare_model(obj, bo);
    // 75,284 triangles after splitting quads (../shared/scenes/README.md), less the degenerate ones.
    EXPECT_GT(s.stats.triangles + s.stats.degenerate_skipped, 75000u);
    EXPECT_EQ(s.stats.triangles + s.stats.degenerate_skipped, 75284u);
    // Y-up turned to Z-up: the floor (y = -15.3) is now z = -15.3, the nave along X.
    EXPECT_NEAR(s.bounds.lo.z, -15.31f, 0.01f);
    EXPECT_NEAR(s.bounds.hi.x, 20.14f, 0.01f);
    size_t glass = 0;
    for (const auto& m : s.materials) glass += m.name.rfind("staklo", 0) == 0 && m.passes_shadow_rays();
    EXPECT_EQ(glass, 5u) << "the staklo* panes become thin glass by default";
    EXPECT_FALSE(s.portals.empty());
    // cam1 of the README, in Z-up: down the nave toward the apse.
    s.camera.eye = {-17.5f, 0.0f, -13.6f};
    s.camera.look_at = {15.0f, 0.0f, -11.5f};
    s.camera.fov_deg = 60;
    s.camera.width = 32;
    s.camera.height = 20;
    s.camera.prepare();
    s.settings.spp = 4;
    render::RenderStats st;
    auto film = render::render_image(s, {}, st);
    const ImageF xyz = film->xyz(4);
    double y = 0;
    for (int i = 1; i < static_cast<int>(xyz.data.size()); i += 3) {
        ASSERT_TRUE(std::isfinite(xyz.data[i]));
        y += xyz.data[i];
    }
    EXPECT_GT(y, 0) << "daylight reaches the interior through the windows";
}
