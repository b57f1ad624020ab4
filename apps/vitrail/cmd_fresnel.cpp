// vitrail fresnel: the exact Fresnel reflectances of one smooth interface (optics/fresnel.h).
//
//   vitrail fresnel (--n N [--k K] | --material NAME_OR_FILE --wavelength NM) --angle DEG
//                   [--outside N_OUT] [--json]
//
// --json prints exactly {"Rs": f, "Rp": f, "R": f, "T": f} on one line, with R = (Rs + Rp) / 2
// and T = 1 - R (R = 1 under total internal reflection); users' scripts parse it. Without
// --json a readable table. Bad input: one line on stderr, exit code 2.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "vitrail/core/error.h"
#include "vitrail/optics/fresnel.h"
#include "vitrail/optics/ior.h"
#include "vitrail/spectral/spectrum.h"

namespace vitrail::app {

namespace {

struct FresnelArgs {
    double n = 0.0, k = 0.0, wavelength_nm = 0.0, angle_deg = 0.0, outside = 1.0;
    std::string material;
    bool json = false;
    CLI::Option *n_opt = nullptr, *k_opt = nullptr, *material_opt = nullptr, *wavelength_opt = nullptr;
};

void run_fresnel(const FresnelArgs& a) {
    const bool by_value = a.n_opt->count() > 0;
    const bool by_material = a.material_opt->count() > 0;
    if (by_value == by_material)
        input_error("fresnel: give either --n (with optional --k) or --material with --wavelength ({})",
                    by_value ? "both were given" : "neither was given");
    if (by_material && a.k_opt->count() > 0) input_error("fresnel: --k goes with --n, not with --material");
    if (by_material && a.wavelength_opt->count() == 0) input_error("fresnel: --material needs --wavelength NM");
    if (by_value && a.wavelength_opt->count() > 0)
        input_error("fresnel: --wavelength goes with --material (with --n the index is given directly)");
    if (!(a.angle_deg >= 0.0 && a.angle_deg <= 90.0))
        input_error("fresnel: --angle {} deg is outside [0, 90]", a.angle_deg);
    if (!(a.outside > 0.0) || !std::isfinite(a.outside))
        input_error("fresnel: --outside {} must be a positive refractive index", a.outside);

    double n = a.n, k = a.k;
    if (by_material) {
        if (!(a.wavelength_nm > 0.0) || !std::isfinite(a.wavelength_nm))
            input_error("fresnel: --wavelength {} nm must be positive", a.wavelength_nm);
        // Optical constants are tabulated on vitrail's spectral grid (spectral/spectrum.h):
        // beyond it a value would be the grid's end value, not the material's.
        constexpr double lo = spectral::DenseSpectrum::kDenseMinNm, hi = spectral::DenseSpectrum::kDenseMaxNm;
        if (a.wavelength_nm < lo || a.wavelength_nm > hi)
            input_error("fresnel: --wavelength {} nm is outside the supported range {}-{} nm", a.wavelength_nm, lo, hi);
        const optics::ComplexIor& m = optics::named_material(a.material);
        n = m.n(static_cast<float>(a.wavelength_nm));
        k = m.k(static_cast<float>(a.wavelength_nm));
    }
    if (!(n > 0.0) || !std::isfinite(n)) input_error("fresnel: --n {} must be > 0", n);
    if (!(k >= 0.0) || !std::isfinite(k)) input_error("fresnel: --k {} must be >= 0", k);

    const double theta = a.angle_deg * 3.14159265358979323846 / 180.0;
    // cos(90 deg) is 6e-17 in double; grazing means exactly 0.
    const double cos_theta = a.angle_deg == 90.0 ? 0.0 : std::cos(theta);
    const optics::FresnelReflectance f = optics::fresnel_exact(cos_theta, a.outside, {n, k});
    const double r = f.total_internal_reflection ? 1.0 : f.r();
    const double t = 1.0 - r;

    if (a.json) {
        nlohmann::ordered_json j;
        j["Rs"] = f.rs;
        j["Rp"] = f.rp;
        j["R"] = r;
        j["T"] = t;
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("Fresnel reflectance of a smooth interface\n");
    std::printf("  incidence      %g deg, from a medium of index %g\n", a.angle_deg, a.outside);
    if (by_material)
        std::printf("  material       %s at %g nm: n = %.6g, k = %.6g\n", a.material.c_str(), a.wavelength_nm, n, k);
    else
        std::printf("  material       n = %.6g, k = %.6g\n", n, k);
    if (f.total_internal_reflection) std::printf("  total internal reflection\n");
    std::printf("  Rs (s, TE)     %.6f\n", f.rs);
    std::printf("  Rp (p, TM)     %.6f\n", f.rp);
    std::printf("  R  (average)   %.6f\n", r);
    std::printf("  T  (1 - R)     %.6f\n", t);
}

}  // namespace

void add_fresnel_command(CLI::App& app) {
    auto args = std::make_shared<FresnelArgs>();
    auto* cmd =
        app.add_subcommand("fresnel", "Fresnel reflectances (s, p, unpolarised) of a smooth interface onto n + ik");
    args->n_opt = cmd->add_option("--n", args->n, "Real refractive index n of the material");
    args->k_opt = cmd->add_option("--k", args->k, "Extinction coefficient k (default 0)");
    args->material_opt = cmd->add_option("--material", args->material,
                                         "Library name (metal/Au, gold, glass/BK7, ...) or a .csv/.yml file");
    args->wavelength_opt = cmd->add_option("--wavelength", args->wavelength_nm, "Wavelength in nm (with --material)");
    cmd->add_option("--angle", args->angle_deg, "Angle of incidence in degrees, 0-90")->required();
    cmd->add_option("--outside", args->outside, "Refractive index of the incident medium (default 1)");
    cmd->add_flag("--json", args->json, "Print {\"Rs\", \"Rp\", \"R\", \"T\"} as JSON");
    cmd->callback([args] { run_fresnel(*args); });
}

}  // namespace vitrail::app
