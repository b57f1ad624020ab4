// The light sampler (render/lights/light_sampler.h): each strategy's samples follow the pdf it
// claims (χ² over the sphere), and the pdf it reports for next-event estimation is the one it
// gives the integrators for the same direction found by BSDF sampling (an emitter hit, an
// escape to the sky or into a sun's disk), which is what MIS needs.
#include <gtest/gtest.h>

#include <cmath>

#include "support/chi2.h"
#include "support/scenes.h"
#include "vitrail/render/lights/light_sampler.h"

using namespace vitrail;
using render::lights::LightSample;
using render::lights::LightSampler;
using render::lights::VertexRandom;

namespace {

const Vec3f kPoint{0.1f, -0.05f, 0.0f};  // where next-event estimation samples from

// A point under a glass pane (z = 1), beside an emissive quad (x = 2, facing -x), under a
// constant sky and a 20° sun.
scene::Scene light_scene() {
    Json j;
    j["camera"] = {{"eye", {0, -3, 0}}, {"look_at", {0, 0, 0}}, {"up", {0, 0, 1}}, {"width", 4}, {"height", 4}};
    j["render"] = {{"spp", 1}, {"integrator", "path"}};
    j["materials"] = {{"pane", {{"type", "thin_glass"}, {"transmittance", 0.9}, {"reflectance", 0.05}}},
                      {"lamp", {{"type", "diffuse"}, {"reflectance", 0.5}, {"emission", 3.0}}}};
    j["meshes"] = Json::array({{{"file", "pane"}}, {{"file", "lamp"}}});
    j["lights"] = Json::array(
        {{{"type", "environment"}, {"radiance", 1.0}},
         {{"type", "sun"}, {"direction", {0.3, 0.2, 0.9}}, {"irradiance", 2.0}, {"angular_diameter_deg", 20}}});
    scene::MeshMap m;
    m["pane"] = test::quad_mesh({-0.5f, -0.4f, 1}, {1.0f, 0, 0}, {0, 0.8f, 0}, "pane");
    // Winding chosen so that the normal points toward -x (the lamp emits one-sided).
    m["lamp"] = test::quad_mesh({2, -0.5f, -0.6f}, {0, 0, 1.2f}, {0, 1.0f, 0}, "lamp");
    return test::scene_from(j, m);
}

VertexRandom random_of(int64_t i) { return {render::sample_stream(7, static_cast<uint32_t>(i), 0, 0), 3}; }

spectral::SampledWavelengths wavelengths(const scene::Scene& s) {
    return spectral::SampledWavelengths::sample_uniform(0.3f, s.settings.wavelengths);
}

// The first surface along p + t dir (false: none), as BSDF sampling would find it.
bool first_hit(const scene::Scene& s, Vec3f p, Vec3f dir, scene::SurfacePoint& sp, float& t) {
    const geometry::Ray ray{p, dir, 0.0f, kInfinity};
    const geometry::Hit hit = s.accel().intersect(ray);
    if (!hit.valid()) return false;
    sp = s.surface(ray, hit);
    t = hit.t;
    return true;
}

// The pdf the integrators see for a BSDF-sampled direction that finds the area light: what
// LightSampler::emission reports at the hit (0 when the ray finds no emitter).
double emitter_pdf(const scene::Scene& s, const LightSampler& ls, Vec3f dir) {
    scene::SurfacePoint sp;
    float t = 0;
    if (!first_hit(s, kPoint, dir, sp, t)) return 0.0;
    spectral::SampledSpectrum Le;
    float pdf = 0;
    if (!ls.emission(sp, -dir, t, wavelengths(s), Le, pdf)) return 0.0;
    return pdf;
}

// The portal part of a direction's sky pdf, summed as a camera path sums it: at each sheet the
// ray passes straight through.
float portal_part(const scene::Scene& s, const LightSampler& ls, Vec3f dir) {
    scene::SurfacePoint sp;
    float t = 0;
    if (!first_hit(s, kPoint, dir, sp, t) || !s.materials[sp.material].passes_shadow_rays()) return 0.0f;
    return ls.portal_pdf(t, std::fabs(dot(dir, sp.ng)));
}

// The pdf escaped() hands to the integrator's weight for a direction (the sum over the parts).
double escaped_pdf(const scene::Scene& s, const LightSampler& ls, Vec3f dir, float portal, bool want_sky) {
    double seen = 0;
    int part = 0;
    ls.escaped(dir, wavelengths(s), portal, [&](auto&& pdf) {
        // escaped() weights the environment first, then each sun whose disk holds dir.
        if ((part++ == 0) == want_sky) seen += pdf();
        return 1.0f;
    });
    return seen;
}

}  // namespace

