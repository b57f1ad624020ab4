// Sensor rays (analysis/sensor_tracer.h) and the illuminance map against closed forms: an
// unobstructed horizontal plane under the clear sky, a sensor behind a pane, the daylight
// factor under a circular opening in a ceiling, thread-count independence, grid sensors and
// bad sensor entries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "support/scenes.h"
#include "vitrail/analysis/illuminance_map.h"
#include "vitrail/analysis/sensor_tracer.h"
#include "vitrail/core/error.h"
#include "light_helpers.h"
#include "vitrail/spectral/observer.h"

using namespace vitrail;
using test::quad_mesh;

namespace {
constexpr double kPiD_ = std::numbers::pi;

Json sun_entry(const std::string& sky) {
    return {{"latitude", 48.85}, {"longitude", 2.35}, {"time", "2025-06-21T13:50:00+02:00"}, {"sky", sky}};
}
Json base_json() {
    Json j;
    j["vitrail"] = 1;
    j["camera"] = {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
                   {"fov_deg", 20},    {"width", 8},           {"height", 8}};
    j["materials"] = {{"black", {{"type", "diffuse"}, {"reflectance", 0.0}}},
                      {"grey", {{"type", "diffuse"}, {"reflectance", 0.5}}},
                      {"pane", {{"type", "thin_glass"}, {"transmittance", 0.8}, {"reflectance", 0.0}}}};
    return j;
}
double uv(const spectral::DenseSpectrum& s) { return s.integrate(300.0f, 400.0f); }

// A grey floor under the clear sky of Paris at midsummer, 13:50: a horizontal sensor on it sees
// nothing but the sky and the sun.
scene::Scene open_floor(const std::string& sky = "clear") {
    Json j = base_json();
    j["meshes"] = Json::array({{{"file", "floor"}, {"material", "grey"}}});
    j["sun"] = sun_entry(sky);
    j["sensors"] = Json::array({{{"name", "up"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}}});
    scene::MeshMap m;
    m["floor"] = quad_mesh({-50, -50, 0}, {100, 0, 0}, {0, 100, 0}, "grey");
    return test::scene_from(j, m);
}
}  // namespace

TEST(Sensors, HorizontalPlaneUnderTheClearSky) {
    // E = E_beam cos z + E_diffuse within 1 %: the sky's normalisation makes its horizontal
    // irradiance SPCTRAL2's D_h exactly; the beam is E_bn over the sun's disk.
    const scene::Scene s = open_floor();
    const auto& sun = s.suns.at(0);
    const double cos_z = sun.to_sun.z;
    const double e_expected =
        test::lux_of(sun.irradiance) * cos_z + test::lux_of(s.environment.sky.diffuse_horizontal());
    const double uv_expected = uv(sun.irradiance) * cos_z + uv(s.environment.sky.diffuse_horizontal());
    const auto r = analysis::measure_sensors(s, s.sensors, analysis::sensor_settings(s, 4096, 0));
    EXPECT_NEAR(r[0].illuminance_lux / e_expected, 1.0, 0.01) << r[0].illuminance_lux << " vs " << e_expected;
    EXPECT_NEAR(r[0].uv_irradiance_W_m2 / uv_expected, 1.0, 0.01) << r[0].uv_irradiance_W_m2 << " vs " << uv_expected;
    EXPECT_GT(e_expected, 50000);  // a summer noon in Paris: about 100 klx
    // UV needs 300-400 nm: the sensors' range covers it although the render's starts at 360.
    const auto range = analysis::sensor_wavelengths(s.settings.wavelengths);
    EXPECT_EQ(range.min_nm, 300.0f);
    EXPECT_EQ(range.max_nm, 830.0f);
}

TEST(Sensors, IlluminanceMapOfTheOpenFloor) {
    // The map's pixels all see the floor: their mean is the same E within 1 %; channel 1 is UV.
    const scene::Scene s = open_floor();
    const auto& sun = s.suns.at(0);
    const double e_expected =
        test::lux_of(sun.irradiance) * sun.to_sun.z + test::lux_of(s.environment.sky.diffuse_horizontal());
    const ImageF map = analysis::illuminance_map(s, analysis::sensor_settings(s, 128, 0));
    ASSERT_EQ(map.channels, 2);
    EXPECT_NEAR(test::channel_mean(map, 0) / e_expected, 1.0, 0.01);
    const double uv_expected = uv(sun.irradiance) * sun.to_sun.z + uv(s.environment.sky.diffuse_horizontal());
    EXPECT_NEAR(test::channel_mean(map, 1) / uv_expected, 1.0, 0.015);
}

