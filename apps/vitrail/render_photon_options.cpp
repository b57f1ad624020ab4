#include <unistd.h>

#include "render_options.h"
#include "vitrail/core/error.h"

namespace vitrail::app {

void add_photon_options(CLI::App& cmd, PhotonArgs& a) {
    cmd.add_option("--photons", a.photons, "Photons per pass (photon, sppm)");
    cmd.add_option("--gather-radius", a.gather_radius, "Gather radius in m (0: automatic)");
    cmd.add_option("--caustic-radius", a.caustic_radius, "Caustic-map gather radius in m (0: as --gather-radius)");
    cmd.add_option("--knn", a.knn, "k nearest photons per estimate (0: fixed radius)");
    cmd.add_option("--final-gather", a.final_gather, "Final-gathering rays per camera hit (photon)");
    cmd.add_option("--alpha", a.alpha, "SPPM radius reduction alpha in (0,1)");
    cmd.add_option("--passes", a.passes, "SPPM: stop after N passes");
    cmd.add_option("--time-limit", a.time_limit, "Stop after the round (sppm: pass) during which S seconds elapsed");
    cmd.add_option("--noise-target", a.noise_target,
                   "Stop when the image's relative standard error falls below X (path, photon, direct: "
                   "adaptive per 8x8 tile up to --spp; sppm: passes)");
    cmd.add_option("--write-every", a.write_every, "SPPM: write an intermediate image every K passes");
}

void apply_photon_args(const PhotonArgs& a, scene::PhotonSettings& s) {
    if (a.photons) {
        if (!(*a.photons >= 1 && *a.photons <= 1e11)) input_error("--photons: {} is outside [1, 1e11]", *a.photons);
        // A pass stores at least one photon (48 bytes) per photon emitted: refuse what cannot fit.
        const double mem =
            static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
        if (mem > 0 && *a.photons * 48.0 > mem)
            input_error(
                "--photons: {:g} photons per pass need at least {:.1f} GiB for the photon map (48 bytes "
                "each), more than this machine's {:.1f} GiB of memory",
                *a.photons, *a.photons * 48.0 / 1073741824.0, mem / 1073741824.0);
        s.photons = static_cast<uint64_t>(*a.photons);
    }
    if (a.gather_radius) {
        if (!(*a.gather_radius >= 0) || !std::isfinite(*a.gather_radius))
            input_error("--gather-radius: {} must be >= 0 (0: automatic)", *a.gather_radius);
        s.gather_radius_m = static_cast<float>(*a.gather_radius);
    }
    if (a.caustic_radius) {
        if (!(*a.caustic_radius >= 0) || !std::isfinite(*a.caustic_radius))
            input_error("--caustic-radius: {} must be >= 0", *a.caustic_radius);
        s.caustic_radius_m = static_cast<float>(*a.caustic_radius);
    }
    if (a.knn) {
        if (*a.knn < 0 || *a.knn > 10000) input_error("--knn: {} is outside [0, 10000]", *a.knn);
        s.knn = *a.knn;
    }
    if (a.final_gather) {
        if (*a.final_gather < 0 || *a.final_gather > 4096)
            input_error("--final-gather: {} is outside [0, 4096]", *a.final_gather);
        s.final_gather_rays = *a.final_gather;
    }
    if (a.alpha) {
        if (!(*a.alpha > 0 && *a.alpha < 1)) input_error("--alpha: {} must be in (0, 1)", *a.alpha);
        s.alpha = static_cast<float>(*a.alpha);
    }
    if (a.passes) {
        if (*a.passes < 1) input_error("--passes: {} must be >= 1", *a.passes);
        s.passes = *a.passes;
    }
    if (a.time_limit) {
        if (!(*a.time_limit > 0) || !std::isfinite(*a.time_limit))
            input_error("--time-limit: {} must be > 0 seconds", *a.time_limit);
        s.time_limit_s = *a.time_limit;
    }
    if (a.noise_target) {
        if (!(*a.noise_target > 0 && *a.noise_target < 1))
            input_error("--noise-target: {} must be in (0, 1)", *a.noise_target);
        s.noise_target = *a.noise_target;
    }
    if (a.write_every) {
        if (*a.write_every < 1) input_error("--write-every: {} must be >= 1", *a.write_every);
        s.write_every = *a.write_every;
    }
}

}  // namespace vitrail::app
