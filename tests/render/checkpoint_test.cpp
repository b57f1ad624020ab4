// The checkpoint format (render/checkpoint.h, docs/architecture.md "Checkpoints"): what is
// written is read back exactly, and every damaged file is an InputError naming it.
#include "vitrail/render/checkpoint.h"

#include <gtest/gtest.h>

#include <cstring>

#include "vitrail/core/error.h"

namespace vitrail::render {
namespace {

CheckpointState sample_state() {
    CheckpointState s;
    s.integrator = "sppm";
    s.width = 3;
    s.height = 2;
    s.spectral_bins = 1;
    s.spp = 16;
    s.samples_done = 5;
    for (int i = 0; i < 6 * 4; ++i) s.film.push_back((int64_t(i) - 7) * 0x123456789ll);
    for (int i = 0; i < 6; ++i) {
        s.s1.push_back(0.1 * i + 1e-300);
        s.s2.push_back(-0.0 + 3.0 / (i + 1));
    }
    s.initial_radius_m = 0.0123;
    s.photons_shot = 5000;
    s.photons_stored = 4321;
    s.photon_rays = 98765;
    s.elapsed_s = 12.5;
    return s;
}

TEST(Checkpoint, RoundTripsExactly) {
    const nlohmann::json job = {{"args", {"--spp", "16"}}, {"output", "x.exr"}};
    const CheckpointState s = sample_state();
    const Checkpoint c = decode_checkpoint(encode_checkpoint(job, s), "t.ckpt");
    EXPECT_EQ(c.job, job);
    EXPECT_EQ(c.state.integrator, s.integrator);
    EXPECT_EQ(c.state.width, s.width);
    EXPECT_EQ(c.state.height, s.height);
    EXPECT_EQ(c.state.spectral_bins, s.spectral_bins);
    EXPECT_EQ(c.state.spp, s.spp);
    EXPECT_EQ(c.state.samples_done, s.samples_done);
    EXPECT_EQ(c.state.film, s.film);
    ASSERT_EQ(c.state.s1.size(), s.s1.size());
    // Bit for bit (the noise estimate of a resumed sppm render depends on them).
    EXPECT_EQ(std::memcmp(c.state.s1.data(), s.s1.data(), s.s1.size() * 8), 0);
    EXPECT_EQ(std::memcmp(c.state.s2.data(), s.s2.data(), s.s2.size() * 8), 0);
    EXPECT_EQ(c.state.initial_radius_m, s.initial_radius_m);
    EXPECT_EQ(c.state.photons_shot, s.photons_shot);
    EXPECT_EQ(c.state.photons_stored, s.photons_stored);
    EXPECT_EQ(c.state.photon_rays, s.photon_rays);
    EXPECT_EQ(c.state.elapsed_s, s.elapsed_s);
}

TEST(Checkpoint, EveryTruncationAndEveryFlippedByteIsRefused) {
    const std::string good = encode_checkpoint({{"args", nlohmann::json::array()}}, sample_state());
    for (size_t n = 0; n < good.size(); ++n) {
        try {
            decode_checkpoint(good.substr(0, n), "t.ckpt");
            ADD_FAILURE() << "a checkpoint cut at " << n << " bytes was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("t.ckpt"), std::string::npos) << e.what();
        }
    }
    for (size_t i = 0; i < good.size(); ++i) {
        std::string b = good;
        b[i] = static_cast<char>(b[i] ^ 0x10);
        EXPECT_THROW(decode_checkpoint(b, "t.ckpt"), InputError) << "byte " << i;
    }
}

// An adaptive path render's state: the film with its odd halves (3 + bins + 1 values per pixel)
// and each noise tile's samples come back as they were.
TEST(Checkpoint, AdaptiveStateRoundTrips) {
    CheckpointState s = sample_state();
    s.integrator = "path";
    s.s1.clear();
    s.s2.clear();
    s.film.clear();
    for (int i = 0; i < 6 * 5; ++i) s.film.push_back(int64_t(i) * 977 - 3);
    s.tile_samples = {8, 24};
    s.elapsed_s = 12.5;
    const Checkpoint c = decode_checkpoint(encode_checkpoint({}, s), "t.ckpt");
    EXPECT_EQ(c.state.film, s.film);
    EXPECT_EQ(c.state.tile_samples, s.tile_samples);
    EXPECT_EQ(c.state.elapsed_s, 12.5);
    // A film of a size that is neither (3 + bins) nor (3 + bins + 1) values per pixel: refused.
    s.film.resize(6 * 6);
    EXPECT_THROW(decode_checkpoint(encode_checkpoint({}, s), "t.ckpt"), InputError);
}

TEST(Checkpoint, AnotherVersionIsNamed) {
    std::string b = encode_checkpoint({}, sample_state());
    b[8] = static_cast<char>(kCheckpointVersion + 1);
    try {
        decode_checkpoint(b, "t.ckpt");
        FAIL();
    } catch (const InputError& e) {
        const std::string v = "version " + std::to_string(kCheckpointVersion + 1);
        EXPECT_NE(std::string(e.what()).find(v), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace vitrail::render
