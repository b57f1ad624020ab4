#pragma once
// What a SCENE argument may be: nothing (the built-in nave), a scene JSON file, or a bare model
// file (.obj .ply .gltf .glb ...).
#include <string>

#include "vitrail/scene/scene.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail::app {

struct SceneArgOptions {
    char up_axis = 'y';       // for bare models
    int bays = 6;             // for the built-in nave
    scene::LoadOptions load;  // record the load, or load without geometry (scene_loader.h)
};

scene::Scene load_scene_arg(const std::string& arg, const SceneArgOptions& options);

}  // namespace vitrail::app
