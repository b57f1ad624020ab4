// Scene materials (scene/material.h, material_loader.h, texture.h): parsing and its errors,
// sampling against pdf through the Material wrapper, thin glass against the thin-slab closed
// form, transmittance-map and texture lookups at known uvs, and sample weights <= 1.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "support/chi2.h"
#include "support/paths.h"
#include "support/scenes.h"
#include "vitrail/color/colorspace.h"
#include "vitrail/color/rgb_to_spectrum.h"
#include "vitrail/core/error.h"
#include "vitrail/core/rng.h"
#include "vitrail/io/image_io.h"
#include "vitrail/io/mhdri.h"
#include "vitrail/io/spectral_exr.h"
#include "vitrail/optics/conductor.h"
#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/alloy.h"
#include "vitrail/optics/kubelka_munk.h"
#include "vitrail/optics/thin_film.h"
#include "vitrail/optics/thin_slab.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

using namespace vitrail;
using namespace vitrail::scene;

namespace {

Material parse(const Json& j, const std::string& base = test::temp_dir()) {
    JsonObject o(j, "test.json", "/materials/m");
    return parse_material(o, "m", base);
}

// The InputError message of parsing j ("" if it parses).
std::string parse_error(const Json& j) {
    try {
        parse(j);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

SampledWavelengths at(float l0, float l1, float l2, float l3) {
    SampledWavelengths w;
    w.lambda = {l0, l1, l2, l3};
    w.pdf.fill(1.0f / 470.0f);
    return w;
}
SampledWavelengths at(float l) { return at(l, l, l, l); }

Vec3f direction(float theta_deg, float phi_deg) {
    const float t = degrees_to_radians(theta_deg), p = degrees_to_radians(phi_deg);
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Chi-square of the material's sample() against its pdf() for one wo (200000 samples drawn
// with the stream (seed, i, front)).
test::Chi2Result chi2_material(const Material& m, Vec3f wo, const SampledWavelengths& w, uint64_t seed,
                               bool front = true) {
    test::Chi2Options opt;
    opt.samples = 200000;
    return test::chi2_sphere_test(
        [&](int64_t i, Vec3f* wi) {
            KeyedRng rng{KeyedRng::make_stream(seed, static_cast<uint64_t>(i), front)};
            const float ul = rng.next();
            const Vec2f u{rng.next(), rng.next()};
            const BsdfSample s = m.sample(wo, ul, u, w, {}, front);
            if (!(s.pdf > 0)) return false;
            *wi = s.wi;
            return true;
        },
        [&](Vec3f wi) { return static_cast<double>(m.pdf(wo, wi, w, {}, front)); }, opt);
}

}  // namespace

// --- Parsing and errors -----------------------------------------------------------------------

TEST(MaterialParse, EachTypeParses) {
    EXPECT_STREQ(parse({{"type", "diffuse"}, {"reflectance", 0.4}}).type_name(), "diffuse");
    EXPECT_STREQ(parse({{"type", "thin_glass"}, {"transmittance", 0.8}}).type_name(), "thin_glass");
    const Material c = parse({{"type", "conductor"}, {"material", "gold"}, {"roughness", 0.3}});
    EXPECT_STREQ(c.type_name(), "conductor");
    EXPECT_FALSE(c.is_specular());
    EXPECT_TRUE(parse({{"type", "conductor"}, {"material", "metal/Au"}}).is_specular());
    const Material ck = parse({{"type", "conductor"}, {"eta", 0.2}, {"k", 3.0}});
    {  // eta = 0.2, k = 3: the smooth mirror reflects the complex Fresnel of that n + i k.
        const auto w = at(550);
        const BsdfSample s = ck.sample(direction(30, 0), 0.5f, {0.5f, 0.5f}, w);
        ASSERT_TRUE(s.valid());
        EXPECT_NEAR(s.f[0] * std::fabs(s.wi.z) / s.pdf, optics::fr_conductor(direction(30, 0).z, 0.2f, 3.0f), 1e-6f);
    }
    const Material d = parse({{"type", "dielectric"}, {"material", "glass/BK7"}});
    EXPECT_STREQ(d.type_name(), "dielectric");
    EXPECT_TRUE(d.is_specular());
    EXPECT_FALSE(d.passes_shadow_rays()) << "only thin glass passes shadow rays";
    EXPECT_TRUE(d.transmission_changes_medium());
    EXPECT_FALSE(c.transmission_changes_medium());
    const Material d2 = parse({{"type", "dielectric"}, {"ior", 1.5}, {"roughness", 0.2}});
    EXPECT_FALSE(d2.is_specular());
    EXPECT_TRUE(d2.transmission_changes_medium());
    const Material g = parse({{"type", "thin_glass"}, {"material", "glass/soda-lime"}, {"thickness_mm", 3}});
    {  // Physical: R grows towards grazing incidence (legacy R is the same at every angle).
        SampledSpectrum r0, t0, r80, t80;
        g.glass_rt(1.0f, at(550), {}, &r0, &t0);
        g.glass_rt(0.17f, at(550), {}, &r80, &t80);
        EXPECT_GT(r80[0], 2 * r0[0]);
    }
    EXPECT_FALSE(g.transmission_changes_medium()) << "a thin sheet leaves the path in its medium";
    EXPECT_TRUE(g.passes_shadow_rays());
    // The ior as a spectrum file.
    const std::string f = test::write_temp("ior_15.csv", "wavelength_nm,n\n400,1.53\n700,1.51\n");
    const Material d3 = parse({{"type", "dielectric"}, {"ior", "ior_15.csv"}});
    {  // n(550) = 1.52 from the file: normal-incidence reflection with probability ((n-1)/(n+1))^2.
        const BsdfSample s = d3.sample({0, 0, 1}, 0.0f, {0.5f, 0.5f}, at(550));
        ASSERT_TRUE(s.valid());
        EXPECT_FALSE(s.is_transmission());
        EXPECT_NEAR(s.pdf, (0.52f / 2.52f) * (0.52f / 2.52f), 1e-5f);
    }
}

TEST(MaterialParse, Errors) {
    std::string e = parse_error({{"type", "conductor"}, {"material", "goldd"}});
    EXPECT_NE(e.find("/materials/m/material"), std::string::npos) << e;
    EXPECT_NE(e.find("did you mean 'gold'"), std::string::npos) << e;
    e = parse_error({{"type", "conductor"}, {"material", "gold"}, {"roughness", 1.5}});
    EXPECT_NE(e.find("/materials/m/roughness"), std::string::npos) << e;
    EXPECT_NE(e.find("outside [0, 1]"), std::string::npos) << e;
    e = parse_error({{"type", "dielectric"}, {"ior", -1.5}});
    EXPECT_NE(e.find("/materials/m/ior"), std::string::npos) << e;
    EXPECT_NE(e.find("> 0"), std::string::npos) << e;
    e = parse_error({{"type", "dielectric"}, {"material", "no_such_glass.yml"}});
    EXPECT_NE(e.find("not found"), std::string::npos) << e;
    e = parse_error({{"type", "dielectric"}, {"material", "glass/BK7"}, {"ior", 1.5}});
    EXPECT_NE(e.find("either"), std::string::npos) << e;
    e = parse_error({{"type", "conductor"}, {"eta", 0.2}, {"k", -1}});
    EXPECT_NE(e.find("/materials/m/k"), std::string::npos) << e;
    e = parse_error({{"type", "thin_glass"}, {"transmittance", 0.95}, {"reflectance", 0.1}});
    EXPECT_NE(e.find("exceed 1"), std::string::npos) << e;
    e = parse_error({{"type", "thin_glass"}, {"material", "glass/soda-lime"}, {"transmittance", 0.97}});
    EXPECT_NE(e.find("exceeds"), std::string::npos) << e;
    e = parse_error({{"type", "thin_glass"}, {"material", "glass/soda-lime"}, {"reflectance", 0.1}});
    EXPECT_NE(e.find("reflectance"), std::string::npos) << e;
    e = parse_error({{"type", "condutor"}});
    EXPECT_NE(e.find("did you mean 'conductor'"), std::string::npos) << e;
    e = parse_error({{"type", "diffuse"}, {"reflectance", {{"texture", "missing.png"}}}});
    EXPECT_NE(e.find("not found"), std::string::npos) << e;
    e = parse_error({{"type", "thin_glass"}, {"transmittance_map", {{"points", Json::array()}}}});
    EXPECT_NE(e.find("points"), std::string::npos) << e;
    e = parse_error(
        {{"type", "thin_glass"}, {"transmittance_map", {{"points", {{{"uv", {0.5}}, {"spectrum", 0.5}}}}}}});
    EXPECT_NE(e.find("/points/0/uv"), std::string::npos) << e;
    e = parse_error({{"type", "conductor"}, {"material", "gold"}, {"roughnes", 0.1}});
    EXPECT_NE(e.find("roughness"), std::string::npos) << "unknown key suggests: " << e;
}

// --- Conductor and dielectric through the wrapper ----------------------------------------------

TEST(MaterialConductor, SmoothWeightIsComplexFresnel) {
    const Material m = parse({{"type", "conductor"}, {"material", "gold"}});
    const auto w = at(450, 550, 650, 750);
    const Vec3f wo = direction(30, 10);
    const BsdfSample s = m.sample(wo, 0.5f, {0.3f, 0.7f}, w);
    ASSERT_TRUE(s.valid());
    const auto& ior = optics::named_material("gold");
    for (int i = 0; i < 4; ++i) {
        const float weight = s.f[i] * std::fabs(s.wi.z) / s.pdf;
        EXPECT_NEAR(weight, optics::fr_conductor(wo.z, ior.n(w.lambda[i]), ior.k(w.lambda[i])), 1e-5f);
    }
    EXPECT_NEAR(s.wi.z, wo.z, 1e-6f);
}

TEST(MaterialConductor, RoughSamplingMatchesPdfChi2) {
    const Material m = parse({{"type", "conductor"}, {"material", "copper"}, {"roughness", 0.5}});
    const auto w = at(550);
    for (float theta : {20.0f, 65.0f}) {
        const Vec3f wo = direction(theta, 30);
        const auto r = chi2_material(m, wo, w, 7);
        EXPECT_TRUE(r.passed) << "theta " << theta << ": " << r.to_string();
        // And sample() agrees with eval()/pdf().
        for (int i = 0; i < 100; ++i) {
            const BsdfSample s = m.sample(wo, 0.5f, {(i + 0.5f) / 100, (i * 37 % 100 + 0.5f) / 100}, w);
            if (!s.valid()) continue;
            EXPECT_NEAR(s.pdf, m.pdf(wo, s.wi, w), 1e-3f * s.pdf);
            EXPECT_NEAR(s.f[0], m.eval(wo, s.wi, w)[0], 1e-3f * s.f[0]);
        }
    }
}

TEST(MaterialDielectric, FrontAndBackSides) {
    const Material m = parse({{"type", "dielectric"}, {"ior", 1.5}});
    const auto w = at(550);
    // From outside at normal incidence: reflect with probability R = 0.04.
    int reflected = 0;
    const int n = 10000;
    for (int i = 0; i < n; ++i) {
        const BsdfSample s = m.sample(direction(0, 0), (i + 0.5f) / n, {0.5f, 0.5f}, w, {}, true);
        ASSERT_TRUE(s.valid());
        reflected += s.is_transmission() ? 0 : 1;
        if (s.is_transmission()) {
            EXPECT_LT(s.wi.z, 0.0f) << "transmitted into the far side";
        }
    }
    EXPECT_NEAR(reflected / double(n), 0.04, 2e-3);
    // From inside (front = false) at 60 degrees: beyond the critical angle 41.8 degrees, TIR.
    for (int i = 0; i < 100; ++i) {
        const BsdfSample s = m.sample(direction(60, 20), (i + 0.5f) / 100, {0.5f, 0.5f}, w, {}, false);
        ASSERT_TRUE(s.valid());
        EXPECT_FALSE(s.is_transmission());
        EXPECT_GT(s.wi.z, 0.0f) << "reflected back to the side it came from (kernel frame)";
        EXPECT_NEAR(s.f[0] * std::fabs(s.wi.z) / s.pdf, 1.0f, 1e-5f);
    }
    // From inside at 20 degrees: refracts out by Snell's law, sin(t) = 1.5 sin(20).
    for (int i = 0; i < 100; ++i) {
        const BsdfSample s = m.sample(direction(20, 0), 0.99f, {0.5f, 0.5f}, w, {}, false);
        if (!s.is_transmission()) continue;
        const float sin_t = std::sqrt(1 - s.wi.z * s.wi.z);
        EXPECT_NEAR(sin_t, 1.5f * std::sin(degrees_to_radians(20.0f)), 1e-4f);
    }
}

TEST(MaterialDielectric, RoughSamplingMatchesPdfFromBothSidesChi2) {
    // The wrapper flips the kernel frame to the dielectric's outside frame when front = false:
    // sample() and pdf() must agree on both sides (reflection and refraction lobes).
    const Material m = parse({{"type", "dielectric"}, {"ior", 1.5}, {"roughness", 0.5}});
    const auto w = at(550);
    for (const bool front : {true, false}) {
        const auto r = chi2_material(m, direction(35, 60), w, 9, front);
        EXPECT_TRUE(r.passed) << "front " << front << ": " << r.to_string();
    }
}

TEST(MaterialDielectric, DispersionFlagsAndAbsorption) {
    const Material m = parse({{"type", "dielectric"}, {"material", "glass/BK7"}});
    const auto w = at(450, 550, 650, 750);
    bool saw_dispersive = false;
    for (int i = 0; i < 50; ++i) {
        const BsdfSample s = m.sample(direction(40, 0), 0.2f + 0.016f * i, {0.5f, 0.5f}, w);
        if (s.is_transmission()) {
            EXPECT_TRUE(s.flags & optics::kBsdfDispersive);
            saw_dispersive = true;
        }
    }
    EXPECT_TRUE(saw_dispersive);
    // Beer-Lambert inside: exp(-4 pi k d / lambda).
    ASSERT_TRUE(m.has_interior());
    const auto& ior = optics::named_material("glass/BK7");
    const float d = 0.25f;
    const SampledSpectrum t = m.medium_transmittance(d, w);
    for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(t[i], optics::internal_transmittance(ior.k(w.lambda[i]), d, w.lambda[i]), 1e-5) << i;
    EXPECT_EQ(parse({{"type", "diffuse"}}).medium_transmittance(1.0f, w)[0], 1.0f);
    // A non-absorbing glass has no interior to attenuate.
    EXPECT_FALSE(parse({{"type", "dielectric"}, {"ior", 1.5}}).has_interior());
}

// --- Thin glass ----------------------------------------------------------------------------

TEST(MaterialThinGlass, PhysicalMatchesThinSlabClosedForm) {
    const Material m = parse({{"type", "thin_glass"}, {"material", "glass/soda-lime"}, {"thickness_mm", 6}});
    const auto& ior = optics::named_material("glass/soda-lime");
    const auto w = at(400, 500, 600, 700);
    for (float theta : {0.0f, 30.0f, 60.0f, 80.0f}) {
        const float c = std::cos(degrees_to_radians(theta));
        SampledSpectrum r, t;
        m.glass_rt(c, w, {}, &r, &t);
        for (int i = 0; i < 4; ++i) {
            const auto ref = optics::thin_slab(c, ior.n(w.lambda[i]), ior.k(w.lambda[i]), 0.006, w.lambda[i]);
            EXPECT_NEAR(r[i], ref.r, 2e-5) << theta << " deg, " << w.lambda[i] << " nm";
            EXPECT_NEAR(t[i], ref.t, 2e-5) << theta << " deg, " << w.lambda[i] << " nm";
            EXPECT_LE(r[i] + t[i], 1.0f + 1e-6f);
        }
        EXPECT_NEAR(m.shadow_transmittance(c, w)[1], t[1], 1e-7f);
        // The wrapper's lobe choice is the one pass_through_probability reports.
        int through = 0;
        for (int k = 0; k < 1000; ++k)
            through += m.sample(direction(theta, 0), (k + 0.5f) / 1000, {0, 0}, w).is_transmission();
        EXPECT_NEAR(through / 1000.0, m.pass_through_probability(c, w), 2e-3);
    }
    // Normal incidence, clear glass at 550 nm: T ~ 0.9 (two Fresnel losses of ~4 %).
    SampledSpectrum r, t;
    m.glass_rt(1.0f, at(550), {}, &r, &t);
    EXPECT_NEAR(r[0], 0.08, 0.01);
    EXPECT_GT(t[0], 0.85f);
}

TEST(MaterialThinGlass, MeasuredTransmittanceScalesTheSlab) {
    const std::string f = test::write_temp("pane_t.csv", "wavelength_nm,t\n380,0.50\n550,0.80\n780,0.70\n");
    const Material m = parse({{"type", "thin_glass"},
                              {"material", "glass/soda-lime"},
                              {"thickness_mm", 4},
                              {"transmittance", "pane_t.csv"}});
    const auto w = at(380, 465, 550, 780);
    const float expect[4] = {0.50f, 0.65f, 0.80f, 0.70f};
    SampledSpectrum r, t;
    m.glass_rt(1.0f, w, {}, &r, &t);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(t[i], expect[i], 1e-4f) << w.lambda[i];
    // Oblique: longer path inside and more Fresnel loss -> less transmitted; still R + T <= 1.
    SampledSpectrum r60, t60;
    m.glass_rt(0.5f, w, {}, &r60, &t60);
    for (int i = 0; i < 4; ++i) {
        EXPECT_LT(t60[i], t[i]);
        EXPECT_LE(r60[i] + t60[i], 1.0f);
    }
}

// --- Transmittance maps ----------------------------------------------------------------------

TEST(MaterialTransmittanceMap, PointsLookupAtKnownUvs) {
    const std::string f = test::write_temp("amber.csv", "wavelength_nm,t\n360,0.05\n830,0.75\n");
    const Json points = {{{"uv", {0.2, 0.2}}, {"spectrum", 0.3}},
                         {{"uv", {0.8, 0.2}}, {"spectrum", 0.7}},
                         {{"uv", {0.5, 0.8}}, {"spectrum", "amber.csv"}}};
    const auto w = at(400, 500, 600, 700);
    auto amber = [](float l) { return 0.05f + 0.70f * (l - 360) / 470; };
    for (const char* mode : {"nearest", "idw"}) {
        const Material m =
            parse({{"type", "thin_glass"},
                   {"material", "glass/soda-lime"},
                   {"transmittance_map", {{"points", points}, {"interpolation", mode}, {"resolution", 40}}}});
        const float tol = std::string(mode) == "nearest" ? 1e-4f : 0.02f;
        const SampledSpectrum a = m.shadow_transmittance(1.0f, w, {0.2f, 0.2f});
        const SampledSpectrum b = m.shadow_transmittance(1.0f, w, {0.8f, 0.2f});
        const SampledSpectrum c = m.shadow_transmittance(1.0f, w, {0.5f, 0.8f});
        for (int i = 0; i < 4; ++i) {
            EXPECT_NEAR(a[i], 0.3f, tol) << mode;
            EXPECT_NEAR(b[i], 0.7f, tol) << mode;
            EXPECT_NEAR(c[i], amber(w.lambda[i]), tol) << mode << " " << w.lambda[i];
        }
        // Between the first two points (equidistant from both, farther from the third).
        const float mid = m.shadow_transmittance(1.0f, w, {0.5f, 0.2f})[0];
        if (std::string(mode) == "idw") {
            EXPECT_GT(mid, 0.3f);
            EXPECT_LT(mid, 0.7f);
        } else {
            EXPECT_TRUE(std::fabs(mid - 0.3f) < 1e-4f || std::fabs(mid - 0.7f) < 1e-4f) << mid;
        }
        // Combined with the glass's Fresnel: oblique panes transmit less and reflect the slab's R.
        EXPECT_LT(m.shadow_transmittance(0.3f, w, {0.8f, 0.2f})[0], b[0]);
    }
}

TEST(MaterialTransmittanceMap, SpectralExrLookupAtKnownUvs) {
    // 2 x 1 image: left texel flat 0.6, right texel a ramp 0.2 (400 nm) .. 0.8 (700 nm).
    io::SpectralImage im(2, 1, {400, 500, 600, 700});
    for (int b = 0; b < 4; ++b) {
        im.pixel(0, 0)[b] = 0.6f;
        im.pixel(1, 0)[b] = 0.2f + 0.2f * b;
    }
    const std::string path = test::temp_dir() + "/glass_map.exr";
    io::write_spectral_exr(path, im);
    const Material m = parse({{"type", "thin_glass"},
                              {"material", "glass/soda-lime"},
                              {"transmittance_map", {{"exr", "glass_map.exr"}, {"filter", "nearest"}}}});
    const auto w = at(400, 450, 600, 700);
    const SampledSpectrum left = m.shadow_transmittance(1.0f, w, {0.25f, 0.5f});
    const SampledSpectrum right = m.shadow_transmittance(1.0f, w, {0.75f, 0.5f});
    const float ramp[4] = {0.2f, 0.3f, 0.6f, 0.8f};
    for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(left[i], 0.6f, 1e-4f);
        EXPECT_NEAR(right[i], ramp[i], 1e-4f);
    }
    // uv outside [0, 1] clamps (the map's default wrap); NaN uv stays finite.
    EXPECT_NEAR(m.shadow_transmittance(1.0f, w, {7.5f, -3.0f})[0], 0.2f, 1e-4f);
    EXPECT_TRUE(m.shadow_transmittance(1.0f, w, {NAN, NAN}).is_finite());
    EXPECT_NE(parse_error({{"type", "thin_glass"}, {"transmittance_map", {{"exr", "nope.exr"}}}}).find("not found"),
              std::string::npos);
}

// --- Reflectance textures ----------------------------------------------------------------------

TEST(MaterialTexture, RgbPngLookupAtKnownUvs) {
    // 2 x 2: top-left red-ish, top-right green-ish, bottom-left blue-ish, bottom-right grey.
    ImageF img(2, 2, 3);
    const float enc[4][3] = {{0.8f, 0.2f, 0.1f}, {0.2f, 0.7f, 0.3f}, {0.1f, 0.3f, 0.9f}, {0.5f, 0.5f, 0.5f}};
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) img.pixel(i % 2, i / 2)[c] = enc[i][c];
    io::write_png8(test::temp_dir() + "/tex.png", img);
    const Material m = parse({{"type", "diffuse"}, {"reflectance", {{"texture", "tex.png"}, {"filter", "nearest"}}}});
    const auto w = at(450, 530, 610, 680);
    const Vec2f centers[4] = {{0.25f, 0.75f}, {0.75f, 0.75f}, {0.25f, 0.25f}, {0.75f, 0.25f}};
    const Vec3f wo{0, 0, 1}, wi = direction(30, 0);
    for (int i = 0; i < 4; ++i) {
        float lin[3];
        for (int c = 0; c < 3; ++c)
            lin[c] = static_cast<float>(color::srgb_decode(std::lround(enc[i][c] * 255) / 255.0));
        const auto expect = color::rgb_reflectance(lin[0], lin[1], lin[2]).sample(w);
        const SampledSpectrum f = m.eval(wo, wi, w, centers[i]) * kPi;
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(f[j], expect[j], 2e-3f) << "texel " << i << " " << w.lambda[j];
        // Repeat wrap.
        const SampledSpectrum g = m.eval(wo, wi, w, {centers[i].x + 1.0f, centers[i].y - 2.0f}) * kPi;
        EXPECT_NEAR(g[0], f[0], 1e-6f);
    }
    // Red texel reflects more at 680 than at 450 nm, blue the opposite.
    const SampledSpectrum red = m.eval(wo, wi, w, centers[0]), blue = m.eval(wo, wi, w, centers[2]);
    EXPECT_GT(red[3], red[0]);
    EXPECT_GT(blue[0], blue[3]);
    // Bilinear: the image centre is the mean of the four texels.
    const Material mb = parse({{"type", "diffuse"}, {"reflectance", {{"texture", "tex.png"}, {"scale", 0.5}}}});
    double mean = 0;
    for (const Vec2f c : centers) mean += 0.25 * mb.eval(wo, wi, w, c)[1];
    EXPECT_NEAR(mb.eval(wo, wi, w, {0.5f, 0.5f})[1], mean, 1e-5);
    EXPECT_LE(mb.max_albedo(), 1.0f);
}

TEST(MaterialTexture, LinearEncodingOneChannelAndMirrorWrap) {
    // 4 x 1 texels, grey levels 0.2, 0.4, 0.6, 0.8 in R (G, B half of that).
    ImageF img(4, 1, 3);
    for (int x = 0; x < 4; ++x) {
        img.pixel(x, 0)[0] = 0.2f * (x + 1);
        img.pixel(x, 0)[1] = img.pixel(x, 0)[2] = 0.1f * (x + 1);
    }
    io::write_png8(test::temp_dir() + "/ramp.png", img);
    const auto w = at(450, 530, 610, 680);
    const Vec3f wo{0, 0, 1}, wi = direction(30, 0);
    auto texel_value = [](int x) { return std::lround(0.2f * (x + 1) * 255) / 255.0f; };
    // "channel": "r": the red value as data, flat over the wavelengths.
    const Material r = parse(
        {{"type", "diffuse"}, {"reflectance", {{"texture", "ramp.png"}, {"channel", "r"}, {"filter", "nearest"}}}});
    for (int x = 0; x < 4; ++x) {
        const SampledSpectrum f = r.eval(wo, wi, w, {(x + 0.5f) / 4, 0.5f}) * kPi;
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(f[j], texel_value(x), 1e-6f) << x << " " << j;
    }
    // Mirror: u in [1, 2) reads 2 - u (texel 3 at u = 1.125, texel 0 at u = 1.875); repeat reads u - 1.
    const Material mirror = parse(
        {{"type", "diffuse"},
         {"reflectance", {{"texture", "ramp.png"}, {"channel", "r"}, {"filter", "nearest"}, {"wrap", "mirror"}}}});
    EXPECT_NEAR(mirror.eval(wo, wi, w, {1.125f, 0.5f})[0] * kPi, texel_value(3), 1e-6f);
    EXPECT_NEAR(mirror.eval(wo, wi, w, {1.875f, 0.5f})[0] * kPi, texel_value(0), 1e-6f);
    EXPECT_NEAR(mirror.eval(wo, wi, w, {-0.125f, 0.5f})[0] * kPi, texel_value(0), 1e-6f);
    EXPECT_NEAR(r.eval(wo, wi, w, {1.125f, 0.5f})[0] * kPi, texel_value(0), 1e-6f);
    // Bilinear at the mirrored edge repeats the edge texel (no wrap-around to the other side).
    const Material mirror_bl =
        parse({{"type", "diffuse"}, {"reflectance", {{"texture", "ramp.png"}, {"channel", "r"}, {"wrap", "mirror"}}}});
    EXPECT_NEAR(mirror_bl.eval(wo, wi, w, {0.99f, 0.5f})[0] * kPi, texel_value(3), 1e-6f);
    // "encoding": "linear": the 8-bit values are the linear RGB (no sRGB decoding).
    const Material lin =
        parse({{"type", "diffuse"},
               {"reflectance", {{"texture", "ramp.png"}, {"encoding", "linear"}, {"filter", "nearest"}}}});
    const float lr = texel_value(1), lg = std::lround(0.2f * 255) / 255.0f;
    const auto expect = color::rgb_reflectance(lr, lg, lg).sample(w);
    const SampledSpectrum f = lin.eval(wo, wi, w, {0.375f, 0.5f}) * kPi;
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(f[j], expect[j], 2e-3f) << j;
    // Bad values: one line naming the key.
    EXPECT_NE(parse_error({{"type", "diffuse"}, {"reflectance", {{"texture", "ramp.png"}, {"channel", "x"}}}})
                  .find("/reflectance/channel"),
              std::string::npos);
    EXPECT_NE(parse_error({{"type", "diffuse"}, {"reflectance", {{"texture", "ramp.png"}, {"encoding", "gamma"}}}})
                  .find("/reflectance/encoding"),
              std::string::npos);
    EXPECT_NE(parse_error({{"type", "diffuse"}, {"reflectance", {{"texture", "ramp.png"}, {"wrap", "mirrored"}}}})
                  .find("(repeat, clamp, mirror)"),
              std::string::npos);
}

// A 1 x 2 spectral image of the bands 400 and 700 nm (top row 0.1 and 0.7, bottom row 0.5 and
// 0.5) written as `file` by `write`, the reflectance texture of a diffuse material: the texel
// spectra come back, interpolated between the bands (material_loader picks a spectral EXR and
// a Virtuelium .mhdri alike).
void expect_two_band_reflectance(const std::string& file,
                                 const std::function<void(const std::string&, const io::SpectralImage&)>& write) {
    io::SpectralImage im(1, 2, {400, 700});
    im.pixel(0, 0)[0] = 0.1f, im.pixel(0, 0)[1] = 0.7f;  // top
    im.pixel(0, 1)[0] = 0.5f, im.pixel(0, 1)[1] = 0.5f;  // bottom
    write(test::temp_dir() + "/" + file, im);
    const Material m = parse({{"type", "diffuse"}, {"reflectance", {{"texture", file}, {"filter", "nearest"}}}});
    const auto w = at(400, 550, 700, 700);
    const SampledSpectrum top = m.eval({0, 0, 1}, {0, 0, 1}, w, {0.5f, 0.9f}) * kPi;
    const SampledSpectrum bottom = m.eval({0, 0, 1}, {0, 0, 1}, w, {0.5f, 0.1f}) * kPi;
    EXPECT_NEAR(top[0], 0.1f, 1e-5f) << file;
    EXPECT_NEAR(top[1], 0.4f, 1e-5f) << file;
    EXPECT_NEAR(top[2], 0.7f, 1e-5f) << file;
    EXPECT_NEAR(bottom[1], 0.5f, 1e-5f) << file;
}

TEST(MaterialTexture, SpectralExrReflectance) {
    expect_two_band_reflectance(
        "refl.exr", [](const std::string& p, const io::SpectralImage& im) { io::write_spectral_exr(p, im); });
    // Above 1 after scale: an error.
    EXPECT_NE(
        parse_error({{"type", "diffuse"}, {"reflectance", {{"texture", "refl.exr"}, {"scale", 2}}}}).find("[0, 1]"),
        std::string::npos);
}

TEST(MaterialTexture, MhdriReflectance) {
    expect_two_band_reflectance("refl.mhdri",
                                [](const std::string& p, const io::SpectralImage& im) { io::write_mhdri(p, im); });
}

// --- Energy: no sample weight exceeds 1 ----------------------------------------------------------

TEST(MaterialEnergy, NoSampleWeightExceedsOne) {
    test::write_temp("pane.csv", "wavelength_nm,t\n360,0.6\n830,0.8\n");
    ImageF img(1, 1, 3);
    img.data = {1.0f, 1.0f, 1.0f};
    io::write_png8(test::temp_dir() + "/white.png", img);
    const std::vector<Json> specs = {
        {{"type", "diffuse"}, {"reflectance", 1.0}},
        {{"type", "diffuse"}, {"reflectance", {{"texture", "white.png"}}}},
        {{"type", "diffuse_transmission"}, {"reflectance", 0.45}, {"transmittance", 0.55}},
        {{"type", "thin_glass"}, {"transmittance", 0.9}, {"reflectance", 0.1}},
        {{"type", "thin_glass"}, {"material", "glass/BK7"}, {"thickness_mm", 0.001}},
        {{"type", "thin_glass"}, {"material", "glass/soda-lime"}, {"transmittance", "pane.csv"}},
        {{"type", "thin_glass"}, {"transmittance_map", {{"points", {{{"uv", {0.5, 0.5}}, {"spectrum", 1.0}}}}}}},
        {{"type", "conductor"}, {"eta", 0.05}, {"k", 8.0}},
        {{"type", "conductor"}, {"material", "silver"}, {"roughness", 0.4}},
        {{"type", "conductor"}, {"material", "aluminium"}, {"roughness", 1.0}},
        {{"type", "dielectric"}, {"material", "glass/BK7"}},
        {{"type", "dielectric"}, {"ior", 1.5}, {"roughness", 0.3}},
        {{"type", "dielectric"}, {"ior", 1.33}, {"roughness", 0.8}},
        {{"type", "pigment_layer"}, {"layers", {{{"K", 0}, {"S", 1e4}}}}},
        {{"type", "pigment_layer"},
         {"layers", {{{"K", 1e3}, {"S", 1e4}, {"thickness_m", 1e-5}}}},
         {"substrate", 1.0},
         {"surface_ior", 1.5}},
        {{"type", "layered"},
         {"layers", {{{"eta", 2.2}, {"k", 0.02}, {"thickness_m", 3e-7}}}},
         {"base", {{"type", "dielectric"}, {"ior", 1.52}}}},
        {{"type", "layered"},
         {"layers", {{{"ior", 1.5}, {"thickness_m", 1e-4}}, {{"ior", 2.4}, {"thickness_m", 1e-7}}}},
         {"base", {{"type", "conductor"}, {"material", "gold"}}}},
        {{"type", "layered"},
         {"layers", {{{"eta", 2.6}, {"k", 0.2}, {"thickness_m", 7e-8}}}},
         {"base", {{"type", "conductor"}, {"material", "iron"}}},
         {"roughness", 0.5}},
        // Not rough_diffuse: cosine sampling gives it weights rho (A + B sin(alpha) tan(beta)),
        // above 1 when wo and wi both graze; its mean stays below 1 (MaterialRoughDiffuse).
    };
    const auto w = at(420, 520, 620, 720);
    for (const Json& spec : specs) {
        const Material m = parse(spec);
        const bool dielectric = m.transmission_changes_medium();
        for (const bool front : {true, false}) {
            if (!front && !dielectric) continue;
            // Radiance crossing into a denser medium carries 1/eta^2 (weights <= 1); out of it
            // radiance is concentrated (eta^2 > 1), so the energy check uses importance there.
            const TransportMode mode = front ? TransportMode::kRadiance : TransportMode::kImportance;
            KeyedRng rng{KeyedRng::make_stream(11, front, 0)};
            float worst = 0;
            for (int i = 0; i < 20000; ++i) {
                const Vec3f wo = direction(89.0f * rng.next(), 360.0f * rng.next());
                const float ul = rng.next();
                const Vec2f u{rng.next(), rng.next()};
                const BsdfSample s = m.sample(wo, ul, u, w, {rng.next(), rng.next()}, front, mode);
                if (!s.valid()) continue;
                const SampledSpectrum weight = s.f * (std::fabs(s.wi.z) / s.pdf);
                ASSERT_TRUE(weight.is_finite()) << spec.dump();
                worst = std::max(worst, weight.max_value());
            }
            // A physical thin glass picks its lobe with max R and max T over the wavelengths;
            // with dispersion these peak at different wavelengths, so max R + max T may exceed 1
            // by a few 1e-3 for lossless glass (the weights are then that sum at most).
            const bool slab = std::string(m.type_name()) == "thin_glass" && !spec.contains("reflectance");
            // "layered" picks its lobe the same way; an iridescent film's R and T peak at
            // different wavelengths by design (here max R + max T = 1.07 at most).
            const bool film = std::string(m.type_name()) == "layered";
            EXPECT_LE(worst, 1.0f + (film ? 8e-2f : slab ? 6e-3f : 2e-3f)) << spec.dump() << " front=" << front;
        }
    }
}

// --- The registry (scene/materials/registry.h) ------------------------------------------------

TEST(MaterialRegistry, EveryTypeParsesUnderItsOwnName) {
    // The least each type needs; a new type must add its line here.
    const std::map<std::string, Json> minimal = {
        {"diffuse", {{"type", "diffuse"}}},
        {"thin_glass", {{"type", "thin_glass"}}},
        {"conductor", {{"type", "conductor"}, {"material", "gold"}}},
        {"dielectric", {{"type", "dielectric"}, {"ior", 1.5}}},
        {"rough_diffuse", {{"type", "rough_diffuse"}}},
        {"pigment_layer", {{"type", "pigment_layer"}, {"layers", {{{"K", 1e3}, {"S", 1e4}}}}}},
        {"varnished_diffuse", {{"type", "varnished_diffuse"}}},
        {"blend",
         {{"type", "blend"}, {"a", {{"type", "diffuse"}}}, {"b", {{"type", "conductor"}, {"material", "gold"}}}}},
        {"mix",
         {{"type", "mix"},
          {"components",
           {{{"material", {{"type", "diffuse"}}}, {"weight", 0.5}},
            {{"material", {{"type", "conductor"}, {"material", "gold"}}}, {"weight", 0.5}}}}}},
        {"anisotropic_conductor", {{"type", "anisotropic_conductor"}, {"material", "gold"}}},
        {"diffuse_transmission", {{"type", "diffuse_transmission"}}},
        {"alloy",
         {{"type", "alloy"},
          {"metals", {{{"material", "gold"}, {"fraction", 0.5}}, {{"material", "silver"}, {"fraction", 0.5}}}}}},
        {"layered",
         {{"type", "layered"},
          {"layers", {{{"ior", 1.38}, {"thickness_m", 1e-7}}}},
          {"base", {{"type", "dielectric"}, {"ior", 1.5}}}}},
    };
    std::string listed;
    for (const materials::Type& t : materials::types()) {
        const auto it = minimal.find(t.name);
        ASSERT_NE(it, minimal.end()) << "no minimal example of material type '" << t.name << "' in this test";
        EXPECT_STREQ(parse(it->second).type_name(), t.name);
        EXPECT_EQ(materials::find_type(t.name), &t);
        listed += (listed.empty() ? "" : ", ") + std::string(t.name);
    }
    EXPECT_EQ(materials::types().size(), minimal.size());
    EXPECT_EQ(materials::find_type("no_such_type"), nullptr);
    // The unknown-type message lists every registered type.
    const std::string e = parse_error({{"type", "rough_difuse"}});
    EXPECT_NE(e.find("/materials/m/type"), std::string::npos) << e;
    EXPECT_NE(e.find("did you mean 'rough_diffuse'"), std::string::npos) << e;
    EXPECT_NE(e.find("(" + listed + ")"), std::string::npos) << e;
    // No "type": diffuse, as before.
    EXPECT_STREQ(parse(Json::object()).type_name(), "diffuse");
}

// --- Oren-Nayar rough diffuse (scene/materials/rough_diffuse.cpp) -------------------------------

namespace {

// Oren & Nayar 1994's A for sigma in degrees.
double oren_nayar_a(double sigma_deg) {
    const double s = sigma_deg * kPi / 180.0, s2 = s * s;
    return 1.0 - 0.5 * s2 / (s2 + 0.33);
}

// The directional albedo integral of f cos over the hemisphere at lane 0, by the midpoint rule
// in (cos theta, phi) (independent of the sampler).
double albedo_quadrature(const Material& m, Vec3f wo, const SampledWavelengths& w, int n = 256) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        const double z = (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
        for (int j = 0; j < 2 * n; ++j) {
            const double phi = 2.0 * kPi * (j + 0.5) / (2 * n);
            const Vec3f wi{float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
            sum += m.eval(wo, wi, w)[0] * z;
        }
    }
    return sum * (1.0 / n) * (2.0 * kPi / (2 * n));
}

}  // namespace

TEST(MaterialRoughDiffuse, SigmaZeroIsLambertExactly) {
    const Material on = parse({{"type", "rough_diffuse"}, {"reflectance", 0.7}, {"sigma_deg", 0}});
    const Material lambert = parse({{"type", "diffuse"}, {"reflectance", 0.7}});
    const auto w = at(430, 520, 610, 700);
    KeyedRng rng{KeyedRng::make_stream(21, 0, 0)};
    for (int i = 0; i < 2000; ++i) {
        // Both hemispheres for wo and wi (below the horizon both are black).
        const Vec3f wo = direction(180.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(180.0f * rng.next(), 360.0f * rng.next());
        const SampledSpectrum a = on.eval(wo, wi, w), b = lambert.eval(wo, wi, w);
        for (int k = 0; k < 4; ++k) EXPECT_EQ(a[k], b[k]);
        EXPECT_EQ(on.pdf(wo, wi, w), lambert.pdf(wo, wi, w));
        const float ul = rng.next();
        const Vec2f u{rng.next(), rng.next()};
        const BsdfSample sa = on.sample(wo, ul, u, w), sb = lambert.sample(wo, ul, u, w);
        EXPECT_EQ(sa.wi, sb.wi);
        EXPECT_EQ(sa.pdf, sb.pdf);
        EXPECT_EQ(sa.flags, sb.flags);
        for (int k = 0; k < 4; ++k) EXPECT_EQ(sa.f[k], sb.f[k]);
    }
}

TEST(MaterialRoughDiffuse, Reciprocal) {
    const Material m = parse({{"type", "rough_diffuse"}, {"reflectance", 0.8}, {"sigma_deg", 35}});
    const auto w = at(550);
    KeyedRng rng{KeyedRng::make_stream(22, 0, 0)};
    for (int i = 0; i < 2000; ++i) {
        const Vec3f wo = direction(89.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(89.0f * rng.next(), 360.0f * rng.next());
        const float a = m.eval(wo, wi, w)[0], b = m.eval(wi, wo, w)[0];
        EXPECT_NEAR(a, b, 1e-6f * std::max(a, b)) << i;
        EXPECT_GT(a, 0.0f);
    }
    // Backscatter is brighter than forward scatter at equal angles (the model's point).
    const Vec3f wo = direction(60, 0);
    EXPECT_GT(m.eval(wo, direction(60, 0), w)[0], m.eval(wo, direction(60, 180), w)[0]);
}

TEST(MaterialRoughDiffuse, WhiteFurnaceLosesTheKnownEnergy) {
    const auto w = at(550);
    for (const double sigma : {10.0, 20.0, 45.0, 90.0}) {
        const Material m = parse({{"type", "rough_diffuse"}, {"reflectance", 1.0}, {"sigma_deg", sigma}});
        // Normal incidence: theta_o = 0 so beta = 0 and f = A / pi: the albedo is A exactly.
        EXPECT_NEAR(albedo_quadrature(m, {0, 0, 1}, w), oren_nayar_a(sigma), 1e-4) << sigma;
        double previous = 0.0;
        for (const float theta : {0.0f, 30.0f, 60.0f, 80.0f, 89.0f}) {
            const Vec3f wo = direction(theta, 40);
            const double quad = albedo_quadrature(m, wo, w);
            // At most 1, except the qualitative model's small gain for small sigma towards
            // grazing wo (1.014 at sigma = 10 deg, theta = 89 deg; docs/materials.md).
            EXPECT_LE(quad, theta <= 60 ? 1.0 : 1.015) << "sigma " << sigma << " theta " << theta;
            EXPECT_GE(quad, previous - 1e-4) << "the albedo grows towards grazing";
            previous = quad;
            // The sampler's estimate of the same integral (cosine sampling: weight f pi).
            double mc = 0.0;
            const int n = 100000;
            for (int i = 0; i < n; ++i) {
                KeyedRng rng{KeyedRng::make_stream(23, static_cast<uint64_t>(i), 0)};
                const float ul = rng.next();
                const Vec2f u{rng.next(), rng.next()};
                const BsdfSample s = m.sample(wo, ul, u, w);
                if (s.valid()) mc += s.f[0] * s.wi.z / s.pdf;
            }
            EXPECT_NEAR(mc / n, quad, 5e-3) << "sigma " << sigma << " theta " << theta;
        }
    }
    {  // That gain, so that a change of the model shows here.
        const Material m = parse({{"type", "rough_diffuse"}, {"reflectance", 1.0}, {"sigma_deg", 10}});
        EXPECT_NEAR(albedo_quadrature(m, direction(89, 0), w, 512), 1.014, 2e-3);
        EXPECT_LE(m.max_albedo(), 1.015f);
        EXPECT_GE(m.max_albedo(), 1.014f);
    }
    // The loss grows with sigma: A(90 deg) = 0.559.
    const Material rough = parse({{"type", "rough_diffuse"}, {"reflectance", 1.0}, {"sigma_deg", 90}});
    EXPECT_NEAR(albedo_quadrature(rough, {0, 0, 1}, w), 0.559, 1e-3);
}

TEST(MaterialRoughDiffuse, SamplingMatchesPdfChi2) {
    const Material m = parse({{"type", "rough_diffuse"}, {"reflectance", 0.6}, {"sigma_deg", 40}});
    const auto w = at(550);
    for (const float theta : {25.0f, 75.0f}) {
        const Vec3f wo = direction(theta, 120);
        const auto r = chi2_material(m, wo, w, 24);
        EXPECT_TRUE(r.passed) << "theta " << theta << ": " << r.to_string();
        for (int i = 0; i < 100; ++i) {
            const BsdfSample s = m.sample(wo, 0.5f, {(i + 0.5f) / 100, (i * 37 % 100 + 0.5f) / 100}, w);
            ASSERT_TRUE(s.valid());
            EXPECT_EQ(s.f[0], m.eval(wo, s.wi, w)[0]);
            EXPECT_EQ(s.pdf, m.pdf(wo, s.wi, w));
        }
    }
}

TEST(MaterialRoughDiffuse, ParseErrorsAndTexture) {
    std::string e = parse_error({{"type", "rough_diffuse"}, {"sigma_deg", 95}});
    EXPECT_NE(e.find("/materials/m/sigma_deg"), std::string::npos) << e;
    EXPECT_NE(e.find("outside [0, 90]"), std::string::npos) << e;
    e = parse_error({{"type", "rough_diffuse"}, {"sigma_dg", 20}});
    EXPECT_NE(e.find("sigma_deg"), std::string::npos) << "unknown key suggests: " << e;
    e = parse_error({{"type", "rough_diffuse"}, {"reflectance", 1.5}});
    EXPECT_NE(e.find("/materials/m/reflectance"), std::string::npos) << e;
    // A reflectance texture, as for "diffuse".
    ImageF img(1, 1, 3);
    img.data = {0.5f, 0.5f, 0.5f};
    io::write_png8(test::temp_dir() + "/grey.png", img);
    const Material t = parse({{"type", "rough_diffuse"}, {"reflectance", {{"texture", "grey.png"}}}, {"sigma_deg", 0}});
    const Material d = parse({{"type", "diffuse"}, {"reflectance", {{"texture", "grey.png"}}}});
    const auto w = at(550);
    EXPECT_EQ(t.eval({0, 0, 1}, direction(30, 0), w, {0.5f, 0.5f})[0],
              d.eval({0, 0, 1}, direction(30, 0), w, {0.5f, 0.5f})[0]);
    EXPECT_FLOAT_EQ(t.max_albedo(), d.max_albedo());
}

namespace {
// The parse of j fails with one line naming `where` (a JSON pointer) and containing `what`.
void expect_parse_error(const Json& j, const char* where, const char* what) {
    const std::string e = parse_error(j);
    EXPECT_NE(e.find(where), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
}
}  // namespace

// --- Kubelka-Munk paint layers (scene/materials/pigment_layer.cpp) ------------------------------

TEST(MaterialPigmentLayer, LayerOverBlackAndWhiteIsKubelka) {
    const auto w = at(430, 520, 610, 700);
    test::write_temp("km_k.csv", "wavelength_nm,K\n400,5000\n700,2000\n");
    for (const double rg : {0.0, 1.0, 0.3}) {
        const Material m = parse({{"type", "pigment_layer"},
                                  {"layers", {{{"K", "km_k.csv"}, {"S", 1.2e4}, {"thickness_m", 3e-5}}}},
                                  {"substrate", rg}});
        const SampledSpectrum f = m.eval({0, 0, 1}, direction(40, 10), w);
        for (int i = 0; i < 4; ++i) {
            const double k = 5000 + (2000 - 5000) * (w.lambda[i] - 400) / 300;
            EXPECT_NEAR(f[i] * kPi, optics::km_layer_reflectance(k, 1.2e4, 3e-5, rg), 1e-6) << rg << " " << i;
        }
    }
    // Opaque: R_inf = 1 + K/S - sqrt((K/S)^2 + 2 K/S) whatever the substrate.
    const Material opaque =
        parse({{"type", "pigment_layer"}, {"layers", {{{"K", 3e3}, {"S", 1e4}}}}, {"substrate", 1}});
    const double q = 0.3;
    EXPECT_NEAR(opaque.eval({0, 0, 1}, {0, 0, 1}, w)[0] * kPi, 1 + q - std::sqrt(q * q + 2 * q), 1e-6);
    EXPECT_NEAR(opaque.max_albedo(), 1 + q - std::sqrt(q * q + 2 * q), 1e-6);
    // Below the horizon: black (one-sided, as "diffuse").
    EXPECT_TRUE(opaque.eval({0, 0, 1}, direction(100, 0), w).is_black());
}

TEST(MaterialPigmentLayer, MixturesLayersAndSaunderson) {
    const auto w = at(550);
    // A mixture by concentration is the layer of the summed K and S.
    const Material mix = parse(
        {{"type", "pigment_layer"},
         {"layers",
          {{{"pigments",
             {{{"K", 8e3}, {"S", 2e3}, {"concentration", 0.25}}, {{"K", 1e2}, {"S", 3e4}, {"concentration", 0.75}}}},
            {"thickness_m", 2e-5}}}},
         {"substrate", 0.6}});
    const double k = 0.25 * 8e3 + 0.75 * 1e2, s = 0.25 * 2e3 + 0.75 * 3e4;
    EXPECT_NEAR(mix.eval({0, 0, 1}, {0, 0, 1}, w)[0] * kPi, optics::km_layer_reflectance(k, s, 2e-5, 0.6), 1e-6);
    // Two layers: the outer over (the inner over the substrate).
    const Material two = parse(
        {{"type", "pigment_layer"},
         {"layers", {{{"K", 8e3}, {"S", 2e3}, {"thickness_m", 1e-5}}, {{"K", 1e2}, {"S", 3e4}, {"thickness_m", 4e-5}}}},
         {"substrate", 0.6},
         {"surface_ior", 1.5}});
    const double inner = optics::km_layer_reflectance(1e2, 3e4, 4e-5, 0.6);
    const double r =
        optics::saunderson(optics::km_layer_reflectance(8e3, 2e3, 1e-5, inner), optics::saunderson_from_ior(1.5));
    EXPECT_NEAR(two.eval({0, 0, 1}, {0, 0, 1}, w)[0] * kPi, r, 1e-6);
    const Material explicit_k = parse({{"type", "pigment_layer"},
                                       {"layers", {{{"K", 8e3}, {"S", 2e3}}}},
                                       {"saunderson_k1", 0.05},
                                       {"saunderson_k2", 0.6}});
    EXPECT_NEAR(explicit_k.eval({0, 0, 1}, {0, 0, 1}, w)[0] * kPi,
                optics::saunderson(optics::km_r_infinity(8e3, 2e3), {0.05, 0.6}), 1e-6);
}

TEST(MaterialPigmentLayer, FurnaceAndSampling) {
    // The albedo is R at every incidence, and with white paint (K = 0) over white it is 1.
    const auto w = at(550);
    const Material white = parse(
        {{"type", "pigment_layer"}, {"layers", {{{"K", 0}, {"S", 1e4}, {"thickness_m", 1e-4}}}}, {"substrate", 1.0}});
    for (const float theta : {0.0f, 45.0f, 85.0f})
        EXPECT_NEAR(albedo_quadrature(white, direction(theta, 0), w), 1.0, 1e-4);
    const Material m = parse(
        {{"type", "pigment_layer"}, {"layers", {{{"K", 3e3}, {"S", 1e4}, {"thickness_m", 5e-5}}}}, {"substrate", 0.8}});
    const auto r = chi2_material(m, direction(50, 20), w, 41);
    EXPECT_TRUE(r.passed) << r.to_string();
    for (int i = 0; i < 50; ++i) {
        const BsdfSample s = m.sample(direction(50, 20), 0.5f, {(i + 0.5f) / 50, (i * 17 % 50 + 0.5f) / 50}, w);
        ASSERT_TRUE(s.valid());
        EXPECT_EQ(s.f[0], m.eval(direction(50, 20), s.wi, w)[0]);
        EXPECT_EQ(s.pdf, m.pdf(direction(50, 20), s.wi, w));
        EXPECT_NEAR(m.eval(direction(50, 20), s.wi, w)[0], m.eval(s.wi, direction(50, 20), w)[0], 0.0f);
    }
}

TEST(MaterialPigmentLayer, ParseErrors) {
    expect_parse_error({{"type", "pigment_layer"}}, "/materials/m", "missing required key 'layers'");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", Json::array()}}, "/materials/m/layers", "non-empty");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {1}}}, "/materials/m/layers/0", "expected a layer object");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {{{"pigments", {2}}}}}}, "/materials/m/layers/0/pigments/0",
                       "expected a pigment object");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {{{"K", -1}, {"S", 1}}}}}, "/materials/m/layers/0/K",
                       ">= 0");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {{{"K", 1}}}}}, "/materials/m/layers/0",
                       "missing required key 'S'");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {{{"K", 1}, {"S", 1}, {"thickness_m", 0}}}}},
                       "/materials/m/layers/0/thickness_m", "> 0");
    expect_parse_error(
        {{"type", "pigment_layer"}, {"layers", {{{"K", 1}, {"S", 1}}, {{"K", 1}, {"S", 1}, {"thickness_m", 1e-5}}}}},
        "/materials/m/layers/0/thickness_m", "only the last layer");
    expect_parse_error(
        {{"type", "pigment_layer"},
         {"layers",
          {{{"pigments",
             {{{"K", 1}, {"S", 1}, {"concentration", 0.7}}, {{"K", 1}, {"S", 1}, {"concentration", 0.7}}}}}}}},
        "/materials/m/layers/0/pigments", "sum to 1.4");
    expect_parse_error(
        {{"type", "pigment_layer"}, {"layers", {{{"pigments", {{{"K", 1}, {"S", 1}, {"concentraton", 0.7}}}}}}}},
        "/materials/m/layers/0/pigments/0", "concentration");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {{{"K", 1}, {"S", 1}}}}, {"substrate", 1.5}},
                       "/materials/m/substrate", "");
    expect_parse_error(
        {{"type", "pigment_layer"}, {"layers", {{{"K", 1}, {"S", 1}}}}, {"surface_ior", 1.5}, {"saunderson_k1", 0.1}},
        "/materials/m/surface_ior", "either");
    expect_parse_error({{"type", "pigment_layer"}, {"layers", {{{"K", "no_such.csv"}, {"S", 1}}}}},
                       "/materials/m/layers/0/K", "not found");
}

