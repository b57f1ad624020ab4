#include "render_photon_file.h"

#include <filesystem>

#include "output.h"
#include "render_checkpoint.h"
#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"
#include "vitrail/ddm/mpi_transport.h"

namespace vitrail::app {

void add_photon_file_options(CLI::App& cmd, PhotonFileArgs& a) {
    cmd.add_option("--save-photons", a.save,
                   "photon integrator: write the photon maps to FILE after the photon pass (see --load-photons)");
    cmd.add_option("--load-photons", a.load,
                   "photon integrator: read the photon maps of --save-photons FILE instead of tracing them (same "
                   "scene and photon settings; the image is bit-identical)");
}

void setup_photon_files(render::RenderOptions& ro, const PhotonFileArgs& a, const std::string& scene_arg,
                        const scene::Scene& scene, const DomainArgs& ddm, const std::string& output, bool sequence) {
    if (a.save.empty() && a.load.empty()) return;
    const char* opt = a.load.empty() ? "--save-photons" : "--load-photons";
    if (!a.save.empty() && !a.load.empty()) input_error("--save-photons and --load-photons: give one of them");
    if (scene.settings.integrator != scene::IntegratorKind::Photon)
        input_error("{}: only with the photon integrator (--integrator photon; sppm traces new photons every pass)",
                    opt);
    // The decomposition splits the photons among sub-domains and ranks: no process holds the
    // maps whole (docs/photon-mapping.md, "Saved photon maps").
    if (ddm.domains != 1 || ddm.memory_budget_mib > 0 || is_partition_folder(scene_arg) || ddm::launched_ranks() > 1)
        input_error("{}: not with a domain decomposition (--domains, --memory-budget, a partition folder, MPI)", opt);
    if (sequence) input_error("{}: not with --time-range (every frame's sun traces other photons)", opt);
    if (!a.save.empty()) {
        check_output_file(a.save, "--save-photons");
        std::error_code ec;
        if (std::filesystem::weakly_canonical(a.save, ec) == std::filesystem::weakly_canonical(output, ec))
            input_error("--save-photons {}: is the output image", a.save);
    } else {
        check_regular_input(a.load, "photon file");
    }
    ro.save_photons = a.save;
    ro.load_photons = a.load;
    ro.photon_scene_id = render_scene_fingerprint(scene_arg, scene);
}

}  // namespace vitrail::app
