#include "vitrail/scene/materials/registry.h"

namespace vitrail::scene::materials {

// One line per material type: X(json_type_name). The file scene/materials/<name>.cpp defines
// MaterialModelPtr parse_<name>(JsonObject&, const ParseContext&). Order only decides the list
// printed in "unknown material type" messages.
#define VITRAIL_MATERIAL_TYPES(X) \
    X(diffuse)                    \
    X(thin_glass)                 \
    X(conductor)                  \
    X(dielectric)                 \
    X(rough_diffuse)              \
    X(pigment_layer)              \
    X(layered)                    \
    X(varnished_diffuse)          \
    X(anisotropic_conductor)      \
    X(alloy)                      \
    X(blend)                      \
    X(mix)                        \
    X(diffuse_transmission)

#define VITRAIL_DECLARE_PARSER(type) MaterialModelPtr parse_##type(JsonObject&, const ParseContext&);
VITRAIL_MATERIAL_TYPES(VITRAIL_DECLARE_PARSER)
#undef VITRAIL_DECLARE_PARSER

namespace {
#define VITRAIL_TYPE_ENTRY(type) Type{#type, &parse_##type},
constexpr Type kTypes[] = {VITRAIL_MATERIAL_TYPES(VITRAIL_TYPE_ENTRY)};
#undef VITRAIL_TYPE_ENTRY
}  // namespace

std::span<const Type> types() { return kTypes; }

const Type* find_type(const std::string& name) {
    for (const Type& t : kTypes)
        if (name == t.name) return &t;
    return nullptr;
}

}  // namespace vitrail::scene::materials
