#include "vitrail/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace vitrail;

TEST(KeyedRng, SameKeySameStreamDifferentKeyDifferentStream) {
    KeyedRng a{KeyedRng::make_stream(7, 123, 0)}, b{KeyedRng::make_stream(7, 123, 0)},
        c{KeyedRng::make_stream(7, 124, 0)};
    int same_c = 0;
    for (int i = 0; i < 64; ++i) {
        const float ua = a.next(), ub = b.next(), uc = c.next();
        EXPECT_EQ(ua, ub);
        same_c += ua == uc;
        EXPECT_GE(ua, 0.0f);
        EXPECT_LT(ua, 1.0f);
    }
    EXPECT_LT(same_c, 2);
}

TEST(KeyedRng, UniformMoments) {
    // Mean 1/2 and variance 1/12 of U[0,1) within 5 standard errors over 1e5 values.
    KeyedRng r{KeyedRng::make_stream(1, 2, 3)};
    const int n = 100000;
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
        const double u = r.next();
        s += u;
        s2 += u * u;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
    EXPECT_NEAR(var, 1.0 / 12, 0.002);
}

// The scrambled (0, 2)-sequence of the camera's pixel positions (core/rng.h sobol02): every
// prefix of 2^k points has exactly one point in each elementary interval of area 2^-k (all
// k + 1 shapes), for any scramble; and over random scrambles each point is uniform (mean and
// variance of U[0,1) for point 5 of 20000 scrambles).
TEST(Sobol02, EveryPowerOfTwoPrefixIsStratifiedAndScrambledPointsAreUniform) {
    for (const uint64_t scramble : {uint64_t(0), uint64_t(0x9e3779b97f4a7c15ull), mix64(42)}) {
        for (int k = 0; k <= 10; ++k) {
            const uint32_t n = 1u << k;
            for (int a = 0; a <= k; ++a) {
                const int b = k - a;
                std::vector<int> count(n, 0);
                for (uint32_t i = 0; i < n; ++i) {
                    const Point2 p = sobol02(i, scramble);
                    ASSERT_GE(p.x, 0.0f);
                    ASSERT_LT(p.x, 1.0f);
                    ASSERT_GE(p.y, 0.0f);
                    ASSERT_LT(p.y, 1.0f);
                    const auto cx = static_cast<uint32_t>(p.x * float(1u << a)),
                               cy = static_cast<uint32_t>(p.y * float(1u << b));
                    ++count[(cy << a) | cx];
                }
                for (uint32_t c = 0; c < n; ++c)
                    ASSERT_EQ(count[c], 1) << "k=" << k << " a=" << a << " cell " << c << " scramble " << scramble;
            }
        }
    }
    const int n = 20000;
    double sx = 0, sx2 = 0, sy = 0, sxy = 0;
    for (int s = 0; s < n; ++s) {
        const Point2 p = sobol02(5, mix64(uint64_t(s)));
        sx += p.x, sx2 += double(p.x) * p.x, sy += p.y, sxy += double(p.x) * p.y;
    }
    EXPECT_NEAR(sx / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
    EXPECT_NEAR(sy / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
    EXPECT_NEAR(sx2 / n - (sx / n) * (sx / n), 1.0 / 12, 0.003);
    EXPECT_NEAR(sxy / n - (sx / n) * (sy / n), 0.0, 0.003);  // the two coordinates uncorrelated
}
