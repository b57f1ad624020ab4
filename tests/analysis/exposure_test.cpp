// Daylight coefficients (analysis/exposure.h): a day's exposure from the weighted sums equals
// the sum of hourly sensor readings of the full sky; the summary's sums.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scenes.h"
#include "vitrail/analysis/exposure.h"
#include "vitrail/sun/time.h"

using namespace vitrail;
using test::quad_mesh;

namespace {
// A grey courtyard: floor, a tall south wall and a glazed canopy over part of the floor.
scene::Scene courtyard() {
    Json j;
    j["vitrail"] = 1;
    j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}}, {"width", 4}, {"height", 4}};
    j["materials"] = {{"grey", {{"type", "diffuse"}, {"reflectance", 0.4}}},
                      {"pane", {{"type", "thin_glass"}, {"transmittance", 0.85}, {"reflectance", 0.05}}}};
    j["meshes"] = Json::array({{{"file", "floor"}, {"material", "grey"}},
                               {{"file", "wall"}, {"material", "grey"}},
                               {{"file", "canopy"}, {"material", "pane"}}});
    j["sun"] = {{"latitude", 48.85}, {"longitude", 2.35}, {"time", "2025-06-21T12:00:00+02:00"}};
    j["sensors"] = Json::array({{{"name", "open"}, {"position", {0, 3, 0}}, {"normal", {0, 0, 1}}},
                                {{"name", "wall"}, {"position", {0, 0.01f, 2}}, {"normal", {0, 1, 0}}},
                                {{"name", "glazed"}, {"position", {4, 1, 0}}, {"normal", {0, 0, 1}}}});
    scene::MeshMap m;
    m["floor"] = quad_mesh({-30, -30, 0}, {60, 0, 0}, {0, 60, 0}, "grey");
    // The wall's face toward north (+y) at y = 0, 6 m high.
    m["wall"] = quad_mesh({-10, 0, 0}, {0, 0, 6}, {20, 0, 0}, "grey");
    m["canopy"] = quad_mesh({2, 0, 3}, {5, 0, 0}, {0, 4, 0}, "pane");
    return test::scene_from(j, m);
}
}  // namespace

TEST(Exposure, ADayOfWeightedSumsEqualsTheHourlyReadings) {
    scene::Scene s = courtyard();
    analysis::ExposureSettings es;
    es.samples = 8192;
    es.patch_subdivision = 2;
    es.sun_paths = 4096;
    const analysis::DaylightCoefficients dc(s, s.sensors, es);
    std::vector<std::vector<analysis::Reading>> fast(s.sensors.size()), full(s.sensors.size());
    const auto settings = analysis::sensor_settings(s, 8192, 0);
    for (int hour = 5; hour <= 21; hour += 2) {
        s.set_sun_time(sun::parse_iso8601(fmt::format("2025-06-21T{:02}:30:00+02:00", hour)));
        const auto a = dc.evaluate(s);
        const auto b = analysis::measure_sensors(s, s.sensors, settings);
        for (size_t k = 0; k < a.size(); ++k) {
            fast[k].push_back(a[k]);
            full[k].push_back(b[k]);
        }
    }
    for (size_t k = 0; k < s.sensors.size(); ++k) {
        const auto sf = analysis::summarize(fast[k], 7200), sr = analysis::summarize(full[k], 7200);
        EXPECT_GT(sr.lux_hours, 1000) << s.sensors[k].name;
        EXPECT_NEAR(sf.lux_hours / sr.lux_hours, 1.0, 0.03) << s.sensors[k].name;
        EXPECT_NEAR(sf.uv_dose_J_m2 / sr.uv_dose_J_m2, 1.0, 0.04) << s.sensors[k].name;
    }
}

TEST(Exposure, TheSunThroughADiffusingSheetCountsAsInTheHourlyReadings) {
    // A linen blind (diffuse_transmission) over the floor: a sensor under it is lit by the sun
    // only through the sheet, from the sheet's far side. The daylight coefficients' sun vertices
    // must count it, as the full readings do (they once skipped any sun behind a vertex).
    Json j;
    j["vitrail"] = 1;
    j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}}, {"width", 4}, {"height", 4}};
    j["materials"] = {{"grey", {{"type", "diffuse"}, {"reflectance", 0.4}}},
                      {"blind", {{"type", "diffuse_transmission"}, {"reflectance", 0.3}, {"transmittance", 0.5}}}};
    j["meshes"] = Json::array({{{"file", "floor"}, {"material", "grey"}}, {{"file", "blind"}, {"material", "blind"}}});
    j["sun"] = {{"latitude", 48.85}, {"longitude", 2.35}, {"time", "2025-06-21T12:00:00+02:00"}};
    j["sensors"] = Json::array({{{"name", "under"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}}});
    scene::MeshMap m;
    m["floor"] = quad_mesh({-30, -30, 0}, {60, 0, 0}, {0, 60, 0}, "grey");
    m["blind"] = quad_mesh({-20, -20, 1}, {40, 0, 0}, {0, 40, 0}, "blind");
    scene::Scene s = test::scene_from(j, m);
    analysis::ExposureSettings es;
    es.samples = 8192;
    es.patch_subdivision = 2;
    es.sun_paths = 8192;
    const analysis::DaylightCoefficients dc(s, s.sensors, es);
    const auto settings = analysis::sensor_settings(s, 8192, 0);
    for (int hour : {10, 14}) {
        s.set_sun_time(sun::parse_iso8601(fmt::format("2025-06-21T{:02}:00:00+02:00", hour)));
        const double fast = dc.evaluate(s)[0].illuminance_lux;
        const double full = analysis::measure_sensors(s, s.sensors, settings)[0].illuminance_lux;
        EXPECT_GT(full, 1000) << hour;
        EXPECT_NEAR(fast / full, 1.0, 0.04) << hour;
    }
}

TEST(Exposure, SummarySums) {
    // Rectangle rule at a 30 min step: lux-hours, J/m^2, uW/lm and the hours above thresholds.
    const std::vector<analysis::Reading> r{{0, 0}, {100, 0.001}, {300, 0.002}, {40, 0.0}};
    const auto s = analysis::summarize(r, 1800);
    EXPECT_DOUBLE_EQ(s.lux_hours, 440 * 0.5);
    EXPECT_DOUBLE_EQ(s.uv_dose_J_m2, 0.003 * 1800);
    EXPECT_NEAR(s.uv_per_lumen_uW_lm, 0.003 / 440 * 1e6, 1e-9);
    EXPECT_DOUBLE_EQ(s.hours_above_50_lux, 1.0);
    EXPECT_DOUBLE_EQ(s.hours_above_200_lux, 0.5);
    EXPECT_DOUBLE_EQ(s.max_illuminance_lux, 300);
}

TEST(Exposure, TregenzaPatches) {
    // 145 patches (144 m^2 + 1 when subdivided), solid angles summing to 2 pi, and every
    // upward direction in the patch whose points it gave.
    for (int m : {1, 2, 3}) {
        const analysis::SkyPatches p(m);
        EXPECT_EQ(p.count(), uint32_t(144 * m * m + 1));
        double omega = 0;
        for (uint32_t i = 0; i < p.count(); ++i) {
            omega += p.solid_angle(i);
            for (const Vec3f& d : p.points(i, 3)) EXPECT_EQ(p.index(d), i);
        }
        EXPECT_NEAR(omega, 2 * 3.14159265358979, 1e-9);
    }
}
