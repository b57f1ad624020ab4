#pragma once
// The plots of `vitrail exposure` (docs/light-analysis.md), drawn by vitrail itself: a sensor's
// daily illuminance curves (lux against the hour of the day, one line per day, the later days
// redder) and a year's heat map (day x hour, illuminance on the false-colour scale of
// color/tonemap.h with a lux legend, hours on the left, days numbered from 1 below).
#include <vector>

#include "vitrail/core/image.h"

namespace vitrail::analysis {

struct PlotPoint {
    int day = 0;      // days since the first day of the series
    double hour = 0;  // local hour of the day, [0, 24)
    double lux = 0;
};

// RGB in [0,1], width x height pixels.
ImageF daily_curves(const std::vector<PlotPoint>& series, int width = 800, int height = 400);
// Columns: days; rows: hours (midnight at the top), `rows_per_day` per day.
ImageF day_hour_heat_map(const std::vector<PlotPoint>& series, int days, int rows_per_day);

}  // namespace vitrail::analysis
