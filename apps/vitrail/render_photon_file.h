#pragma once
// `vitrail render --save-photons FILE` / `--load-photons FILE` (Virtuelium's --save-init): the
// photon integrator's global and caustic maps written after the photon pass, or read instead of
// tracing it (render/photon/photon_file.h; docs/photon-mapping.md, "Saved photon maps").
#include <string>

#include <CLI/CLI.hpp>

#include "render_options.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene.h"

namespace vitrail::app {

struct PhotonFileArgs {
    std::string save, load;
};
void add_photon_file_options(CLI::App& cmd, PhotonFileArgs& args);

// Checks the options against the render's (the photon integrator, no domain decomposition or
// MPI, no image sequence, paths) and sets ro's photon files and the scene's fingerprint.
// InputError (one line, exit 2) otherwise.
void setup_photon_files(render::RenderOptions& ro, const PhotonFileArgs& args, const std::string& scene_arg,
                        const scene::Scene& scene, const DomainArgs& ddm, const std::string& output, bool sequence);

}  // namespace vitrail::app
