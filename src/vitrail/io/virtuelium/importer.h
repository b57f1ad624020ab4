#pragma once
// Virtuelium scenes (version 2 XML) imported as vitrail scene JSON v1 (docs/virtuelium.md has
// the feature table and the unit rules). import_scene() reads the XML and every file it names
// and returns the equivalent scene JSON, the meshes (in memory, by the names the JSON gives
// them) and the spectral tables it wrote out (resampled onto the scene's band list); the scene
// loader (scene/scene_loader.h) builds the Scene from them, and `vitrail convert` writes them
// to a folder. Whatever cannot be imported is an InputError naming the file, the line and the
// element; features vitrail is still getting say "not supported yet".
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vitrail/geometry/mesh.h"

namespace vitrail::io::virtuelium {

struct TextFile {
    std::string name;  // relative to the scene JSON's folder, e.g. "spectra/rouge_value.csv"
    std::string text;
};

struct ImportedScene {
    nlohmann::json scene;                                  // scene JSON v1
    std::map<std::string, geometry::TriangleMesh> meshes;  // by the "file" of its "meshes" entry
    std::vector<TextFile> files;                           // the CSV files the JSON names
    std::vector<std::string> notes;                        // one line each: what was approximated
    // `vitrail render` options of a Spectrum colour handler (-o NAME.mhdri, --bins, --wavelengths);
    // a CIE handler is the scene's "render" keys (tonemap, colorspace, white_balance, adaptation).
    std::vector<std::string> render_options;
};

struct ImportOptions {
    // Folders a relative path is tried in, after the working directory and before the scene
    // file's folder and its parents (empty: none).
    std::vector<std::string> roots;
    // Trace every sample through the pixel's top-left corner, as Virtuelium traces its one ray
    // per pixel (camera "pixel_sampling": "corner"), for exact comparisons.
    bool pixel_corner = false;
};

ImportedScene import_scene(const std::string& path, const ImportOptions& options = {});

// True for a file name ending in .xml (case-insensitive): a Virtuelium scene.
bool is_virtuelium_scene(const std::string& path);

// The radiance of a plane source of power P, area A and band-normalised spectrum (docs/virtuelium.md,
// "Units and the mapping rules"): P s_i / (pi A), with s_i = S(lambda_i) / sum_j S(lambda_j).
std::vector<double> plane_source_radiance(double power, double area, const std::vector<double>& spectrum_at_bands);

}  // namespace vitrail::io::virtuelium