// --- Thin films over a base (scene/materials/layered.cpp) -------------------------------------

namespace {
// The delta lobes' weights f |cos| / pdf at wo, with u_lobe choosing reflection (0) or
// transmission (1 - 1e-7): {reflection weight, transmission weight} at lane 0, and their pdfs.
struct DeltaLobes {
    BsdfSample r, t;
};
DeltaLobes delta_lobes(const Material& m, Vec3f wo, const SampledWavelengths& w, bool front = true,
                       TransportMode mode = TransportMode::kImportance) {
    return {m.sample(wo, 0.0f, {0.5f, 0.5f}, w, {}, front, mode),
            m.sample(wo, 1.0f - 1e-7f, {0.5f, 0.5f}, w, {}, front, mode)};
}
float weight(const BsdfSample& s, int lane = 0) { return s.valid() ? s.f[lane] * std::fabs(s.wi.z) / s.pdf : 0.0f; }
}  // namespace

TEST(MaterialLayered, QuarterWaveCoatingOnGlass) {
    // MgF2 a quarter wave thick at 550 nm on n = 1.52: R = ((n0 n2 - n1^2) / (n0 n2 + n1^2))^2.
    const Material m = parse({{"type", "layered"},
                              {"layers", {{{"ior", 1.38}, {"thickness_m", 550e-9 / (4 * 1.38)}}}},
                              {"base", {{"type", "dielectric"}, {"ior", 1.52}}}});
    EXPECT_TRUE(m.is_specular());
    EXPECT_TRUE(m.transmission_changes_medium());
    const auto w = at(550);
    const DeltaLobes d = delta_lobes(m, {0, 0, 1}, w);
    ASSERT_TRUE(d.r.valid());
    ASSERT_TRUE(d.t.valid());
    const double expect = std::pow((1.52 - 1.38 * 1.38) / (1.52 + 1.38 * 1.38), 2);
    EXPECT_NEAR(d.r.pdf, expect, 1e-6);  // the lobe is chosen with probability R / (R + T)
    EXPECT_NEAR(weight(d.r) * d.r.pdf, expect, 1e-6);
    EXPECT_NEAR(weight(d.t) * d.t.pdf, 1 - expect, 1e-6);
    EXPECT_FALSE(d.r.is_transmission());
    EXPECT_TRUE(d.t.is_transmission());
    EXPECT_NEAR(d.t.wi.z, -1.0f, 1e-6f);
    // Radiance entering the glass is divided by eta^2.
    const DeltaLobes dr = delta_lobes(m, {0, 0, 1}, w, true, TransportMode::kRadiance);
    EXPECT_NEAR(weight(dr.t) * dr.t.pdf, (1 - expect) / (1.52f * 1.52f), 1e-6);
    EXPECT_NEAR(dr.t.eta, 1.52f, 1e-6f);
}

