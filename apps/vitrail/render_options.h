#pragma once
// `vitrail render` options of the photon-mapping integrators and of the domain decomposition,
// kept apart from cmd_render.cpp so each capability owns its options.
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "scene_arg.h"
#include "vitrail/render/film.h"
#include "vitrail/render/renderer.h"
#include "vitrail/scene/scene.h"

namespace vitrail::app {

struct PhotonArgs {
    std::optional<double> photons, gather_radius, caustic_radius, time_limit, noise_target, alpha;
    std::optional<int> knn, final_gather, passes, write_every;
};
void add_photon_options(CLI::App& cmd, PhotonArgs& args);
// Validates and copies the given options into the scene's settings (InputError on bad values).
void apply_photon_args(const PhotonArgs& args, scene::PhotonSettings& settings);

struct DomainArgs {
    int domains = 1;
    double memory_budget_mib = 0;  // 0: no budget
    std::string owners = "cost";   // MPI: sub-domain owners by cost or round-robin (docs/ddm.md "Owners")
    std::string exchange = "async";  // MPI: asynchronous or bulk-synchronous record exchange
    double exchange_window_kib = 16384;  // MPI, asynchronous: KiB in flight to one rank at most
};
void add_domain_options(CLI::App& cmd, DomainArgs& args);
// A scene argument that is a partition folder (vitrail partition).
bool is_partition_folder(const std::string& arg);
// The scene of a render: load_scene_arg, or the replicated part of a partition folder.
scene::Scene load_render_scene(const std::string& arg, const SceneArgOptions& so, const DomainArgs& args);
// Renders with the one driver (render::render) over the backend the options choose: the whole
// scene, or K sub-domains / a partition folder / MPI ranks (ddm::DomainBackend); nullptr on MPI
// ranks that do not write the image. stats.interrupted: stopped early by a signal.
std::unique_ptr<render::Film> render_with_domains(const scene::Scene& scene, const render::RenderOptions& ro,
                                                  const DomainArgs& args, render::RenderStats& stats);

}  // namespace vitrail::app
