#pragma once
// The material types of the scene format: one file per type in this folder (its parameters,
// parsing, scattering model and docs table together), one line per type in registry.cpp.
// How to add one: docs/architecture.md, "Adding a material".
#include <span>
#include <string>

#include "vitrail/core/params.h"
#include "vitrail/scene/material.h"

namespace vitrail::scene::materials {

// What a material's parser may need besides its JSON object.
struct ParseContext {
    const std::string& name;      // the material's name in the scene
    const std::string& base_dir;  // relative file names are resolved against it
};

// Reads the type's keys from `entry` (every key read is marked known; the caller rejects the
// others, reads "type", "emission" and "two_sided") and returns the model, or fails with
// entry.fail(key, message) (InputError "file: /json/pointer: message").
using Parser = MaterialModelPtr (*)(JsonObject& entry, const ParseContext& context);

struct Type {
    const char* name;  // the JSON "type"
    Parser parse;
};

// Every type, in the order of registry.cpp (the order of the "known types" list in messages).
std::span<const Type> types();
// nullptr when no type has this name.
const Type* find_type(const std::string& name);

}  // namespace vitrail::scene::materials