TEST(MaterialLayered, ObliqueFilmMatchesTheStackAndCrossesBothWays) {
    // A 180 nm corrosion-like film (n = 1.6 + 0.01i) on window glass, at 40 deg, 4 wavelengths.
    const Material m = parse({{"type", "layered"},
                              {"layers", {{{"eta", 1.6}, {"k", 0.01}, {"thickness_m", 180e-9}}}},
                              {"base", {{"type", "dielectric"}, {"ior", 1.52}}}});
    const auto w = at(420, 510, 600, 690);
    const Vec3f wo = direction(40, 30);
    const DeltaLobes d = delta_lobes(m, wo, w);
    const optics::FilmLayer film{{1.6, 0.01}, 180e-9, true};
    for (int i = 0; i < 4; ++i) {
        const optics::StackRT rt = optics::film_stack_rt(wo.z, 1.0, {&film, 1}, 1.52, w.lambda[i]);
        EXPECT_NEAR(d.r.f[i] * wo.z, rt.r(), 1e-5) << i;
        EXPECT_NEAR(d.t.f[i] * std::fabs(d.t.wi.z), rt.t(), 1e-5) << i;
        EXPECT_LT(rt.r() + rt.t(), 1.0);  // the film absorbs
    }
    // The reflectance oscillates with wavelength (interference): not one flat value.
    EXPECT_GT(std::fabs(d.r.f[0] - d.r.f[2]), 0.1f * d.r.f[0]);
    // Snell: sin(theta_t) = sin(40 deg) / 1.52.
    EXPECT_NEAR(std::sqrt(1 - d.t.wi.z * d.t.wi.z), std::sin(degrees_to_radians(40)) / 1.52f, 1e-5f);
    // From inside the glass along the refracted ray: the same transmittance back (reciprocity of
    // T for the reversed stack), into the mirrored direction of wo.
    const Vec3f inside{-d.t.wi.x, -d.t.wi.y, -d.t.wi.z};
    const DeltaLobes back = delta_lobes(m, inside, w, false);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back.t.f[i] * std::fabs(back.t.wi.z), d.t.f[i] * std::fabs(d.t.wi.z), 1e-5);
    EXPECT_NEAR(back.t.wi.z, -wo.z, 1e-5f);
    // Beyond the critical angle inside the glass: all reflected.
    const DeltaLobes tir = delta_lobes(m, direction(50, 0), w, false);
    EXPECT_NEAR(tir.r.pdf, 1.0f, 1e-6f);
    EXPECT_FALSE(tir.t.is_transmission());
}

