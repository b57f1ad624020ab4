#pragma once
// Optical constants n + i k of a layer, a base or a metal in a material entry, given as one of
//   "material": a library name or a .csv/.yml file (material_loader.h, parse_optical_constants),
//   "ior": a real index (number or CSV), k = 0,
//   "eta" and "k": numbers or CSVs.
// Shared by the material files that stack or mix media (layered, varnished_diffuse,
// anisotropic_conductor, alloy). docs/materials.md.
#include <memory>
#include <string>

#include "vitrail/optics/ior.h"
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene::materials {

struct OpticalConstants {
    const optics::ComplexIor* ior = nullptr;          // never null after parsing
    std::shared_ptr<const optics::ComplexIor> owned;  // when built from ior / eta + k
    const optics::ComplexIor& operator*() const { return *ior; }
    const optics::ComplexIor* operator->() const { return ior; }
};

// `allow_real_ior`: accept "ior" (dielectrics, films); a metal takes "material" or "eta" + "k".
inline OpticalConstants parse_optical_constants_entry(JsonObject& o, const std::string& base_dir,
                                                      const std::string& name, bool allow_real_ior) {
    const int given = int(o.has("material")) + int(allow_real_ior && o.has("ior")) + int(o.has("eta") || o.has("k"));
    const char* forms =
        allow_real_ior ? "\"material\", \"ior\" or \"eta\" and \"k\"" : "\"material\" or \"eta\" and \"k\"";
    if (given != 1) o.fail(o.has("material") ? "material" : "eta", std::string("give exactly one of ") + forms);
    OpticalConstants c;
    if (o.has("material")) {
        c.ior = &parse_optical_constants(o, "material", base_dir);
        return c;
    }
    if (allow_real_ior && o.has("ior")) {
        c.owned = std::make_shared<optics::ComplexIor>(parse_real_spectrum(o, "ior", base_dir, true),
                                                       optics::IorSpectrum(0.0f), name);
    } else {
        optics::IorSpectrum eta = parse_real_spectrum(o, "eta", base_dir, true);
        optics::IorSpectrum k = parse_real_spectrum(o, "k", base_dir, false);
        c.owned = std::make_shared<optics::ComplexIor>(eta, k, name);
    }
    c.ior = c.owned.get();
    return c;
}

// m[key] as an array of objects (non-empty); each element's JsonObject (pointer /key/i) to `each`.
template <typename F>
void for_each_object(JsonObject& m, const std::string& key, F&& each) {
    const Json& a = m.required(key);
    if (!a.is_array() || a.empty()) m.fail(key, "expected a non-empty array of objects");
    for (size_t i = 0; i < a.size(); ++i) {
        if (!a[i].is_object()) m.fail(key + "/" + std::to_string(i), "expected an object");
        JsonObject o(a[i], m.file(), m.pointer() + "/" + key + "/" + std::to_string(i));
        each(o, i);
        o.finish();
    }
}

}  // namespace vitrail::scene::materials
