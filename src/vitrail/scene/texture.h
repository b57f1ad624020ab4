#pragma once
// Spectral textures: images whose texels are spectra, looked up by a surface's uv on the hot
// path with no search and no allocation (docs/materials.md, "Textures").
//
// Two texel kinds:
//  - tabulated: every texel holds a spectrum on one regular wavelength grid (lambda0 + b * step,
//    linear interpolation between bins, end values held outside) - a spectral EXR (the layout of
//    io/spectral_exr.h, resampled onto a regular grid at load) or measured points interpolated
//    over the surface (texture_from_points());
//  - sigmoid: every texel holds the 3 coefficients of the Jakob & Hanika 2019 sigmoid polynomial
//    of its linear sRGB reflectance (color/rgb_to_spectrum.h) - an 8-bit sRGB PNG or JPEG,
//    decoded to linear and fitted once at load (3 floats per texel instead of a spectrum).
//
// Orientation: texel row 0 is the top of the image, v = 1 (the OBJ / glTF habit: v grows
// upwards); texel (x, y) has its centre at uv = ((x + 0.5) / W, 1 - (y + 0.5) / H).
// Filter: nearest or bilinear (of the spectra, not of the coefficients). Wrap: repeat, clamp or
// mirror, per axis (u and v may differ: set_wrap).
#include <memory>
#include <string>
#include <vector>

#include "vitrail/color/rgb_to_spectrum.h"
#include "vitrail/core/math.h"
#include "vitrail/spectral/sampled.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::scene {

using spectral::SampledSpectrum;
using spectral::SampledWavelengths;

enum class TextureFilter : uint8_t { kNearest, kBilinear };
// kMirror: mirrored repeat (period 2: u in [1, 2) reads 2 - u; Virtuelium's "mirror" mode).
enum class TextureWrap : uint8_t { kRepeat, kClamp, kMirror };

class SpectralTexture {
public:
    SpectralTexture() = default;
    // values[((y * width + x) * bins) + b] is the spectrum of texel (x, y) at lambda0 + b * step.
    static SpectralTexture tabulated(int width, int height, float lambda0_nm, float step_nm, int bins,
                                     std::vector<float> values, TextureFilter filter, TextureWrap wrap,
                                     std::string source);
    // coeffs[y * width + x] is the sigmoid polynomial of texel (x, y).
    static SpectralTexture sigmoid(int width, int height, std::vector<color::SigmoidPolynomial> coeffs,
                                   TextureFilter filter, TextureWrap wrap, std::string source);

    SampledSpectrum lookup(Vec2f uv, const SampledWavelengths& w) const;
    float lookup(Vec2f uv, float lambda_nm) const;
    // The texel (x, y) at one wavelength (no filtering).
    float texel(int x, int y, float lambda_nm) const;
    // Maximum over all texels and 360-830 nm (an upper bound for sigmoid texels).
    float max_value() const { return m_max; }
    // Applies f(lambda_nm, value) to every tabulated value (e.g. transmittance -> extinction).
    template <class F>
    void transform_tabulated(F&& f) {
        for (size_t i = 0; i < m_values.size(); ++i)
            m_values[i] = f(m_lambda0 + static_cast<float>(i % m_bins) * m_step, m_values[i]);
        update_max();
    }