TEST(MaterialLayered, FilmOnMetalAndIncoherentVarnish) {
    const auto w = at(450, 550, 650, 700);
    // No layer: the conductor's Fresnel reflectance.
    const Material bare = parse({{"type", "layered"},
                                 {"layers", {{{"ior", 1.0}, {"thickness_m", 1e-7}}}},
                                 {"base", {{"type", "conductor"}, {"material", "gold"}}}});
    const Material gold = parse({{"type", "conductor"}, {"material", "gold"}});
    EXPECT_FALSE(bare.transmission_changes_medium());
    const Vec3f wo = direction(30, 0);
    const BsdfSample a = bare.sample(wo, 0.3f, {0.5f, 0.5f}, w), b = gold.sample(wo, 0.3f, {0.5f, 0.5f}, w);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(a.f[i] * a.pdf, b.f[i] * b.pdf, 1e-5f) << i;
    // A 2 mm varnish is thick: incoherent by default, and equal to coherent: false.
    const Json varnish = {{"ior", 1.5}, {"thickness_m", 2e-3}};
    Json incoherent = varnish;
    incoherent["coherent"] = false;
    const Material v1 =
        parse({{"type", "layered"}, {"layers", {varnish}}, {"base", {{"type", "conductor"}, {"material", "gold"}}}});
    const Material v2 =
        parse({{"type", "layered"}, {"layers", {incoherent}}, {"base", {{"type", "conductor"}, {"material", "gold"}}}});
    const BsdfSample s1 = v1.sample(wo, 0.3f, {}, w), s2 = v2.sample(wo, 0.3f, {}, w);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(s1.f[i], s2.f[i]);
    // A quarter-wave stack of (HL)^4 H is a mirror at its design wavelength.
    Json stack = Json::array();
    for (int i = 0; i < 9; ++i) {
        const double n = i % 2 ? 1.38 : 2.35;
        stack.push_back({{"ior", n}, {"thickness_m", 550e-9 / (4 * n)}});
    }
    const Material mirror =
        parse({{"type", "layered"}, {"layers", stack}, {"base", {{"type", "dielectric"}, {"ior", 1.52}}}});
    const double y = std::pow(2.35 / 1.38, 8) * 2.35 * 2.35 / 1.52;
    const DeltaLobes d = delta_lobes(mirror, {0, 0, 1}, at(550));
    EXPECT_NEAR(d.r.pdf, std::pow((1 - y) / (1 + y), 2), 1e-5);
}

