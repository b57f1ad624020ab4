// Image error against a reference, for the quality benchmark (bench/quality.sh; issue 13):
//   bench_quality [--drop-top N] REF.exr IMG.exr [IMG.exr ...]
// Each EXR is linear RGB with sRGB primaries (what `vitrail render -o X.exr` writes); it is
// turned into CIE XYZ by the sRGB matrix (IEC 61966-2-1), a linear map, so the figures are
// those of the film's XYZ. For each image, one line:
//   relative RMSE of X, Y, Z = RMS(c - c_ref) / mean(c_ref), per pixel and over 8x8-pixel blocks
//   (block means compared: the noise a viewer sees at a distance);
//   RMS error of the chromaticity x, y (CIE 1931) over pixels with Y_ref > 1 % of the mean;
//   mean Y / mean Y_ref - 1 (the bias of the mean);
//   the share of the squared error of Y in the brightest 1 % and 5 % of the reference's pixels.
// --drop-top N leaves out the reference's N brightest pixels (each image takes the reference's
// values there): a firefly of the reference that no short render sees would otherwise be
// most of every image's error. Prints figures, never asserts.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "vitrail/io/image_io.h"

namespace {

using vitrail::ImageF;

struct Xyz {
    double x, y, z;
};

std::vector<Xyz> to_xyz(const ImageF& rgb) {
    std::vector<Xyz> out(size_t(rgb.width) * rgb.height);
    for (size_t i = 0; i < out.size(); ++i) {
        const double r = rgb.data[3 * i], g = rgb.data[3 * i + 1], b = rgb.data[3 * i + 2];
        out[i] = {0.4124564 * r + 0.3575761 * g + 0.1804375 * b, 0.2126729 * r + 0.7151522 * g + 0.0721750 * b,
                  0.0193339 * r + 0.1191920 * g + 0.9503041 * b};
    }
    return out;
}

// Means over blocks of k x k pixels (partial blocks at the edges dropped).
std::vector<Xyz> blocks(const std::vector<Xyz>& p, int w, int h, int k) {
    std::vector<Xyz> out;
    for (int by = 0; by + k <= h; by += k)
        for (int bx = 0; bx + k <= w; bx += k) {
            Xyz s{0, 0, 0};
            for (int y = by; y < by + k; ++y)
                for (int x = bx; x < bx + k; ++x) {
                    const Xyz& c = p[size_t(y) * w + x];
                    s.x += c.x, s.y += c.y, s.z += c.z;
                }
            out.push_back({s.x / (k * k), s.y / (k * k), s.z / (k * k)});
        }
    return out;
}

// Relative RMSE per channel.
Xyz rel_rmse(const std::vector<Xyz>& a, const std::vector<Xyz>& ref) {
    Xyz se{0, 0, 0}, m{0, 0, 0};
    for (size_t i = 0; i < a.size(); ++i) {
        se.x += (a[i].x - ref[i].x) * (a[i].x - ref[i].x);
        se.y += (a[i].y - ref[i].y) * (a[i].y - ref[i].y);
        se.z += (a[i].z - ref[i].z) * (a[i].z - ref[i].z);
        m.x += ref[i].x, m.y += ref[i].y, m.z += ref[i].z;
    }
    const double n = double(a.size());
    return {std::sqrt(se.x / n) / (m.x / n), std::sqrt(se.y / n) / (m.y / n), std::sqrt(se.z / n) / (m.z / n)};
}

double chroma_rms(const std::vector<Xyz>& a, const std::vector<Xyz>& ref) {
    double mean_y = 0;
    for (const Xyz& c : ref) mean_y += c.y / ref.size();
    double se = 0;
    size_t n = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        if (!(ref[i].y > 0.01 * mean_y)) continue;
        const double sr = ref[i].x + ref[i].y + ref[i].z, sa = a[i].x + a[i].y + a[i].z;
        const double xr = ref[i].x / sr, yr = ref[i].y / sr;
        const double xa = sa > 0 ? a[i].x / sa : 1.0 / 3, ya = sa > 0 ? a[i].y / sa : 1.0 / 3;
        se += (xa - xr) * (xa - xr) + (ya - yr) * (ya - yr);
        ++n;
    }
    return n ? std::sqrt(se / n) : 0.0;
}

// The share of the squared luminance error in the pixels whose reference luminance is in the
// brightest fraction q (where the error of a sunlit interior's picture sits: bright windows
// and sun patches, their edges).
double bright_share(const std::vector<Xyz>& a, const std::vector<Xyz>& ref, double q) {
    std::vector<double> y(ref.size());
    for (size_t i = 0; i < ref.size(); ++i) y[i] = ref[i].y;
    std::vector<double> sorted = y;
    const size_t k = std::min(sorted.size() - 1, static_cast<size_t>((1.0 - q) * double(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    const double threshold = sorted[k];
    double all = 0, bright = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        const double e = (a[i].y - ref[i].y) * (a[i].y - ref[i].y);
        all += e;
        if (y[i] >= threshold) bright += e;
    }
    return all > 0 ? bright / all : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
    int first = 1;
    size_t drop = 0;
    if (argc > 2 && std::string(argv[1]) == "--drop-top") {
        drop = static_cast<size_t>(std::max(0, std::atoi(argv[2])));
        first = 3;
    }
    if (argc < first + 2) {
        std::fprintf(stderr, "usage: bench_quality [--drop-top N] REF.exr IMG.exr [IMG.exr ...]\n");
        return 2;
    }
    try {
        const ImageF ref_img = vitrail::io::read_exr(argv[first]);
        const auto ref = to_xyz(ref_img);
        std::vector<size_t> dropped(ref.size());
        for (size_t i = 0; i < dropped.size(); ++i) dropped[i] = i;
        drop = std::min(drop, dropped.size());
        std::partial_sort(dropped.begin(), dropped.begin() + static_cast<std::ptrdiff_t>(drop), dropped.end(),
                          [&](size_t a, size_t b) { return ref[a].y > ref[b].y; });
        dropped.resize(drop);
        const auto ref8 = blocks(ref, ref_img.width, ref_img.height, 8);
        double ref_mean = 0;
        for (const Xyz& c : ref) ref_mean += c.y / ref.size();
        std::printf("%-40s %7s %7s %7s | %7s %7s %7s | %8s | %8s | %6s %6s\n", "image", "rX", "rY", "rZ", "rX8", "rY8",
                    "rZ8", "dxy", "bias", "top1%", "top5%");
        for (int i = first + 1; i < argc; ++i) {
            const ImageF img = vitrail::io::read_exr(argv[i]);
            if (img.width != ref_img.width || img.height != ref_img.height || img.channels < 3) {
                std::fprintf(stderr, "%s: size or channels differ from the reference\n", argv[i]);
                return 2;
            }
            auto p = to_xyz(img);
            for (size_t k : dropped) p[k] = ref[k];
            const Xyz e = rel_rmse(p, ref), e8 = rel_rmse(blocks(p, img.width, img.height, 8), ref8);
            double mean = 0;
            for (const Xyz& c : p) mean += c.y / p.size();
            std::printf("%-40s %7.4f %7.4f %7.4f | %7.4f %7.4f %7.4f | %8.5f | %+8.4f | %6.3f %6.3f\n", argv[i], e.x, e.y,
                        e.z, e8.x, e8.y, e8.z, chroma_rms(p, ref), mean / ref_mean - 1, bright_share(p, ref, 0.01),
                        bright_share(p, ref, 0.05));
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    return 0;
}
