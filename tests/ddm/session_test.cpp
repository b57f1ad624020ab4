// The temporary folders of an out-of-core decomposed render (ddm/session.h: the sub-models of
// a scene partitioned in memory, written to TMPDIR; the queues' spill files) are removed on
// every exit path: a normal end, an exception thrown while the session is being made, and a
// stop asked for by a signal (core/interrupt.h), which ends the render with core::Interrupted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "vitrail/core/interrupt.h"
#include "vitrail/ddm/ddm_renderer.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/scene/scene_loader.h"
#include "support/paths.h"

namespace vitrail {
namespace {

namespace fs = std::filesystem;

// TMPDIR pointed at a fresh folder for the life of the object.
class FreshTmpdir {
public:
    explicit FreshTmpdir(const std::string& name)
        : m_dir(test::temp_dir() + "/session_" + std::to_string(::getpid()) + "_" + name) {
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
        if (const char* old = std::getenv("TMPDIR")) m_old = old, m_had = true;
        ::setenv("TMPDIR", m_dir.c_str(), 1);
    }
    ~FreshTmpdir() {
        if (m_had)
            ::setenv("TMPDIR", m_old.c_str(), 1);
        else
            ::unsetenv("TMPDIR");
    }
    int entries() const {
        int n = 0;
        for ([[maybe_unused]] const auto& e : fs::directory_iterator(m_dir)) ++n;
        return n;
    }
    const fs::path& path() const { return m_dir; }

private:
    fs::path m_dir;
    std::string m_old;
    bool m_had = false;
};

// The nave of 2 bays, 24 x 16 pixels, 2 paths per pixel (the scene's settings).
scene::Scene small_nave() {
    scene::Scene s = scene::load_builtin_nave(2);
    s.camera.width = 24;
    s.camera.height = 16;
    EXPECT_STREQ(s.camera.prepare(), "");
    return s;
}

render::RenderOptions two_threads() {
    render::RenderOptions r;
    r.threads = 2;
    return r;
}

// Out of core over K = 8 sub-models partitioned in memory: they are written to TMPDIR first.
ddm::DdmOptions budget_options(const ddm::Partition& p) {
    ddm::DdmOptions o;
    o.memory_budget_bytes = p.directory.largest_resident_bytes() * 2;
    o.queue_memory_records = 64;  // nearly every hand-over to an absent sub-domain is spilled
    return o;
}

TEST(DdmSession, OutOfCoreRenderLeavesNothingInTmpdir) {
    FreshTmpdir t("normal");
    const scene::Scene s = small_nave();
    ddm::Partition p = ddm::partition_scene(s, 8);
    ddm::SubModelSource src{&p.directory, &p.sub_models, {}};
    render::RenderStats stats;
    ddm::DdmCounters c;
    ASSERT_NE(ddm::render_domains(s, src, two_threads(), budget_options(p), stats, &c), nullptr);
    EXPECT_GT(c.spilled_records, 0u);
    EXPECT_GT(c.loads, 8u);
    EXPECT_EQ(t.entries(), 0);
}

TEST(DdmSession, ConstructorThrowingAfterWritingSubModelsRemovesThem) {
    FreshTmpdir t("throws");
    const scene::Scene s = small_nave();
    ddm::Partition p = ddm::partition_scene(s, 8);
    ddm::SubModelSource src{&p.directory, &p.sub_models, {}};
    ddm::DdmOptions o = budget_options(p);
    // The spill folder cannot be made (under a regular file): the session throws after the
    // sub-models were written to TMPDIR.
    const fs::path file = t.path().parent_path() / ("session_" + std::to_string(::getpid()) + "_plain_file");
    std::ofstream(file) << "x";
    o.spill_dir = file / "spill";
    render::RenderStats stats;
    EXPECT_ANY_THROW(ddm::render_domains(s, src, two_threads(), o, stats));
    EXPECT_EQ(t.entries(), 0);
    fs::remove(file);
}

TEST(DdmSession, StopAskedForEndsTheRenderAfterARoundAndRemovesTheFolders) {
    FreshTmpdir t("stop");
    scene::Scene s = small_nave();
    s.settings.spp = 16;  // four camera rounds
    for (bool budget : {true, false}) {
        ddm::Partition p = ddm::partition_scene(s, 8);
        ddm::SubModelSource src{&p.directory, &p.sub_models, {}};
        const ddm::DdmOptions o = budget ? budget_options(p) : ddm::DdmOptions{};
        render::RenderStats stats;
        // Rounds of 4 (out of core the first round would be the whole of this small render).
        render::RenderOptions ro = two_threads();
        ro.round_samples = 4;
        core::request_interrupt(SIGTERM);
        const auto film = ddm::render_domains(s, src, ro, o, stats);
        core::clear_interrupt();
        ASSERT_NE(film, nullptr);
        EXPECT_TRUE(stats.interrupted) << "budget " << budget;
        EXPECT_EQ(stats.signal, SIGTERM);
        EXPECT_LT(stats.samples_done, stats.samples_planned) << "budget " << budget;
        EXPECT_EQ(t.entries(), 0) << "budget " << budget;
    }
}

}  // namespace
}  // namespace vitrail