TEST(Sensors, BehindAPaneTheBeamTimesItsTransmittance) {
    // A sensor under a horizontal pane (no sky, a black floor): E = T E_beam cos z, and an
    // identical sensor beside the pane gets E_beam cos z.
    Json j = base_json();
    j["meshes"] = Json::array({{{"file", "floor"}, {"material", "black"}}, {{"file", "pane"}, {"material", "pane"}}});
    j["lights"] = Json::array({{{"type", "sun"}, {"direction", {0.3, -0.4, 0.8}}, {"irradiance", 1.0}}});
    j["sensors"] = Json::array({{{"name", "under"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}},
                                {{"name", "open"}, {"position", {40, 40, 0}}, {"normal", {0, 0, 1}}}});
    scene::MeshMap m;
    m["floor"] = quad_mesh({-50, -50, 0}, {100, 0, 0}, {0, 100, 0}, "black");
    m["pane"] = quad_mesh({-5, -5, 1}, {10, 0, 0}, {0, 10, 0}, "pane");
    const scene::Scene s = test::scene_from(j, m);
    const auto r = analysis::measure_sensors(s, s.sensors, analysis::sensor_settings(s, 2048, 0));
    const float cos_z = s.suns[0].to_sun.z;
    // The pane's transmittance at that incidence (flat spectrum: one wavelength tells).
    spectral::SampledWavelengths w = spectral::SampledWavelengths::sample_uniform(0.3f, {300, 830});
    size_t pane = 0;
    while (s.materials.at(pane).name != "pane") ++pane;
    const double t = s.materials[pane].shadow_transmittance(cos_z, w)[0];
    EXPECT_NEAR(t, 0.8, 0.05);
    EXPECT_NEAR(r[1].illuminance_lux / (test::lux_of(s.suns[0].irradiance) * cos_z), 1.0, 1e-3);
    EXPECT_NEAR(r[0].illuminance_lux / r[1].illuminance_lux, t, 3e-3);
    EXPECT_NEAR(r[0].uv_irradiance_W_m2 / r[1].uv_irradiance_W_m2, t, 5e-3);
}

TEST(Sensors, DaylightFactorUnderACircularOpening) {
    // A black ceiling at height h with a disk-shaped hole of radius R over the sensor, under the
    // CIE overcast sky: DF = E_in / E_h = (6/7) [(1 - mu0^2)/2 + 2 (1 - mu0^3)/3], mu0 = h / sqrt(h^2 + R^2)
    // (the overcast-weighted view factor of the opening; docs/light-analysis.md).
    const float h = 2.0f, R = 1.0f, R_out = 400.0f;
    const int N = 512;
    geometry::TriangleMesh ring;
    ring.material_names = {"black"};
    for (int i = 0; i < N; ++i) {
        const double a = 2 * kPiD_ * i / N;
        ring.positions.push_back({float(R * std::cos(a)), float(R * std::sin(a)), h});
        ring.positions.push_back({float(R_out * std::cos(a)), float(R_out * std::sin(a)), h});
    }
    for (uint32_t i = 0; i < uint32_t(N); ++i) {
        const uint32_t a = 2 * i, b = 2 * i + 1, c = 2 * ((i + 1) % N), d = c + 1;
        ring.indices.insert(ring.indices.end(), {a, c, b, b, c, d});
        ring.material.push_back(0);
        ring.material.push_back(0);
    }
    Json j = base_json();
    j["meshes"] = Json::array({{{"file", "floor"}, {"material", "black"}}, {{"file", "ring"}, {"material", "black"}}});
    j["sun"] = sun_entry("overcast");
    j["sensors"] = Json::array({{{"name", "df"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}}});
    scene::MeshMap m;
    m["floor"] = quad_mesh({-50, -50, 0}, {100, 0, 0}, {0, 100, 0}, "black");
    m["ring"] = ring;
    const scene::Scene s = test::scene_from(j, m);
    EXPECT_EQ(s.suns[0].irradiance.max_value(), 0.0f);  // no beam under the overcast sky
    const auto r = analysis::measure_sensors(s, s.sensors, analysis::sensor_settings(s, 16384, 0));
    const double mu0 = h / std::sqrt(double(h) * h + double(R) * R);
    // The polygon's area is sin(2 pi / N) N / (2 pi) of the disk's (1 - 2.5e-5 here).
    const double df = 6.0 / 7.0 * ((1 - mu0 * mu0) / 2 + 2 * (1 - mu0 * mu0 * mu0) / 3);
    const double measured = r[0].illuminance_lux / s.environment.horizontal_illuminance_lux();
    EXPECT_NEAR(measured / df, 1.0, 0.02) << measured * 100 << " % vs " << df * 100 << " %";
}