TEST(MaterialLayered, ParseErrors) {
    const Json base = {{"type", "dielectric"}, {"ior", 1.5}};
    expect_parse_error({{"type", "layered"}, {"base", base}}, "/materials/m", "layers");
    expect_parse_error({{"type", "layered"}, {"layers", {{{"ior", 1.4}}}}, {"base", base}},
                       "/materials/m/layers/0/thickness_m", "> 0");
    expect_parse_error({{"type", "layered"}, {"layers", {{{"thickness_m", 1e-7}}}}, {"base", base}},
                       "/materials/m/layers/0", "exactly one");
    expect_parse_error(
        {{"type", "layered"}, {"layers", {{{"ior", 1.4}, {"eta", 1.2}, {"thickness_m", 1e-7}}}}, {"base", base}},
        "/materials/m/layers/0", "exactly one");
    expect_parse_error({{"type", "layered"},
                        {"layers", {{{"ior", 1.4}, {"thickness_m", 1e-7}}}},
                        {"base", {{"type", "glass"}, {"ior", 1.5}}}},
                       "/materials/m/base/type", "conductor, dielectric");
    expect_parse_error({{"type", "layered"},
                        {"layers", {{{"ior", 1.4}, {"thickness_m", 1e-7}}}},
                        {"base", {{"type", "conductor"}, {"ior", 1.5}}}},
                       "/materials/m/base", "");
    expect_parse_error(
        {{"type", "layered"}, {"layers", {{{"ior", 1.4}, {"thickness_m", 1e-7}, {"coherant", true}}}}, {"base", base}},
        "/materials/m/layers/0", "coherent");
    Json many = Json::array();
    for (int i = 0; i < 33; ++i) many.push_back({{"ior", 1.4}, {"thickness_m", 1e-7}});
    expect_parse_error({{"type", "layered"}, {"layers", many}, {"base", base}}, "/materials/m/layers/32", "at most 32");
}

// --- Varnished diffuse (scene/materials/varnished_diffuse.cpp) ---------------------------------

namespace {
// The directional albedo at lane 0: the diffuse integral by quadrature plus, for a delta lobe,
// its weight (smooth coats), or the sampler's mean weight (rough coats: their peak defeats a
// fixed quadrature).
double varnish_albedo(const Material& m, Vec3f wo, const SampledWavelengths& w, bool smooth) {
    if (smooth) {
        const BsdfSample s = m.sample(wo, 0.0f, {0.5f, 0.5f}, w);  // u_lobe 0: the mirror
        EXPECT_TRUE(s.is_specular());
        return albedo_quadrature(m, wo, w, 512) + s.f[0] * s.wi.z;
    }
    double sum = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        KeyedRng rng{KeyedRng::make_stream(51, static_cast<uint64_t>(i), 0)};
        const float ul = rng.next();
        const Vec2f u{rng.next(), rng.next()};
        const BsdfSample s = m.sample(wo, ul, u, w);
        if (s.valid()) sum += s.f[0] * s.wi.z / s.pdf;
    }
    return sum / n;
}
}  // namespace

TEST(MaterialVarnishedDiffuse, WhiteFurnaceAndKnownAlbedo) {
    const auto w = at(550);
    for (const double roughness : {0.0, 0.3, 0.7}) {
        const bool smooth = roughness == 0.0;
        const Material white = parse({{"type", "varnished_diffuse"}, {"reflectance", 1.0}, {"roughness", roughness}});
        for (const float theta : {0.0f, 40.0f, 75.0f}) {
            // rho = 1: all light comes back (the coupling conserves energy exactly).
            EXPECT_NEAR(varnish_albedo(white, direction(theta, 30), w, smooth), 1.0, smooth ? 2e-3 : 6e-3)
                << roughness << " " << theta;
        }
        EXPECT_LE(white.max_albedo(), 1.0f + 1e-5f);
    }
    // Smooth, rho = 0.5, normal incidence: F + (1 - F) rho (1 - r_i) / (1 - rho r_i), F = 0.04,
    // r_i = 0.596 (n = 1.5).
    const Material grey = parse({{"type", "varnished_diffuse"}, {"reflectance", 0.5}});
    const double ri = optics::saunderson_from_ior(1.5).k2;
    EXPECT_NEAR(varnish_albedo(grey, {0, 0, 1}, w, true), 0.04 + 0.96 * 0.5 * (1 - ri) / (1 - 0.5 * ri), 2e-3);
    // rho = 0: only the coat's Fresnel reflection.
    const Material black = parse({{"type", "varnished_diffuse"}, {"reflectance", 0.0}, {"ior", 1.6}});
    EXPECT_NEAR(varnish_albedo(black, direction(60, 0), w, true), optics::fr_dielectric(0.5f, 1.6f), 1e-5);
    // The smooth body lobe is (1 - F_i)(1 - F_o) rho / (pi n^2 (1 - rho r_i)) (Weidlich & Wilkie).
    const float fi = optics::fr_dielectric(direction(30, 0).z, 1.5f),
                fo = optics::fr_dielectric(direction(70, 0).z, 1.5f);
    EXPECT_NEAR(grey.eval(direction(70, 0), direction(30, 90), w)[0],
                (1 - fi) * (1 - fo) * 0.5 / (kPi * 2.25 * (1 - 0.5 * ri)), 2e-4);
}

