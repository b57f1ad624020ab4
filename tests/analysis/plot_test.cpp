// The exposure plots (analysis/plot.h): the heat map's cells, its axes and its legend.
#include <gtest/gtest.h>

#include "vitrail/analysis/plot.h"
#include "vitrail/core/math.h"

using namespace vitrail;

TEST(Plot, HeatMapHasACellPerDayAndHourAndLabelledAxes) {
    std::vector<analysis::PlotPoint> series;
    for (int d = 0; d < 14; ++d)
        for (int h = 0; h < 24; ++h) series.push_back({d, double(h), h >= 6 && h < 20 ? 1000.0 * (1 + d) : 0.0});
    const ImageF img = analysis::day_hour_heat_map(series, 14, 24);
    // 730 / 14 = 52 pixels per day, 360 / 24 = 15 per hour; a 40-pixel left margin (hours), 6
    // above and 22 below (days), the legend on the right.
    const int left = 40, top = 6, cw = 52, rh = 15;
    ASSERT_GE(img.width, left + 14 * cw);
    ASSERT_EQ(img.height, top + 24 * rh + 22);
    auto rgb = [&](int x, int y) { return Vec3f{img.pixel(x, y)[0], img.pixel(x, y)[1], img.pixel(x, y)[2]}; };
    // Night cells (the bottom of the scale) differ from noon cells; a later day is brighter at
    // noon (the first day's 1000 lux is the scale's bottom decade, as dark as the night).
    const Vec3f night = rgb(left + 5, top + 2 * rh + 5), noon6 = rgb(left + 6 * cw + 5, top + 12 * rh + 5),
                noon13 = rgb(left + 13 * cw + 5, top + 12 * rh + 5);
    EXPECT_FALSE(night == noon6);
    EXPECT_FALSE(noon6 == noon13);
    // White label pixels in the hour margin and under the map, none in the map's first cell.
    auto white_in = [&](int x0, int y0, int w, int h) {
        int n = 0;
        for (int y = y0; y < y0 + h; ++y)
            for (int x = x0; x < x0 + w; ++x) n += img.pixel(x, y)[0] > 0.99f && img.pixel(x, y)[2] > 0.99f;
        return n;
    };
    EXPECT_GT(white_in(0, top + 12 * rh - 4, left, 9), 5) << "12h";
    EXPECT_GT(white_in(left, top + 24 * rh + 4, 14 * cw, 18), 10) << "day numbers";
    EXPECT_EQ(white_in(left + 2, top + 2, cw - 4, rh - 4), 0);
}
