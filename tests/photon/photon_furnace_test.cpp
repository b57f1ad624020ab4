// A white furnace through the photon tracer: photons leaving the emissive walls of a closed
// diffuse box lose a factor ρ per bounce (the continuation step beta f |cos| / pdf shared with
// camera paths, render/integrators/continue_path.h, and Russian roulette on the power ratio),
// so the power stored over D hits is Φ (1 − ρ^D) / (1 − ρ) in every wavelength group.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scenes.h"
#include "vitrail/render/photon/photon_tracer.h"

using namespace vitrail;

TEST(PhotonFurnace, StoredPowerIsEmittedPowerTimesTheAlbedoSeries) {
    const double rho = 0.6, L = 1.5;
    const int depth = 6;
    Json j;
    j["camera"] = {{"eye", {0.5, 0.5, 0.5}}, {"look_at", {0.5, 1, 0.5}}, {"width", 4}, {"height", 4}};
    j["render"] = {{"spp", 1}, {"integrator", "photon"}, {"max_depth", depth}, {"seed", 3}};
    j["materials"] = {{"wall", {{"type", "diffuse"}, {"reflectance", rho}, {"emission", L}}}};
    j["meshes"] = Json::array({{{"file", "box"}}});
    scene::MeshMap m;
    m["box"] = test::box_mesh({0, 0, 0}, {1, 1, 1}, true, "wall");
    const auto s = test::scene_from(j, m);
    ASSERT_EQ(s.area_lights.triangles.size(), 12u);

    render::photon::PhotonEmitter emitter(s);
    render::photon::PhotonTraceOptions opt;
    opt.photons = 160000;
    opt.max_depth = depth;
    opt.global_flags = render::photon::kPhotonDirect | render::photon::kPhotonCaustic | render::photon::kPhotonIndirect;
    const auto res = render::photon::trace_photons(s, emitter, opt);
    EXPECT_EQ(res.escaped, 0u);
    double stored = 0;
    for (const auto& ph : res.global)
        for (float p : ph.power) stored += p / 4.0;
    // Every wavelength group carries the whole flux Φ = π A L (one-sided walls, A = 6 m²).
    stored /= render::photon::kWavelengthGroups;
    const double phi = kPiD * 6.0 * L;
    const double expected = phi * (1.0 - std::pow(rho, depth)) / (1.0 - rho);
    EXPECT_NEAR(stored / expected, 1.0, 0.02) << "stored " << stored << " expected " << expected;
}
