#pragma once
// Virtuelium scenes (.xml) as vitrail scenes: loading for `vitrail render`, writing for
// `vitrail convert` (io/virtuelium/importer.h; docs/virtuelium.md).
#include <string>

#include "vitrail/io/virtuelium/importer.h"
#include "vitrail/scene/scene.h"
#include "vitrail/scene/scene_loader.h"

namespace vitrail::app {

// Imports the XML and loads the scene it describes (its notes printed one line each).
scene::Scene load_virtuelium_scene(const std::string& path, const scene::LoadOptions& options);
// Writes DIR/scene.json, DIR/meshes/*.obj, DIR/spectra/*.csv and DIR/virtuelium-notes.txt.
void write_converted_scene(const io::virtuelium::ImportedScene& imported, const std::string& dir);

}  // namespace vitrail::app
