#pragma once
// Scene format v1 material entries (docs/scene-format.md, "Materials"; docs/materials.md): one
// JSON object -> one Material. The "type" picks a parser from scene/materials/registry.h; this
// file reads what every material shares ("type", "emission", "two_sided"), rejects unknown keys,
// and offers the parsing helpers the material files share. Relative file names are resolved
// against base_dir.
#include <memory>
#include <string>

#include "vitrail/core/params.h"
#include "vitrail/optics/ior.h"
#include "vitrail/scene/material.h"
#include "vitrail/scene/texture.h"

namespace vitrail::scene {

Material parse_material(JsonObject& entry, const std::string& name, const std::string& base_dir);

// --- Helpers for the material files (scene/materials/*.cpp) -------------------------------------

// file, relative to base_dir unless absolute.
std::string resolve_path(const std::string& file, const std::string& base_dir);
// The file name ends with one of exts (lower-case, with the dot), case-insensitively.
bool has_extension(const std::string& file, std::initializer_list<const char*> exts);
// m[key]: a library name (metal/Au, gold, glass/BK7, ...; did-you-mean on a typo) or a .csv / .yml
// file of optical constants. The returned reference lives as long as the process.
const optics::ComplexIor& parse_optical_constants(JsonObject& m, const std::string& key, const std::string& base_dir);
// m[key]: a real function of wavelength (eta, k, ior): a number or a CSV "wavelength_nm,value";
// > 0 when positive, else >= 0.
optics::IorSpectrum parse_real_spectrum(JsonObject& m, const std::string& key, const std::string& base_dir,
                                        bool positive);
// "roughness" in [0, 1], default 0 (smooth).
float parse_roughness(JsonObject& m);
// "filter" (nearest | bilinear) and "wrap" (repeat | clamp) of a texture object.
TextureFilter parse_filter(JsonObject& o, TextureFilter fallback);
TextureWrap parse_wrap(JsonObject& o, TextureWrap fallback);
// "wrap": a name (both axes) or [u, v]: the reflectance textures' form.
std::pair<TextureWrap, TextureWrap> parse_wrap_uv(JsonObject& o, TextureWrap fallback);
// m[key]: a reflectance spectrum (docs/scene-format.md, "Spectra") or {"texture": ..} (absent:
// the constant `fallback`). Values within [0, 1].
Reflectance parse_reflectance(JsonObject& m, const std::string& key, const std::string& base_dir, float fallback);

}  // namespace vitrail::scene
