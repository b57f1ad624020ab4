// core/alias.h: Walker's alias table draws each index with its probability. The draws are
// counted over a fine uniform grid of u (each column gets the same number of points), so the
// frequencies are the table's exact probabilities up to 1 / (points per column).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "vitrail/core/alias.h"

namespace vitrail {
namespace {

std::vector<double> frequencies(const AliasTable& t, int points_per_column) {
    const size_t n = t.size(), total = n * static_cast<size_t>(points_per_column);
    std::vector<double> f(n, 0.0);
    for (size_t k = 0; k < total; ++k) f[t.sample(static_cast<float>((k + 0.5) / total))] += 1.0 / total;
    return f;
}

TEST(AliasTable, DrawsEachIndexWithItsWeightsShare) {
    const std::vector<double> w = {1.0, 0.0, 3.0, 0.5, 10.0, 2.5, 0.0, 7.0};
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    const AliasTable t(w);
    ASSERT_EQ(t.size(), w.size());
    const std::vector<double> f = frequencies(t, 1 << 14);
    for (size_t i = 0; i < w.size(); ++i) {
        EXPECT_NEAR(t.pmf(static_cast<uint32_t>(i)), w[i] / total, 1e-7) << i;
        EXPECT_NEAR(f[i], w[i] / total, 2.0 / (1 << 14) / w.size()) << i;
        if (w[i] == 0) EXPECT_EQ(f[i], 0.0) << "index " << i << " has no weight but was drawn";
    }
}

TEST(AliasTable, OneWeightAndEqualWeights) {
    const AliasTable one({4.0});
    EXPECT_EQ(one.sample(0.0f), 0u);
    EXPECT_EQ(one.sample(0.999999f), 0u);
    EXPECT_FLOAT_EQ(one.pmf(0), 1.0f);
    const AliasTable equal(std::vector<double>(5, 2.0));
    const std::vector<double> f = frequencies(equal, 1000);
    for (double x : f) EXPECT_NEAR(x, 0.2, 1e-9);
    // u just below 1 stays in range.
    EXPECT_LT(equal.sample(std::nextafter(1.0f, 0.0f)), 5u);
}

TEST(AliasTable, RefusesNoPositiveWeight) {
    EXPECT_THROW(AliasTable(std::vector<double>{}), std::logic_error);
    EXPECT_THROW(AliasTable(std::vector<double>{0.0, 0.0}), std::logic_error);
}

}  // namespace
}  // namespace vitrail