    int width() const { return m_width; }
    int height() const { return m_height; }
    bool is_tabulated() const { return m_sigmoids.empty(); }
    int bins() const { return m_bins; }
    float lambda0_nm() const { return m_lambda0; }
    float step_nm() const { return m_step; }
    TextureFilter filter() const { return m_filter; }
    // The wrap of each axis (the factories set both to their `wrap`).
    void set_wrap(TextureWrap u, TextureWrap v) { m_wrap_u = u, m_wrap_v = v; }
    TextureWrap wrap_u() const { return m_wrap_u; }
    TextureWrap wrap_v() const { return m_wrap_v; }
    const std::string& source() const { return m_source; }
    // The uv of texel (x, y)'s centre.
    Vec2f texel_center(int x, int y) const {
        return {(static_cast<float>(x) + 0.5f) / static_cast<float>(m_width),
                1.0f - (static_cast<float>(y) + 0.5f) / static_cast<float>(m_height)};
    }

private:
    static int wrap_index(int i, int n, TextureWrap wrap);
    size_t texel_index(int x, int y) const {
        return static_cast<size_t>(wrap_index(y, m_height, m_wrap_v)) * m_width + wrap_index(x, m_width, m_wrap_u);
    }
    void update_max();
    int m_width = 0, m_height = 0;
    // Tabulated texels.
    float m_lambda0 = 360.0f, m_step = 5.0f, m_inv_step = 0.2f;
    int m_bins = 0;
    std::vector<float> m_values;
    // Sigmoid texels.
    std::vector<color::SigmoidPolynomial> m_sigmoids;
    TextureFilter m_filter = TextureFilter::kBilinear;
    TextureWrap m_wrap_u = TextureWrap::kRepeat, m_wrap_v = TextureWrap::kRepeat;
    float m_max = 0.0f;
    std::string m_source;
};

// A reflectance that is either one spectrum or a texture of spectra over the surface (the
// diffuse-like materials' "reflectance"). The texture, when set, is already scaled into [0, 1].
struct Reflectance {
    spectral::DenseSpectrum spectrum{0.5f};
    std::shared_ptr<const SpectralTexture> texture = nullptr;

    SampledSpectrum sample(const SampledWavelengths& w, Vec2f uv) const {
        return texture ? texture->lookup(uv, w) : spectrum.sample(w);
    }
    float max_value() const { return texture ? texture->max_value() : spectrum.max_value(); }
};

// An 8-bit sRGB PNG or JPEG (stb_image): sRGB-decoded to linear, scaled by `scale` (the result
// clamped to [0, 1]), each texel fitted to a sigmoid polynomial. InputError naming the file if it
// is missing or not a readable image.
// srgb = false: the 8-bit values are linear RGB already (no sRGB decoding; Virtuelium's reading).
SpectralTexture load_rgb_texture(const std::string& path, float scale, TextureFilter filter, TextureWrap wrap,
                                 bool srgb = true);
// One channel (0 R, 1 G, 2 B, 3 A: 255 where the image has no alpha) of an 8-bit PNG or JPEG as
// data, value / 255 times scale (clamped to [0, 1]), the same at every wavelength: a weight or
// mask (Virtuelium's Textured `alpha`, which reads the red channel).
SpectralTexture load_channel_texture(const std::string& path, int channel, float scale, TextureFilter filter,
                                     TextureWrap wrap);
// A spectral EXR (io/spectral_exr.h layout) or a Virtuelium .mhdri (io/mhdri.h) times `scale`, resampled onto a regular wavelength grid
// (its smallest bin spacing, at least 1 nm).
SpectralTexture load_spectral_texture(const std::string& path, float scale, TextureFilter filter, TextureWrap wrap);

// A spectrum measured at one point of a surface.
struct MeasuredPoint {
    Vec2f uv;
    spectral::DenseSpectrum spectrum;
};
enum class PointInterpolation : uint8_t {
    kNearest,          // each texel takes the nearest point's spectrum (nearest lookup)
    kInverseDistance,  // Shepard 1968: sum_i w_i S_i / sum_i w_i, w_i = 1 / d_i^power (bilinear lookup)
};
// Interpolates the points over uv onto a resolution x resolution texel grid of spectra on
// 300-1100 nm at 5 nm, once. Distances are measured in uv (wrapped if wrap == kRepeat).
SpectralTexture texture_from_points(const std::vector<MeasuredPoint>& points, PointInterpolation mode, int resolution,
                                    float power, TextureWrap wrap, std::string source);

}  // namespace vitrail::scene
