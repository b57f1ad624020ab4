// color/develop.h: the development a user chooses by name, the same for the command line and
// a library user.
#include "vitrail/color/develop.h"

#include <gtest/gtest.h>

#include "vitrail/core/error.h"

namespace vitrail::color {
namespace {

TEST(Develop, BadChoicesNameTheirOption) {
    auto message = [](DevelopChoice c) {
        try {
            validate(c);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    DevelopChoice c;
    EXPECT_EQ(message(c), "");
    c.exposure = "bright";
    EXPECT_EQ(message(c).rfind("--exposure:", 0), 0u);
    c = {};
    c.tonemap = "filmic";
    EXPECT_EQ(message(c).rfind("--tonemap:", 0), 0u);
    c = {};
    c.colorspace = "adobe";
    EXPECT_EQ(message(c).rfind("--colorspace:", 0), 0u);
    c = {};
    c.adaptation = "xyz";
    EXPECT_EQ(message(c).rfind("--adaptation:", 0), 0u);
    c = {};
    c.white_balance = "D0";
    EXPECT_EQ(message(c).rfind("--white-balance:", 0), 0u);
}

TEST(Develop, ExposureFromTheChoiceElseTheScene) {
    DevelopChoice c;
    EXPECT_FALSE(develop_settings(c, nullptr, std::nullopt).exposure_ev100);  // auto
    EXPECT_DOUBLE_EQ(*develop_settings(c, nullptr, 11.5).exposure_ev100, 11.5);
    c.exposure = "9.25";
    EXPECT_DOUBLE_EQ(*develop_settings(c, nullptr, 11.5).exposure_ev100, 9.25);
    c.exposure = "auto";
    EXPECT_FALSE(develop_settings(c, nullptr, 11.5).exposure_ev100);
}

TEST(Develop, WhiteBalanceAutoAdaptsToTheDominantLight) {
    DevelopChoice c;
    c.white_balance = "auto";
    EXPECT_THROW(develop_settings(c, nullptr, std::nullopt), InputError);
    // A flat (equal-energy) illuminant: its white is E, x = y = 1/3.
    const spectral::PiecewiseLinearSpectrum flat({360.0f, 830.0f}, {1.0f, 1.0f});
    const auto wb = develop_settings(c, &flat, std::nullopt).white_balance_xyz;
    ASSERT_TRUE(wb);
    EXPECT_NEAR((*wb)[1], 1.0, 1e-12);
    EXPECT_NEAR((*wb)[0] / ((*wb)[0] + (*wb)[1] + (*wb)[2]), 1.0 / 3.0, 2e-3);
    c.white_balance = "none";
    EXPECT_FALSE(develop_settings(c, &flat, std::nullopt).white_balance_xyz);
}

TEST(Develop, FalsecolorRangeIsWholeDecadesAroundTheLitPixels) {
    ImageF lum(100, 1, 1);
    for (int i = 0; i < 100; ++i) lum.data[i] = i == 0 ? 0.0f : 3.0f + 0.5f * i;  // 3.5 .. 52.5, one unlit
    const auto [lo, hi] = falsecolor_auto_range(lum);
    EXPECT_DOUBLE_EQ(lo, 1.0);
    EXPECT_DOUBLE_EQ(hi, 100.0);
    const auto [lo0, hi0] = falsecolor_auto_range(ImageF(4, 4, 1));  // black: a default decade
    EXPECT_DOUBLE_EQ(lo0, 1.0);
    EXPECT_DOUBLE_EQ(hi0, 10.0);
}

}  // namespace
}  // namespace vitrail::color
