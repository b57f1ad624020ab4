#include "vitrail/scene/normal_map.h"

#include <cmath>
#include <filesystem>

#include <stb/stb_image.h>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/io/image_io.h"
#include "vitrail/scene/scene.h"

namespace vitrail::scene {

NormalMap NormalMap::from_texels(int width, int height, std::vector<Vec3f> normals, Space space,
                                 const float object_to_world[9], std::string source) {
    if (width < 1 || height < 1 || normals.size() != static_cast<size_t>(width) * height)
        throw InputError(fmt::format("{}: a normal map needs width x height texels", source));
    for (const Vec3f& n : normals)
        if (!is_finite(n) || !(dot(n, n) > 0))
            throw InputError(
                fmt::format("{}: a normal map texel encodes no direction (a zero or non-finite normal)", source));
    NormalMap m;
    m.m_width = width;
    m.m_height = height;
    m.m_normals = std::move(normals);
    m.m_space = space;
    for (int i = 0; i < 9; ++i) m.m_object_to_world[i] = object_to_world[i];
    m.m_source = std::move(source);
    return m;
}

NormalMap NormalMap::load(const std::string& path, Space space, const float object_to_world[9]) {
    const std::string ext = std::filesystem::path(path).extension().string();
    check_regular_input(path, "normal map");
    ImageF img;
    if (ext == ".png" || ext == ".PNG" || ext == ".jpg" || ext == ".JPG" || ext == ".jpeg") {
        // 8-bit values as data (no sRGB decoding), through stb_image as the textures are read.
        int w = 0, h = 0, n = 0;
        if (!stbi_info(path.c_str(), &w, &h, &n))
            throw InputError(fmt::format("{}: not a readable PNG or JPEG image ({})", path, stbi_failure_reason()));
        if (static_cast<int64_t>(w) * h > (int64_t{1} << 28))
            throw InputError(fmt::format("{}: {} x {} texels is too many for a normal map", path, w, h));
        unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, 3);
        if (!px)
            throw InputError(fmt::format("{}: not a readable PNG or JPEG image ({})", path, stbi_failure_reason()));
        img = ImageF(w, h, 3);
        for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<float>(px[i]) / 255.0f;
        stbi_image_free(px);
    } else if (ext == ".exr" || ext == ".EXR") {
        std::vector<std::string> rgb = {"R", "G", "B"};
        img = io::read_exr(path, &rgb);
    } else {
        throw InputError(fmt::format("{}: a normal map must be a .png, .jpg or .exr image", path));
    }
    if (img.channels < 3) throw InputError(fmt::format("{}: a normal map needs 3 channels (R, G, B)", path));
    std::vector<Vec3f> n(static_cast<size_t>(img.width) * img.height);
    for (size_t i = 0; i < n.size(); ++i) {
        const float* c = img.data.data() + i * img.channels;
        n[i] = {2.0f * c[0] - 1.0f, 2.0f * c[1] - 1.0f, 2.0f * c[2] - 1.0f};
    }
    return from_texels(img.width, img.height, std::move(n), space, object_to_world, path);
}

Vec3f NormalMap::lookup(Vec2f uv) const {
    // Texel (x, y) has its centre at ((x + 0.5) / W, 1 - (y + 0.5) / H) (the textures' rule,
    // docs/materials.md, "Textures").
    const float fx = uv.x * m_width - 0.5f, fy = (1.0f - uv.y) * m_height - 0.5f;
    const float x0f = std::floor(fx), y0f = std::floor(fy);
    const float tx = fx - x0f, ty = fy - y0f;
    auto wrap = [](int64_t i, int n) { return static_cast<int>(((i % n) + n) % n); };
    const int x0 = wrap(static_cast<int64_t>(x0f), m_width), x1 = wrap(static_cast<int64_t>(x0f) + 1, m_width);
    const int y0 = wrap(static_cast<int64_t>(y0f), m_height), y1 = wrap(static_cast<int64_t>(y0f) + 1, m_height);
    auto at = [&](int x, int y) { return m_normals[static_cast<size_t>(y) * m_width + x]; };
    return (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) + (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
}

void NormalMap::apply(SurfacePoint& sp, Vec3f dpdu, Vec3f dpdv) const {
    const Vec3f t = lookup(sp.uv);
    Vec3f n;
    if (m_space == Space::kTangent) {
        // The identity texel (0, 0, z > 0) leaves the shading normal as it is, bit for bit.
        if (t.x == 0 && t.y == 0 && t.z > 0) return;
        const Vec3f N = sp.ns;
        // Gram-Schmidt: T along dp/du in the plane of N, B = N x T turned toward dp/dv.
        Vec3f T = dpdu - N * dot(N, dpdu);
        float lt = length(T);
        if (!(lt > 1e-12f) || !std::isfinite(lt)) {
            T = std::fabs(N.x) < 0.9f ? cross(N, Vec3f{1, 0, 0}) : cross(N, Vec3f{0, 1, 0});
            lt = length(T);
        }
        T = T / lt;
        Vec3f B = cross(N, T);
        if (dot(B, dpdv) < 0) B = -B;
        n = T * t.x + B * t.y + N * t.z;
    } else {
        const float* m = m_object_to_world;
        n = {m[0] * t.x + m[1] * t.y + m[2] * t.z, m[3] * t.x + m[4] * t.y + m[5] * t.z,
             m[6] * t.x + m[7] * t.y + m[8] * t.z};
    }
    const float len = length(n);
    if (!(len > 0) || !std::isfinite(len)) return;
    n = n / len;
    // The convention of interpolated normals (interpolate_surface): on the side of ng.
    sp.ns = dot(n, sp.ng) < 0 ? -n : n;
}

}  // namespace vitrail::scene