TEST(MaterialVarnishedDiffuse, ReciprocalAndSamplingMatchesPdfChi2) {
    const auto w = at(550);
    for (const double roughness : {0.0, 0.4}) {
        const Material m =
            parse({{"type", "varnished_diffuse"}, {"reflectance", 0.6}, {"roughness", roughness}, {"ior", 1.55}});
        KeyedRng rng{KeyedRng::make_stream(52, 0, 0)};
        for (int i = 0; i < 1000; ++i) {
            const Vec3f wo = direction(89.0f * rng.next(), 360.0f * rng.next());
            const Vec3f wi = direction(89.0f * rng.next(), 360.0f * rng.next());
            const float a = m.eval(wo, wi, w)[0], b = m.eval(wi, wo, w)[0];
            EXPECT_NEAR(a, b, 1e-4f * std::max(a, b)) << roughness << " " << i;
        }
        for (const float theta : {20.0f, 70.0f}) {
            const Vec3f wo = direction(theta, 60);
            // Only the non-delta samples against pdf (a smooth coat's mirror has pdf = its lobe
            // probability and is not a density).
            test::Chi2Options opt;
            opt.samples = 200000;
            const auto r = test::chi2_sphere_test(
                [&](int64_t i, Vec3f* wi) {
                    KeyedRng g{KeyedRng::make_stream(53, static_cast<uint64_t>(i), 0)};
                    const float ul = g.next();
                    const Vec2f u{g.next(), g.next()};
                    const BsdfSample s = m.sample(wo, ul, u, w);
                    if (!(s.pdf > 0) || s.is_specular()) return false;
                    *wi = s.wi;
                    return true;
                },
                [&](Vec3f wi) { return static_cast<double>(m.pdf(wo, wi, w)); }, opt);
            EXPECT_TRUE(r.passed) << roughness << " theta " << theta << ": " << r.to_string();
            for (int i = 0; i < 100; ++i) {
                const BsdfSample s =
                    m.sample(wo, (i + 0.5f) / 100, {(i * 37 % 100 + 0.5f) / 100, (i * 61 % 100 + 0.5f) / 100}, w);
                if (!s.valid() || s.is_specular()) continue;
                EXPECT_NEAR(s.pdf, m.pdf(wo, s.wi, w), 1e-4f * s.pdf);
                EXPECT_NEAR(s.f[0], m.eval(wo, s.wi, w)[0], 1e-4f * s.f[0]);
            }
        }
    }
}

TEST(MaterialVarnishedDiffuse, ParseErrors) {
    std::string e = parse_error({{"type", "varnished_diffuse"}, {"ior", 1.0}});
    EXPECT_NE(e.find("/materials/m/ior"), std::string::npos) << e;
    EXPECT_NE(e.find("> 1"), std::string::npos) << e;
    e = parse_error({{"type", "varnished_diffuse"}, {"roughness", 2}});
    EXPECT_NE(e.find("/materials/m/roughness"), std::string::npos) << e;
    e = parse_error({{"type", "varnished_diffuse"}, {"reflectance", -0.1}});
    EXPECT_NE(e.find("/materials/m/reflectance"), std::string::npos) << e;
}

// --- Anisotropic metals and alloys (anisotropic_conductor.cpp, alloy.cpp) ----------------------

TEST(MaterialAnisotropicConductor, IsotropicIsConductorAndAxesRotate) {
    const auto w = at(450, 550, 650, 750);
    const Material iso = parse({{"type", "anisotropic_conductor"}, {"material", "copper"}, {"alpha_x", 0.09}});
    const Material ref = parse({{"type", "conductor"}, {"material", "copper"}, {"roughness", 0.3}});
    const Material xy =
        parse({{"type", "anisotropic_conductor"}, {"material", "copper"}, {"alpha_x", 0.05}, {"alpha_y", 0.4}});
    const Material yx = parse({{"type", "anisotropic_conductor"},
                               {"material", "copper"},
                               {"alpha_x", 0.4},
                               {"alpha_y", 0.05},
                               {"rotation_deg", 90}});
    const Material ward = parse(
        {{"type", "anisotropic_conductor"}, {"material", "copper"}, {"ward_alpha_x", 0.05}, {"ward_alpha_y", 0.4}});
    KeyedRng rng{KeyedRng::make_stream(61, 0, 0)};
    for (int i = 0; i < 500; ++i) {
        const Vec3f wo = direction(85.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(85.0f * rng.next(), 360.0f * rng.next());
        const float a = iso.eval(wo, wi, w)[1], b = ref.eval(wo, wi, w)[1];
        EXPECT_NEAR(a, b, 1e-5f * std::max(1.0f, b));  // alpha 0.09 = roughness 0.3^2
        const float c = xy.eval(wo, wi, w)[1], d = yx.eval(wo, wi, w)[1];
        EXPECT_NEAR(c, d, 2e-4f * std::max(1.0f, c));  // (0.4, 0.05) turned by 90 deg is (0.05, 0.4)
        EXPECT_EQ(c, ward.eval(wo, wi, w)[1]);
        EXPECT_NEAR(c, xy.eval(wi, wo, w)[1], 1e-4f * std::max(1.0f, c)) << "reciprocity";
    }
    // The highlight is long across x (narrow alpha_x) ... stretched along y.
    const Vec3f wo = direction(30, 0);
    const Vec3f mirror{-wo.x, -wo.y, wo.z};
    const float along_y = xy.eval(wo, normalize(mirror + Vec3f(0, 0.15f, 0)), w)[1];
    const float along_x = xy.eval(wo, normalize(mirror + Vec3f(0.15f, 0, 0)), w)[1];
    EXPECT_GT(along_y, 5 * along_x);
}

TEST(MaterialAnisotropicConductor, SamplingMatchesPdfChi2AndFurnace) {
    const auto w = at(550);
    const Material m = parse({{"type", "anisotropic_conductor"},
                              {"eta", 0.05},
                              {"k", 20.0},
                              {"alpha_x", 0.15},
                              {"alpha_y", 0.6},
                              {"rotation_deg", 30}});
    for (const float theta : {25.0f, 70.0f}) {
        const Vec3f wo = direction(theta, 50);
        const auto r = chi2_material(m, wo, w, 62);
        EXPECT_TRUE(r.passed) << "theta " << theta << ": " << r.to_string();
        double sum = 0;
        const int n = 100000;
        for (int i = 0; i < n; ++i) {
            const BsdfSample s = m.sample(wo, 0.5f, {(i + 0.5f) / n, (i * 7919 % n + 0.5f) / n}, w);
            if (!s.valid()) continue;
            EXPECT_NEAR(s.pdf, m.pdf(wo, s.wi, w), 1e-3f * s.pdf);
            sum += s.f[0] * s.wi.z / s.pdf;
        }
        // A near-perfect reflector loses only what single scattering misses: at most 1 (0.73 to
        // 0.75 here, alpha_y = 0.6; conductor's own furnace test loses more at alpha = 1).
        EXPECT_LE(sum / n, 1.0);
        EXPECT_GT(sum / n, 0.7);
    }
}

TEST(MaterialAlloy, MixesPermittivities) {
    const auto w = at(450, 550, 650, 750);
    const auto& gold = optics::named_material("gold");
    const auto& silver = optics::named_material("silver");
    for (const char* rule : {"linear", "bruggeman"}) {
        const Material m =
            parse({{"type", "alloy"},
                   {"metals", {{{"material", "gold"}, {"fraction", 0.7}}, {{"material", "silver"}, {"fraction", 0.3}}}},
                   {"mixing", rule}});
        EXPECT_TRUE(m.is_specular());
        const Vec3f wo = direction(35, 0);
        const BsdfSample s = m.sample(wo, 0.5f, {0.5f, 0.5f}, w);
        ASSERT_TRUE(s.valid());
        for (int i = 0; i < 4; ++i) {
            const float l = w.lambda[i];
            const std::complex<double> nk = optics::mix_optical_constants(
                {gold.n(l), gold.k(l)}, {silver.n(l), silver.k(l)}, 0.3,
                std::string(rule) == "linear" ? optics::PermittivityMix::kLinear : optics::PermittivityMix::kBruggeman);
            EXPECT_NEAR(s.f[i] * s.wi.z / s.pdf, optics::fr_conductor(wo.z, float(nk.real()), float(nk.imag())), 2e-4)
                << rule << i;
        }
    }
    // All gold is gold.
    const Material pure =
        parse({{"type", "alloy"},
               {"metals", {{{"material", "gold"}, {"fraction", 1}}, {{"material", "silver"}, {"fraction", 0}}}},
               {"roughness", 0.3}});
    const Material g = parse({{"type", "conductor"}, {"material", "gold"}, {"roughness", 0.3}});
    EXPECT_NEAR(pure.eval(direction(20, 0), direction(30, 170), w)[2],
                g.eval(direction(20, 0), direction(30, 170), w)[2], 1e-4f);
}

TEST(MaterialAlloyAndAnisotropic, ParseErrors) {
    const Json au = {{"material", "gold"}, {"fraction", 0.5}};
    expect_parse_error({{"type", "alloy"}, {"metals", {au, au, au}}}, "/materials/m/metals", "exactly two");
    expect_parse_error({{"type", "alloy"}, {"metals", {au}}}, "/materials/m/metals", "exactly two");
    expect_parse_error({{"type", "alloy"}, {"metals", {au, {{"material", "silver"}, {"fraction", 0.6}}}}},
                       "/materials/m/metals", "sum to 1.1");
    expect_parse_error({{"type", "alloy"}, {"metals", {au, {{"material", "silver"}}}}},
                       "/materials/m/metals/1/fraction", "fraction");
    expect_parse_error({{"type", "alloy"}, {"metals", {au, au}}, {"mixing", "maxwell"}}, "/materials/m/mixing",
                       "linear, bruggeman");
    expect_parse_error({{"type", "alloy"}, {"metals", {au, {{"material", "silvr"}, {"fraction", 0.5}}}}},
                       "/materials/m/metals/1/material", "did you mean");
    expect_parse_error({{"type", "anisotropic_conductor"}, {"material", "gold"}, {"alpha_x", 1.5}},
                       "/materials/m/alpha_x", "outside [0, 1]");
    expect_parse_error({{"type", "anisotropic_conductor"}, {"material", "gold"}, {"alpha_x", 0.1}, {"roughness", 0.1}},
                       "/materials/m/alpha_x", "give one of");
    expect_parse_error({{"type", "anisotropic_conductor"}, {"ior", 1.5}}, "/materials/m", "");
}

// --- Blends (scene/materials/blend.cpp) ----------------------------------------------------------

namespace {
// The directional albedo at wo of the first wavelength, estimated from 100 000 samples of the
// material's own sampling (a delta lobe included) with keyed stream `seed`.
double sampled_albedo(const Material& m, Vec3f wo, const SampledWavelengths& w, uint64_t seed) {
    double sum = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        KeyedRng rng{KeyedRng::make_stream(seed, static_cast<uint64_t>(i), 0)};
        const float ul = rng.next();
        const Vec2f u{rng.next(), rng.next()};
        const BsdfSample s = m.sample(wo, ul, u, w);
        if (s.valid()) sum += s.f[0] * std::fabs(s.wi.z) / s.pdf;
    }
    return sum / n;
}
}  // namespace