TEST(Sensors, BitIdenticalAcrossThreadCounts) {
    const scene::Scene s = open_floor();
    std::vector<scene::Sensor> sensors;
    for (int i = 0; i < 5; ++i)
        sensors.push_back({"s" + std::to_string(i), Vec3f(i * 0.5f, 0, 0.2f * i), normalize(Vec3f(0.2f * i, 0, 1))});
    auto run = [&](int threads) {
        return analysis::measure_sensors(s, sensors, analysis::sensor_settings(s, 300, threads));
    };
    const auto a = run(1), b = run(2), c = run(3);
    for (size_t k = 0; k < sensors.size(); ++k) {
        EXPECT_EQ(std::memcmp(&a[k], &b[k], sizeof(a[k])), 0) << k;
        EXPECT_EQ(std::memcmp(&a[k], &c[k], sizeof(a[k])), 0) << k;
        EXPECT_GT(a[k].illuminance_lux, 0);
    }
}

TEST(Sensors, GridOverANamedMesh) {
    // A 2 m x 1 m quad at 0.5 m spacing: 4 x 2 sensors on lattice points, facing its normal.
    Json j = base_json();
    j["meshes"] = Json::array({{{"file", "floor"}, {"material", "grey"}}, {{"file", "table"}, {"material", "grey"}}});
    j["sun"] = sun_entry("clear");
    j["sensors"] = Json::array({{{"name", "t"}, {"grid", {{"mesh", "table"}, {"spacing_m", 0.5}}}}});
    scene::MeshMap m;
    m["floor"] = quad_mesh({-50, -50, 0}, {100, 0, 0}, {0, 100, 0}, "grey");
    m["table"] = quad_mesh({0, 0, 0.8f}, {2, 0, 0}, {0, 1, 0}, "grey");
    const scene::Scene s = test::scene_from(j, m);
    ASSERT_EQ(s.sensors.size(), 8u);
    for (const auto& sn : s.sensors) {
        EXPECT_FLOAT_EQ(sn.position.z, 0.8f);
        EXPECT_NEAR(std::fmod(sn.position.x, 0.5f), 0.25f, 1e-5);
        EXPECT_NEAR(std::fmod(sn.position.y, 0.5f), 0.25f, 1e-5);
        EXPECT_FLOAT_EQ(sn.normal.z, 1.0f);
    }
    EXPECT_EQ(s.sensors[0].name, "t/0");
}

TEST(Sensors, BadEntriesAreInputErrors) {
    scene::MeshMap m;
    m["floor"] = quad_mesh({-5, -5, 0}, {10, 0, 0}, {0, 10, 0}, "grey");
    auto load = [&](const Json& sensors) {
        Json j = base_json();
        j["meshes"] = Json::array({{{"file", "floor"}, {"material", "grey"}}});
        j["sensors"] = sensors;
        return test::scene_from(j, m);
    };
    auto message = [&](const Json& sensors) {
        try {
            load(sensors);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(Json::array({{{"name", "a"}, {"position", {0, 0, 0}}}})).find("normal"), std::string::npos);
    EXPECT_NE(message(Json::array({{{"name", "a"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 0}}}})).find("normal"),
              std::string::npos);
    EXPECT_NE(message(Json::array({{{"name", "a"}, {"grid", {{"mesh", "nope"}, {"spacing_m", 1}}}}})).find("nope"),
              std::string::npos);
    EXPECT_NE(
        message(Json::array({{{"name", "a"}, {"grid", {{"mesh", "floor"}, {"spacing_m", -1}}}}})).find("spacing_m"),
        std::string::npos);
    EXPECT_NE(message(Json::array({{{"name", "a"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"colour", 1}}}))
                  .find("colour"),
              std::string::npos);
    EXPECT_NE(message(Json::array({{{"name", "a"}, {"position", {0, 0, 0}}, {"normal", {0, 0, 1}}},
                                   {{"name", "a"}, {"position", {1, 0, 0}}, {"normal", {0, 0, 1}}}}))
                  .find("duplicate"),
              std::string::npos);
    EXPECT_NE(message(Json::object({{"name", "a"}})).find("array"), std::string::npos);
}
