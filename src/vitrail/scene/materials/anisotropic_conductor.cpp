// "anisotropic_conductor": a brushed or lathe-turned metal, anisotropic GGX (microfacet.h:
// Trowbridge-Reitz with alpha_x, alpha_y, Heitz 2014 eq. 85; visible-normal sampling) with the
// complex Fresnel (optics/conductor.h). Virtuelium's MetalW (Ward 1992, "Measuring and
// Modeling Anisotropic Reflection", SIGGRAPH, eq. 5a, with RMS slopes alpha_x, alpha_y) maps
// through ward_alpha_x/y = its tangent/bitangent values (alpha_GGX = alpha_Ward, as Walter et
// al. 2007 §5.2 compare Beckmann and GGX at the same alpha). The axes are the local frame's x
// and y (the renderer builds them from the normal, Duff et al. 2017; core/math.h Frame), turned
// by rotation_deg about the normal.
//
// | key                        | type                           | unit   | default | meaning                     |
// |----------------------------|--------------------------------|--------|---------|-----------------------------|
// | material, or eta and k     | library name / file; numbers   | -      | -       | optical constants n + i k   |
// | alpha_x, alpha_y           | numbers in [0, 1]              | -      | 0, alpha_x | GGX widths along x and y |
// | ward_alpha_x, ward_alpha_y | numbers in [0, 1]              | -      | -       | or Ward's RMS slopes        |
// | roughness                  | number in [0, 1]               | -      | -       | or isotropic, alpha = r^2   |
// | rotation_deg               | number in [-360, 360]          | degree | 0       | axes about the normal       |
// docs/materials.md, "anisotropic_conductor".
#include "vitrail/scene/material_loader.h"
#include "vitrail/scene/materials/microfacet_conductor.h"
#include "vitrail/scene/materials/optical_constants.h"
#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene::materials {

MaterialModelPtr parse_anisotropic_conductor(JsonObject& m, const ParseContext& c) {
    OpticalConstants nk = parse_optical_constants_entry(m, c.base_dir, c.name, false);
    const Anisotropy a = parse_anisotropy(m);
    return std::make_shared<MicrofacetConductor>("anisotropic_conductor", nk.ior, nk.owned, a.alpha_x, a.alpha_y,
                                                 a.rotation_rad);
}

}  // namespace vitrail::scene::materials