TEST(MaterialBlend, MixesEvalPdfAndSamples) {
    const auto w = at(430, 520, 610, 700);
    const Json a = {{"type", "diffuse"}, {"reflectance", 0.6}};
    const Json b = {{"type", "conductor"}, {"material", "copper"}, {"roughness", 0.4}};
    const Material ma = parse(a), mb = parse(b);
    const Material m = parse({{"type", "blend"}, {"a", a}, {"b", b}, {"weight", 0.3}});
    EXPECT_FALSE(m.is_specular());
    KeyedRng rng{KeyedRng::make_stream(71, 0, 0)};
    for (int i = 0; i < 300; ++i) {
        const Vec3f wo = direction(85.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(85.0f * rng.next(), 360.0f * rng.next());
        for (int k = 0; k < 4; ++k)
            EXPECT_NEAR(m.eval(wo, wi, w)[k], 0.7f * ma.eval(wo, wi, w)[k] + 0.3f * mb.eval(wo, wi, w)[k], 1e-5f);
        EXPECT_NEAR(m.pdf(wo, wi, w), 0.7f * ma.pdf(wo, wi, w) + 0.3f * mb.pdf(wo, wi, w),
                    1e-5f * (1 + m.pdf(wo, wi, w)));
    }
    for (const float theta : {30.0f, 75.0f}) {
        const Vec3f wo = direction(theta, 10);
        const auto r = chi2_material(m, wo, w, 72);
        EXPECT_TRUE(r.passed) << theta << ": " << r.to_string();
    }
    // Weight 0 is the first component.
    const Material only_a = parse({{"type", "blend"}, {"a", a}, {"b", b}, {"weight", 0.0}});
    const BsdfSample s = only_a.sample(direction(40, 0), 0.4f, {0.3f, 0.6f}, w),
                     sa = ma.sample(direction(40, 0), 0.4f, {0.3f, 0.6f}, w);
    EXPECT_EQ(s.wi, sa.wi);
    EXPECT_NEAR(s.f[0], sa.f[0], 1e-6f);
    EXPECT_NEAR(s.pdf, sa.pdf, 1e-6f);
}

TEST(MaterialBlend, DeltaComponentAndFurnaceAndTexture) {
    const auto w = at(550);
    // A smooth near-perfect mirror (F ~ 0.9995) blended 70/30 with white-ish diffuse: the albedo
    // is the weighted sum of the components'.
    const Json mirror = {{"type", "conductor"}, {"eta", 0.05}, {"k", 20.0}};
    const Material m =
        parse({{"type", "blend"}, {"a", mirror}, {"b", {{"type", "diffuse"}, {"reflectance", 0.6}}}, {"weight", 0.3}});
    const Vec3f wo = direction(35, 0);
    EXPECT_NEAR(sampled_albedo(m, wo, w, 73), 0.7 * optics::fr_conductor(wo.z, 0.05f, 20.0f) + 0.3 * 0.6, 5e-3);
    // A weight texture: black (w = 0) on the left half, white (w = 1) on the right.
    ImageF img(2, 1, 3);
    img.data = {0, 0, 0, 1, 1, 1};
    io::write_png8(test::temp_dir() + "/blend_mask.png", img);
    const Material t = parse({{"type", "blend"},
                              {"a", {{"type", "diffuse"}, {"reflectance", 0.2}}},
                              {"b", {{"type", "diffuse"}, {"reflectance", 0.8}}},
                              {"weight", {{"texture", "blend_mask.png"}, {"filter", "nearest"}}}});
    EXPECT_NEAR(t.eval({0, 0, 1}, {0, 0, 1}, w, {0.25f, 0.5f})[0] * kPi, 0.2, 2e-3);
    EXPECT_NEAR(t.eval({0, 0, 1}, {0, 0, 1}, w, {0.75f, 0.5f})[0] * kPi, 0.8, 2e-3);
}

TEST(MaterialBlend, ParseErrors) {
    const Json d = {{"type", "diffuse"}};
    expect_parse_error({{"type", "blend"}, {"b", d}}, "/materials/m", "'a'");
    expect_parse_error({{"type", "blend"}, {"a", d}, {"b", {{"type", "dielectric"}, {"ior", 1.5}}}},
                       "/materials/m/b/type", "reflect only");
    expect_parse_error({{"type", "blend"}, {"a", d}, {"b", {{"type", "thin_glass"}}}}, "/materials/m/b/type",
                       "reflect only");
    expect_parse_error({{"type", "blend"}, {"a", d}, {"b", {{"type", "diffuse"}, {"reflectanse", 0.5}}}},
                       "/materials/m/b", "reflectance");
    expect_parse_error({{"type", "blend"}, {"a", d}, {"b", d}, {"weight", 1.5}}, "/materials/m/weight", "");
    expect_parse_error({{"type", "blend"}, {"a", d}, {"b", {{"type", "diffuse"}, {"emission", 1.0}}}},
                       "/materials/m/b/emission", "cannot emit");
}

// --- Mixes (scene/materials/mix.cpp) --------------------------------------------------------------

namespace {
Json mix_of(const std::vector<std::pair<Json, Json>>& parts) {
    Json c = Json::array();
    for (const auto& [m, w] : parts) c.push_back({{"material", m}, {"weight", w}});
    return {{"type", "mix"}, {"components", c}};
}
}  // namespace

TEST(MaterialMix, SumsItsComponentsWithUnnormalisedWeights) {
    // Virtuelium's Mapped: f = sum_k w_k f_k, the weights summing to 1.3 here (no normalisation);
    // the pdf is the mixture's by the weights' shares.
    const auto w = at(430, 520, 610, 700);
    const Json a = {{"type", "diffuse"}, {"reflectance", 0.6}};
    const Json b = {{"type", "conductor"}, {"material", "copper"}, {"roughness", 0.4}};
    const Json c = {{"type", "rough_diffuse"}, {"reflectance", 0.3}, {"sigma_deg", 30}};
    const Material ma = parse(a), mb = parse(b), mc = parse(c);
    const Material m = parse(mix_of({{a, 0.2}, {b, 0.5}, {c, 0.6}}));
    EXPECT_FALSE(m.is_specular());
    KeyedRng rng{KeyedRng::make_stream(79, 0, 0)};
    for (int i = 0; i < 300; ++i) {
        const Vec3f wo = direction(85.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(85.0f * rng.next(), 360.0f * rng.next());
        for (int k = 0; k < 4; ++k)
            EXPECT_NEAR(m.eval(wo, wi, w)[k],
                        0.2f * ma.eval(wo, wi, w)[k] + 0.5f * mb.eval(wo, wi, w)[k] + 0.6f * mc.eval(wo, wi, w)[k],
                        1e-5f);
        const float p = (0.2f * ma.pdf(wo, wi, w) + 0.5f * mb.pdf(wo, wi, w) + 0.6f * mc.pdf(wo, wi, w)) / 1.3f;
        EXPECT_NEAR(m.pdf(wo, wi, w), p, 1e-5f * (1 + p));
    }
    for (const float theta : {30.0f, 75.0f}) {
        const auto r = chi2_material(m, direction(theta, 10), w, 72);
        EXPECT_TRUE(r.passed) << theta << ": " << r.to_string();
    }
    // Two weights summing to 1 are the blend of the same two.
    const Material two = parse(mix_of({{a, 0.7}, {b, 0.3}}));
    const Material blend = parse({{"type", "blend"}, {"a", a}, {"b", b}, {"weight", 0.3}});
    const Vec3f wo = direction(40, 20), wi = direction(60, 200);
    EXPECT_NEAR(two.eval(wo, wi, w)[1], blend.eval(wo, wi, w)[1], 1e-6f);
    EXPECT_NEAR(two.pdf(wo, wi, w), blend.pdf(wo, wi, w), 1e-6f);
}

TEST(MaterialMix, DeltaComponentFurnaceZeroWeightsAndErrors) {
    // A near-perfect mirror at 0.4 and white-ish diffuse at 0.9: the albedo is 0.4 F + 0.9 rho
    // (more than either's share would give if normalised).
    const auto w = at(550);
    const Json mirror = {{"type", "conductor"}, {"eta", 0.05}, {"k", 20.0}};
    const Json d = {{"type", "diffuse"}, {"reflectance", 0.6}};
    const Material m = parse(mix_of({{mirror, 0.4}, {d, 0.9}}));
    EXPECT_FALSE(m.is_specular());
    EXPECT_TRUE(m.has_delta_lobe());
    const Vec3f wo = direction(35, 0);
    EXPECT_NEAR(sampled_albedo(m, wo, w, 83), 0.4 * optics::fr_conductor(wo.z, 0.05f, 20.0f) + 0.9 * 0.6, 6e-3);
    // Weights all zero: black, no sample.
    const Material none = parse(mix_of({{d, 0.0}, {d, 0.0}}));
    EXPECT_EQ(none.eval(wo, direction(20, 0), w)[0], 0.0f);
    EXPECT_FALSE(none.sample(wo, 0.5f, {0.5f, 0.5f}, w).valid());
    expect_parse_error(mix_of({{d, 0.5}}), "/materials/m/components", "2 to 16");
    expect_parse_error({{"type", "mix"}, {"components", {{{"material", d}}, {{"material", d}, {"weight", 1}}}}},
                       "/materials/m/components/0/weight", "weight");
    expect_parse_error(mix_of({{d, 0.5}, {{{"type", "thin_glass"}}, 0.5}}), "/materials/m/components/1/material/type",
                       "reflect only");
    expect_parse_error(mix_of({{d, 0.5}, {d, 1.5}}), "/materials/m/components/1/weight", "");
}

TEST(MaterialLayered, RoughOverMetalIsConductorWithTheStackAsFresnel) {
    const auto w = at(450, 550, 650, 700);
    // A vacuum "layer" leaves the rough conductor.
    const Material bare = parse({{"type", "layered"},
                                 {"layers", {{{"ior", 1.0}, {"thickness_m", 1e-7}}}},
                                 {"base", {{"type", "conductor"}, {"material", "copper"}}},
                                 {"roughness", 0.4}});
    const Material copper = parse({{"type", "conductor"}, {"material", "copper"}, {"roughness", 0.4}});
    EXPECT_FALSE(bare.is_specular());
    KeyedRng rng{KeyedRng::make_stream(81, 0, 0)};
    for (int i = 0; i < 300; ++i) {
        const Vec3f wo = direction(85.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(85.0f * rng.next(), 360.0f * rng.next());
        for (int k = 0; k < 4; ++k)
            EXPECT_NEAR(bare.eval(wo, wi, w)[k], copper.eval(wo, wi, w)[k],
                        1e-4f * std::max(1.0f, copper.eval(wo, wi, w)[k]));
        EXPECT_NEAR(bare.pdf(wo, wi, w), copper.pdf(wo, wi, w), 1e-5f * std::max(1.0f, copper.pdf(wo, wi, w)));
    }
    // An oxide film on it: reciprocal, sampled as its pdf says.
    const Material film = parse({{"type", "layered"},
                                 {"layers", {{{"eta", 2.6}, {"k", 0.2}, {"thickness_m", 7e-8}}}},
                                 {"base", {{"type", "conductor"}, {"material", "iron"}}},
                                 {"roughness", 0.3}});
    for (int i = 0; i < 300; ++i) {
        const Vec3f wo = direction(85.0f * rng.next(), 360.0f * rng.next());
        const Vec3f wi = direction(85.0f * rng.next(), 360.0f * rng.next());
        const float a = film.eval(wo, wi, w)[1], b = film.eval(wi, wo, w)[1];
        EXPECT_NEAR(a, b, 1e-4f * std::max(1.0f, a));
    }
    for (const float theta : {20.0f, 70.0f}) {
        const auto r = chi2_material(film, direction(theta, 40), at(550), 82);
        EXPECT_TRUE(r.passed) << theta << ": " << r.to_string();
    }
    expect_parse_error({{"type", "layered"},
                        {"layers", {{{"ior", 1.4}, {"thickness_m", 1e-7}}}},
                        {"base", {{"type", "dielectric"}, {"ior", 1.5}}},
                        {"roughness", 0.2}},
                       "/materials/m/roughness", "conductor base");
}

// --- Diffuse transmission (scene/materials/diffuse_transmission.cpp) ----------------------------
// Its lobes and reciprocity, the hemispherical albedo rho + tau (quadrature and the sampler's
// estimate), chi-square of the sampler from both sides, the load check rho + tau <= 1, and
// renders: a sheet under the sun seen from below (L = tau E cos / pi) and from above
// (rho E cos / pi), with the direct and the path integrator, and a white furnace (a sheet of
// albedo 1 vanishes in a uniformly lit room: next-event estimation through the sheet and MIS).

namespace {

// A reflectance falling and a transmittance rising with the wavelength, summing to 0.9 at most.
Json sheet() {
    test::write_temp("dt_r.csv", "wavelength_nm,value\n400,0.6\n700,0.1\n");
    test::write_temp("dt_t.csv", "wavelength_nm,value\n400,0.2\n700,0.8\n");
    return {{"type", "diffuse_transmission"}, {"reflectance", "dt_r.csv"}, {"transmittance", "dt_t.csv"}};
}

}  // namespace

TEST(MaterialDiffuseTransmission, LobesAreRhoAndTauOverPiAndReciprocal) {
    const Material m = parse(sheet());
    EXPECT_FALSE(m.is_specular());
    EXPECT_FALSE(m.passes_shadow_rays());
    EXPECT_FALSE(m.transmission_changes_medium());
    EXPECT_TRUE(m.transmits_diffusely());
    const auto w = at(400, 500, 600, 700);
    const float rho[4] = {0.6f, 0.6f - 0.5f / 3.0f, 0.1f + 0.5f / 3.0f, 0.1f};
    const float tau[4] = {0.2f, 0.4f, 0.6f, 0.8f};
    KeyedRng rng{KeyedRng::make_stream(41, 0, 0)};
    for (int i = 0; i < 2000; ++i) {
        const Vec3f wo = direction(179.0f * rng.next() + 0.5f, 360.0f * rng.next());
        const Vec3f wi = direction(179.0f * rng.next() + 0.5f, 360.0f * rng.next());
        const SampledSpectrum a = m.eval(wo, wi, w), b = m.eval(wi, wo, w);
        const bool same = (wo.z > 0) == (wi.z > 0);
        for (int j = 0; j < 4; ++j) {
            EXPECT_EQ(a[j], b[j]) << "reciprocity, sample " << i;
            EXPECT_NEAR(a[j], (same ? rho[j] : tau[j]) / kPiD, 1e-6) << i << " band " << j;
        }
    }
    // The importance mode is the same function (no refraction, nothing to scale).
    const Vec3f wo = direction(30, 10), wi = direction(140, 200);
    EXPECT_EQ(m.eval(wo, wi, w, {}, true, TransportMode::kImportance)[2], m.eval(wo, wi, w)[2]);
}

TEST(MaterialDiffuseTransmission, AlbedoIsRhoPlusTauFromBothSides) {
    const Material m = parse(sheet());
    const auto w = at(400, 500, 600, 700);
    for (const float theta : {0.0f, 50.0f, 85.0f, 130.0f, 175.0f}) {
        const Vec3f wo = direction(theta, 70);
        // Quadrature of f |cos| over the sphere (midpoint in cos theta and phi).
        const int n = 256;
        double quad[4] = {0, 0, 0, 0};
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b) {
                const float z = -1.0f + 2.0f * (a + 0.5f) / n, phi = 2.0f * kPi * (b + 0.5f) / n;
                const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
                const SampledSpectrum f = m.eval(wo, {s * std::cos(phi), s * std::sin(phi), z}, w);
                for (int j = 0; j < 4; ++j) quad[j] += f[j] * std::fabs(z) * (2.0 / n) * (2.0 * kPiD / n);
            }
        // The sampler's estimate: every weight is rho / P_r or tau / P_t.
        double mc[4] = {0, 0, 0, 0};
        const int samples = 100000;
        for (int i = 0; i < samples; ++i) {
            KeyedRng rng{KeyedRng::make_stream(42, static_cast<uint64_t>(i), 0)};
            const float ul = rng.next();
            const BsdfSample s = m.sample(wo, ul, {rng.next(), rng.next()}, w);
            if (!s.valid()) continue;
            EXPECT_EQ(s.is_transmission(), (s.wi.z > 0) != (wo.z > 0));
            for (int j = 0; j < 4; ++j) mc[j] += s.f[j] * std::fabs(s.wi.z) / s.pdf;
        }
        const float rho[4] = {0.6f, 0.6f - 0.5f / 3.0f, 0.1f + 0.5f / 3.0f, 0.1f};
        const float tau[4] = {0.2f, 0.4f, 0.6f, 0.8f};
        for (int j = 0; j < 4; ++j) {
            EXPECT_NEAR(quad[j], rho[j] + tau[j], 2e-3) << "theta " << theta << " band " << j;
            EXPECT_NEAR(mc[j] / samples, rho[j] + tau[j], 1e-2) << "theta " << theta << " band " << j;
        }
    }
    // White furnace: rho + tau = 1 returns all of it, at any angle.
    const Material white = parse({{"type", "diffuse_transmission"}, {"reflectance", 0.35}, {"transmittance", 0.65}});
    EXPECT_FLOAT_EQ(white.max_albedo(), 1.0f);
    for (int i = 0; i < 1000; ++i) {
        KeyedRng rng{KeyedRng::make_stream(43, static_cast<uint64_t>(i), 0)};
        const Vec3f wo = direction(179.0f * rng.next(), 360.0f * rng.next());
        const BsdfSample s = white.sample(wo, rng.next(), {rng.next(), rng.next()}, w);
        if (!s.valid()) continue;
        // One lobe at a time: weight rho / P_r = tau / P_t = rho + tau = 1.
        EXPECT_NEAR((s.f * (std::fabs(s.wi.z) / s.pdf))[1], 1.0f, 1e-5f);
    }
}

TEST(MaterialDiffuseTransmission, SamplingMatchesPdfChi2FromBothSides) {
    const Material m = parse(sheet());
    const auto w = at(450, 520, 610, 690);
    for (const float theta : {20.0f, 80.0f, 120.0f}) {
        const Vec3f wo = direction(theta, 30);
        const auto r = chi2_material(m, wo, w, 44);
        EXPECT_TRUE(r.passed) << "theta " << theta << ": " << r.to_string();
        EXPECT_NEAR(r.pdf_integral, 1.0, 2e-3);
        for (int i = 0; i < 100; ++i) {
            const BsdfSample s =
                m.sample(wo, (i + 0.5f) / 100, {(i * 37 % 100 + 0.5f) / 100, (i * 61 % 100 + 0.5f) / 100}, w);
            ASSERT_TRUE(s.valid());
            EXPECT_EQ(s.f[0], m.eval(wo, s.wi, w)[0]);
            EXPECT_EQ(s.pdf, m.pdf(wo, s.wi, w));
        }
    }
    // Nothing to return: no sample, pdf 0.
    const Material black = parse({{"type", "diffuse_transmission"}, {"transmittance", 0}});
    EXPECT_FALSE(black.sample({0, 0, 1}, 0.5f, {0.3f, 0.6f}, w).valid());
    EXPECT_EQ(black.pdf({0, 0, 1}, {0, 0, -1}, w), 0.0f);
}

TEST(MaterialDiffuseTransmission, ParseErrors) {
    // Defaults: tau 0.5, rho 0.
    EXPECT_EQ(parse_error({{"type", "diffuse_transmission"}}), "");
    std::string e = parse_error({{"type", "diffuse_transmission"}, {"reflectance", 0.5}, {"transmittance", 0.6}});
    EXPECT_NE(e.find("/materials/m/transmittance"), std::string::npos) << e;
    EXPECT_NE(e.find("reflectance + transmittance = 1.1"), std::string::npos) << e;
    // Exceeding 1 in one band only (around 600 nm) is found and named.
    test::write_temp("dt_bump.csv", "wavelength_nm,value\n200,0.2\n590,0.2\n600,0.7\n610,0.2\n2500,0.2\n");
    e = parse_error({{"type", "diffuse_transmission"}, {"reflectance", 0.4}, {"transmittance", "dt_bump.csv"}});
    EXPECT_NE(e.find("nm > 1"), std::string::npos) << e;
    EXPECT_NE(e.find(" at 59"), std::string::npos) << e;  // the first wavelength past 1: 59x nm
    // Values outside [0, 1] and unknown keys, as for every reflectance.
    EXPECT_NE(parse_error({{"type", "diffuse_transmission"}, {"transmittance", 1.2}}), "");
    EXPECT_NE(parse_error({{"type", "diffuse_transmission"}, {"transmitance", 0.2}}).find("transmittance"),
              std::string::npos);
}

namespace {

// A 200 m square sheet at z = 0 under a sun of irradiance E at `elevation`, seen by a camera
// 5 m below (below = true) or above.
scene::Scene sheet_under_sun(const char* integrator, bool below, float rho, float tau, float E, float elevation_deg) {
    const float el = degrees_to_radians(elevation_deg);
    Json j;
    j["camera"] = {{"eye", {0, 0, below ? -5 : 5}},
                   {"look_at", {0, 0, 0}},
                   {"up", {0, 1, 0}},
                   {"fov_deg", 20},
                   {"width", 8},
                   {"height", 8}};
    j["render"] = {{"spp", 4}, {"integrator", integrator}, {"max_depth", 8}};
    j["materials"] = {{"sheet", {{"type", "diffuse_transmission"}, {"reflectance", rho}, {"transmittance", tau}}}};
    j["meshes"] = Json::array({{{"file", "plane"}}});
    j["lights"] = Json::array({{{"type", "sun"},
                                {"direction", {std::cos(el), 0.0f, std::sin(el)}},
                                {"irradiance", E},
                                {"angular_diameter_deg", 0}}});
    scene::MeshMap m;
    m["plane"] = test::quad_mesh({-100, -100, 0}, {200, 0, 0}, {0, 200, 0}, "sheet");
    auto s = test::scene_from(j, m);
    // Beyond 360-830 nm the wavelength pdf is flat: each sample's estimate of a flat spectrum is
    // exact (as in tests/render/analytic_test.cpp).
    s.settings.wavelengths = {300.0f, 1000.0f};
    return s;
}

ImageF render_spectral(const scene::Scene& s) {
    render::RenderOptions o;
    o.spectral_bins = 1;
    render::RenderStats st;
    auto film = render::render_image(s, o, st);
    return film->spectral(s.settings.spp);
}

}  // namespace

TEST(MaterialDiffuseTransmission, SheetUnderTheSunTransmitsTauEOverPi) {
    const float rho = 0.3f, tau = 0.5f, E = 2.0f, elevation = 60.0f;
    const double cos_i = std::sin(degrees_to_radians(elevation));
    for (const char* integrator : {"direct", "path"}) {
        for (const bool below : {true, false}) {
            const ImageF L = render_spectral(sheet_under_sun(integrator, below, rho, tau, E, elevation));
            const double expected = (below ? tau : rho) * E * cos_i / kPiD;
            for (float v : L.data) EXPECT_NEAR(v, expected, 1e-5 * expected) << integrator << " below=" << below;
        }
    }
}

TEST(MaterialDiffuseTransmission, WhiteSheetVanishesInAFurnace) {
    // A closed room of emission 1 and albedo 0.5 has L = 1 / (1 - 0.5) = 2 everywhere; a sheet of
    // albedo 1 (rho + tau = 1) across it changes nothing, seen from either side. Lights behind
    // the sheet are reached by next-event estimation through it and by BSDF samples, weighted
    // by MIS: a missing or doubled strategy shows as a sheet darker or brighter than 2.
    for (const float rho : {0.2f, 0.7f}) {
        for (const float eye_z : {0.25f, 0.75f}) {
            Json j;
            j["camera"] = {{"eye", {0.5, 0.5, eye_z}},
                           {"look_at", {0.5, 0.5, 0.5}},
                           {"up", {0, 1, 0}},
                           {"fov_deg", 60},
                           {"width", 12},
                           {"height", 12}};
            j["render"] = {{"spp", 256}, {"integrator", "path"}, {"max_depth", 1000}, {"seed", 5}};
            j["materials"] = {
                {"wall", {{"type", "diffuse"}, {"reflectance", 0.5}, {"emission", 1.0}}},
                {"sheet", {{"type", "diffuse_transmission"}, {"reflectance", rho}, {"transmittance", 1 - rho}}}};
            j["meshes"] = Json::array({{{"file", "room"}}, {{"file", "sheet"}}});
            scene::MeshMap m;
            m["room"] = test::box_mesh({0, 0, 0}, {1, 1, 1}, true, "wall");
            m["sheet"] = test::quad_mesh({0, 0, 0.5f}, {1, 0, 0}, {0, 1, 0}, "sheet");
            const ImageF L = render_spectral(test::scene_from(j, m));
            // 256 spp: over seeds 1, 2, 3, 5 the four cases read 1.987-2.010 (at 64 spp 1.975-2.018,
            // too close to the tolerance: a change of the pixel positions' sequence crossed it).
            EXPECT_NEAR(test::channel_mean(L, 0), 2.0, 0.02) << "rho " << rho << " eye z " << eye_z;
        }
    }
}

TEST(MaterialTexture, WrapPerAxis) {
    // 4 x 4 texels, red = 0.05 (x + 4 y + 1): each texel its own value. "wrap": [u, v].
    ImageF img(4, 4, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) img.pixel(x, y)[0] = 0.05f * static_cast<float>(x + 4 * y + 1);
    io::write_png8(test::temp_dir() + "/grid.png", img);
    const auto w = at(450, 530, 610, 680);
    const Vec3f wo{0, 0, 1}, wi = direction(30, 0);
    auto texel = [](int x, int y) { return std::lround(0.05f * static_cast<float>(x + 4 * y + 1) * 255) / 255.0f; };
    auto material = [&](const nlohmann::json& wrap) {
        return parse({{"type", "diffuse"},
                      {"reflectance", {{"texture", "grid.png"}, {"channel", "r"}, {"filter", "nearest"}, {"wrap", wrap}}}});
    };
    // Texel (x, y) is centred at uv ((x + 0.5)/4, 1 - (y + 0.5)/4).
    const Material rm = material({"repeat", "mirror"}), mr = material({"mirror", "repeat"}),
                   cr = material({"clamp", "repeat"});
    // u = 1.125: repeat reads texel x = 0, mirror x = 3; v = 1.125 (above the top row): repeat
    // reads the row of v = 0.125 (y = 3), mirror the row of v = 0.875 (y = 0).
    const Vec2f uv{1.125f, 1.125f};
    EXPECT_NEAR(rm.eval(wo, wi, w, uv)[0] * kPi, texel(0, 0), 1e-6f);
    EXPECT_NEAR(mr.eval(wo, wi, w, uv)[0] * kPi, texel(3, 3), 1e-6f);
    // clamp on u: u = 1.125 is the last column; repeat on v as above.
    EXPECT_NEAR(cr.eval(wo, wi, w, uv)[0] * kPi, texel(3, 3), 1e-6f);
    // Bilinear at the v seam: repeat blends the top and bottom rows, mirror holds the top row.
    const Material bl = parse({{"type", "diffuse"},
                               {"reflectance", {{"texture", "grid.png"}, {"channel", "r"}, {"wrap", {"mirror", "repeat"}}}}});
    EXPECT_NEAR(bl.eval(wo, wi, w, {0.125f, 1.0f})[0] * kPi, 0.5f * (texel(0, 0) + texel(0, 3)), 1e-5f);
    const Material bl2 = parse({{"type", "diffuse"},
                                {"reflectance", {{"texture", "grid.png"}, {"channel", "r"}, {"wrap", {"repeat", "mirror"}}}}});
    EXPECT_NEAR(bl2.eval(wo, wi, w, {0.125f, 1.0f})[0] * kPi, texel(0, 0), 1e-5f);
    // A name is both axes: the same as [name, name].
    EXPECT_EQ(material("mirror").eval(wo, wi, w, uv)[0], material({"mirror", "mirror"}).eval(wo, wi, w, uv)[0]);
    // Bad forms name the key.
    for (const nlohmann::json& bad : {nlohmann::json({"repeat"}), nlohmann::json({"repeat", "mirror", "clamp"}),
                                      nlohmann::json({"repeat", 1}), nlohmann::json({"repeat", "wrapped"})}) {
        const std::string e = parse_error(
            {{"type", "diffuse"}, {"reflectance", {{"texture", "grid.png"}, {"channel", "r"}, {"wrap", bad}}}});
        EXPECT_NE(e.find("/reflectance/wrap"), std::string::npos) << bad.dump() << ": " << e;
    }
}