TEST(LightSampler, AreaLightSamplesFollowThePdfBsdfHitsReport) {
    const auto s = light_scene();
    ASSERT_FALSE(s.area_lights.empty());
    const LightSampler ls(s);
    int checked = 0;
    const auto sample = [&](int64_t i, Vec3f* out) {
        LightSample l;
        if (!ls.sample_area(kPoint, random_of(i), l)) return false;
        *out = l.wi;
        if (i % 997 == 0) {
            // The NEE pdf of this sample is the one an emitter hit along it reports.
            const double hit_pdf = emitter_pdf(s, ls, l.wi);
            EXPECT_NEAR(hit_pdf, l.pdf, 1e-3 * l.pdf) << "sample " << i;
            EXPECT_EQ(l.divisor, l.pdf);
            EXPECT_LT(l.t_max, 2.0f / std::fabs(l.wi.x));  // stops short of the lamp
            ++checked;
        }
        return true;
    };
    const auto r = test::chi2_sphere_test(sample, [&](Vec3f d) { return emitter_pdf(s, ls, d); });
    EXPECT_TRUE(r.passed) << r.to_string();
    EXPECT_NEAR(r.pdf_integral, 1.0, 0.01);
    EXPECT_GT(checked, 500);
}

TEST(LightSampler, SkyMixtureOfDomeAndPortalIntegratesToOneAndMatchesEscapes) {
    const auto s = light_scene();
    ASSERT_FALSE(s.portals.empty());
    const LightSampler ls(s);
    const auto w = wavelengths(s);
    // The full one-sample MIS pdf of a direction: dome part + portal part (what a sky shadow
    // ray carries at arrival, and what escaped() reports to a camera path).
    const auto mixture = [&](Vec3f d) { return static_cast<double>(ls.sky_pdf(d, portal_part(s, ls, d))); };
    int through_pane = 0;
    const auto sample = [&](int64_t i, Vec3f* out) {
        LightSample l;
        if (!ls.sample_sky(kPoint, random_of(i), l)) return false;
        EXPECT_TRUE(l.sky());
        EXPECT_FLOAT_EQ(ls.evaluate(l, w)[0], 1.0f);  // the constant sky; sets l.pdf
        EXPECT_EQ(l.divisor, 1.0f);                   // divided by the completed pdf at arrival
        *out = l.wi;
        if (i % 997 == 0) {
            // The dome part it carries, completed by the panes, is the pdf an escape reports.
            const float portal = portal_part(s, ls, l.wi);
            through_pane += portal > 0;
            EXPECT_NEAR(l.pdf + portal, escaped_pdf(s, ls, l.wi, portal, true), 1e-5 * (l.pdf + portal));
        }
        return true;
    };
    const auto r = test::chi2_sphere_test(sample, mixture);
    EXPECT_TRUE(r.passed) << r.to_string();
    EXPECT_NEAR(r.pdf_integral, 1.0, 0.01);
    EXPECT_GT(through_pane, 100);  // about half the samples aim at the pane
}

TEST(LightSampler, SunDiskSamplesFollowThePdfEscapesReport) {
    const auto s = light_scene();
    ASSERT_EQ(s.suns.size(), 1u);
    const LightSampler ls(s);
    const auto sample = [&](int64_t i, Vec3f* out) {
        LightSample l;
        if (!ls.sample_sun(0, random_of(i), l)) return false;
        *out = l.wi;
        EXPECT_FALSE(l.sky());
        if (i % 997 == 0) {
            EXPECT_NEAR(escaped_pdf(s, ls, l.wi, 0.0f, false), l.pdf, 1e-6 * l.pdf);
        }
        return true;
    };
    const auto r = test::chi2_sphere_test(sample, [&](Vec3f d) { return escaped_pdf(s, ls, d, 0.0f, false); });
    EXPECT_TRUE(r.passed) << r.to_string();
    EXPECT_NEAR(r.pdf_integral, 1.0, 0.01);
}

TEST(LightSampler, SampleAllOffersEveryStrategyOnceWithItsRadiance) {
    const auto s = light_scene();
    const LightSampler ls(s);
    const auto w = wavelengths(s);
    int suns = 0, areas = 0, skies = 0;
    ls.sample_all(kPoint, random_of(3), [&](LightSample& l) {
        const float value = ls.evaluate(l, w)[0];
        switch (l.source) {
            case LightSample::Source::Sun:
                ++suns;
                EXPECT_FLOAT_EQ(value, 2.0f);  // the sun's irradiance, W m^-2 nm^-1
                EXPECT_EQ(l.t_max, kInfinity);
                break;
            case LightSample::Source::Area:
                ++areas;
                EXPECT_FLOAT_EQ(value, 3.0f);  // the lamp's radiance
                EXPECT_LT(l.t_max, kInfinity);
                break;
            case LightSample::Source::Sky:
                ++skies;
                EXPECT_FLOAT_EQ(value, 1.0f);
                break;
            case LightSample::Source::Point:
            case LightSample::Source::Beam:
                ADD_FAILURE() << "the scene has no point light or beam";
                break;
        }
    });
    EXPECT_EQ(suns, 1);
    EXPECT_EQ(areas, 1);
    EXPECT_EQ(skies, 1);
}
