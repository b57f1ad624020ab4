#include "vitrail/spectral/spectrum.h"

#include <gtest/gtest.h>

#include "support/paths.h"
#include "vitrail/core/error.h"
#include "vitrail/spectral/observer.h"

using namespace vitrail;
using namespace vitrail::spectral;

TEST(Spectrum, DenseMatchesPiecewiseLinear) {
    PiecewiseLinearSpectrum p({400, 500, 700}, {0.1f, 0.9f, 0.5f});
    DenseSpectrum d(p);
    for (float l : {300.0f, 400.0f, 450.0f, 512.5f, 699.0f, 900.0f}) EXPECT_NEAR(d(l), p(l), 1e-6f) << l;
    EXPECT_FLOAT_EQ(d(450), 0.5f);
    EXPECT_FLOAT_EQ(d.max_value(), 0.9f);
}

TEST(Spectrum, HeroWavelengthsStratifyTheRange) {
    WavelengthRange r{300, 1000};
    auto w = SampledWavelengths::sample_uniform(0.9f, r);
    for (int j = 0; j < kSpectrumSamples; ++j) {
        EXPECT_GE(w.lambda[j], 300.0f);
        EXPECT_LT(w.lambda[j], 1000.0f);
        EXPECT_FLOAT_EQ(w.pdf[j], 1.0f / 700.0f);
    }
    EXPECT_NEAR(w.lambda[1] - r.min_nm, (0.15f) * 700.0f, 1e-3f);
    w.terminate_secondary();
    EXPECT_TRUE(w.secondary_terminated());
    EXPECT_FLOAT_EQ(w.pdf[0], 1.0f / 700.0f / kSpectrumSamples);
}

static std::string csv(const std::string& name, const std::string& text) {
    return vitrail::test::write_temp(name, text);
}

TEST(Spectrum, CsvErrorsNameFileAndLine) {
    auto expect_error = [](const std::string& path, const std::string& needle) {
        try {
            read_spectrum_csv(path);
            ADD_FAILURE() << "no error for " << path;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    expect_error(csv("noheader.csv", "400,0.5\n500,0.6\n"), "noheader.csv:1: missing header");
    expect_error(csv("unsorted.csv", "wavelength_nm,value\n500,0.5\n400,0.6\n"),
                 "unsorted.csv:3: wavelengths not sorted");
    expect_error(csv("dup.csv", "wavelength_nm,value\n500,0.5\n500,0.6\n"), "dup.csv:3: duplicate");
    expect_error(csv("neg.csv", "wavelength_nm,value\n500,-0.5\n"), "neg.csv:2: negative");
    expect_error(csv("nan.csv", "wavelength_nm,value\n500,abc\n"), "nan.csv:2: 'abc' is not a number");
    expect_error(csv("nanv.csv", "wavelength_nm,value\n500,nan\n"), "nanv.csv:2:");
    expect_error(vitrail::test::temp_dir() + "/does_not_exist.csv", "cannot open");
}

TEST(Observer, YbarSumAndPeak) {
    const Observer& o = Observer::cie1931();
    // The 1931 ybar peaks at 1.0 at 555 nm and sums to 106.857 over 360-830 nm at 1 nm.
    EXPECT_NEAR(o.cmf(555)[1], 1.0f, 1e-4f);
    EXPECT_NEAR(o.ybar_sum(), 106.857, 0.01);
    EXPECT_EQ(o.cmf(200)[1], 0.0f);
}

TEST(Observer, MonteCarloXyzOfConstantRadianceIsUnbiased) {
    // L = 1 W m^-2 sr^-1 nm^-1 at every wavelength: Y = 683 * sum(ybar) cd/m^2. Average the
    // N-wavelength estimator over a fine stratification of the hero wavelength.
    const Observer& o = Observer::cie1931();
    WavelengthRange r{360, 830};
    double y = 0;
    const int n = 47000;
    for (int i = 0; i < n; ++i) {
        auto w = SampledWavelengths::sample_uniform((i + 0.5f) / n, r);
        y += o.to_xyz(SampledSpectrum(1.0f), w).y;
    }
    y /= n;
    EXPECT_NEAR(y / (683.0 * o.ybar_sum()), 1.0, 2e-4);
}
