// The out-of-core scheduler of the decomposed renderer (docs/ddm.md "Scheduling"): under budgets down to a
// single resident sub-model, with one or several threads, spilling or not, the image is
// bit-identical to the one-domain render, every record is retired, the resident bytes never
// exceed the budget, every sub-domain that traced rays was loaded, and the emulated disk holds
// each load for its bytes / bandwidth.
#include <gtest/gtest.h>

#include <numeric>

#include "ddm/ddm_helpers.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail {
namespace {

scene::Scene small_nave() {
    scene::Scene s = scene::load_builtin_nave(2);
    s.camera.width = 32;
    s.camera.height = 24;
    s.settings.spp = 2;
    s.settings.integrator = scene::IntegratorKind::Path;
    EXPECT_STREQ(s.camera.prepare(), "");
    return s;
}

uint64_t reference_checksum(const scene::Scene& s) { return test::reference_checksum(s, 2); }

struct Budgeted {
    uint64_t checksum = 0;
    ddm::DdmCounters c;
    ddm::Directory dir;
};

Budgeted render_budget(const scene::Scene& s, int K, int threads, int64_t budget, size_t queue_records = 0,
                       double disk_mib_s = 0) {
    const test::DdmRun r = test::ddm_render(s, K, test::ddm_options(budget, queue_records, disk_mib_s), threads);
    return {r.checksum, r.counters, r.dir};
}

// What must hold whatever the order of loads: conservation, the budget, and that every
// sub-domain that answered BVH queries was loaded at least once (and its bytes counted).
void expect_sound(const Budgeted& r, int64_t budget) {
    EXPECT_EQ(r.c.created, r.c.retired);
    EXPECT_EQ(r.c.stuck, 0u);
    EXPECT_LE(r.c.peak_resident_bytes, budget);
    EXPECT_LE(r.c.evictions, r.c.loads);
    uint64_t queried = 0, min_bytes = 0;
    for (int k = 0; k < r.dir.domains; ++k)
        if (r.c.queries_per_sd[k] > 0) ++queried, min_bytes += static_cast<uint64_t>(r.dir.sub_models[k].file_bytes);
    EXPECT_GE(r.c.loads, queried);
    EXPECT_GE(r.c.bytes_loaded, min_bytes);
}

TEST(DdmScheduler, BudgetsDownToOneSubModelStayIdenticalAndSound) {
    const scene::Scene s = small_nave();
    const uint64_t ref = reference_checksum(s);
    const ddm::Partition p = ddm::partition_scene(s, 16);
    const int64_t total = p.directory.total_resident_bytes(), largest = p.directory.largest_resident_bytes();
    ASSERT_GE(total / 8, largest);
    for (int64_t budget : {total / 2, total / 8, largest}) {
        for (int threads : {1, 3}) {
            SCOPED_TRACE(testing::Message() << "budget " << budget << " of " << total << ", threads " << threads);
            const Budgeted r = render_budget(s, 16, threads, budget);
            EXPECT_EQ(r.checksum, ref);
            expect_sound(r, budget);
            EXPECT_GT(r.c.evictions, 0u);
        }
    }
}

TEST(DdmScheduler, HeavySpillingStaysIdenticalAndSound) {
    // 64 records per absent queue in memory: nearly every hand-over goes through a spill file.
    const scene::Scene s = small_nave();
    const ddm::Partition p = ddm::partition_scene(s, 8);
    const int64_t budget = p.directory.total_resident_bytes() / 4;
    ASSERT_GE(budget, p.directory.largest_resident_bytes());
    const Budgeted r = render_budget(s, 8, 2, budget, 64);
    EXPECT_EQ(r.checksum, reference_checksum(s));
    expect_sound(r, budget);
    EXPECT_GT(r.c.spilled_records, 1000u);
}

TEST(DdmScheduler, EmulatedDiskHoldsEachLoadForItsBytes) {
    const scene::Scene s = small_nave();
    const ddm::Partition p = ddm::partition_scene(s, 8);
    const int64_t budget = p.directory.total_resident_bytes() / 2;
    const double mib_s = 400;
    const Budgeted r = render_budget(s, 8, 2, budget, 0, mib_s);
    EXPECT_EQ(r.checksum, reference_checksum(s));
    expect_sound(r, budget);
    ASSERT_GT(r.c.loads, 0u);
    EXPECT_GE(r.c.load_s, 0.999 * double(r.c.bytes_loaded) / (mib_s * 1048576.0));
}

}  // namespace
}  // namespace vitrail
