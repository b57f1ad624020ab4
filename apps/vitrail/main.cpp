// vitrail: a spectral, physically based renderer for cultural-heritage interiors.
// The executable is a thin layer over the vitrail_* libraries (see docs/architecture.md).
#include <cstdio>
#include <exception>
#include <string>

#include "commands.h"
#include "vitrail/core/config.h"
#include "vitrail/core/error.h"
#include "vitrail/core/interrupt.h"
#include "vitrail/ddm/mpi_errors.h"

int main(int argc, char** argv) {
    CLI::App app{"vitrail " VITRAIL_VERSION
                 " - spectral physically based rendering of heritage interiors lit by the sun"};
    app.set_version_flag("--version", "vitrail " VITRAIL_VERSION);
    app.require_subcommand(1);
    // SIGINT/SIGTERM during a render: stop after the batch in flight (core/interrupt.h).
    app.parse_complete_callback([&app] {
        if (app.got_subcommand("render")) vitrail::core::install_interrupt_handlers();
    });
    vitrail::app::add_render_command(app);
    vitrail::app::add_info_command(app);
    vitrail::app::add_generate_command(app);
    vitrail::app::add_sun_command(app);
    vitrail::app::add_fresnel_command(app);
    vitrail::app::add_color_command(app);
    vitrail::app::add_partition_command(app);
    vitrail::app::add_convert_command(app);
    vitrail::app::add_exposure_command(app);
    const auto report = [&app](const std::string& line, int code) {
        return vitrail::ddm::report_error(line, code, app.got_subcommand("render"));
    };
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // Under mpirun the ranks agree on such errors: one line for the job (ddm/mpi_errors.h).
        return report(std::string("vitrail: error: ") + e.what() + " (see --help)", vitrail::kExitBadInput);
    } catch (const vitrail::ddm::JobError& e) {
        return e.exit_code();  // an MPI job's error, printed once by the rank that saw it
    } catch (const vitrail::core::Interrupted& e) {
        return report(std::string("vitrail: ") + e.what(), e.exit_code());
    } catch (const vitrail::InputError& e) {
        return report(std::string("vitrail: error: ") + e.what(), vitrail::kExitBadInput);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vitrail: internal error: %s\n", e.what());
        return vitrail::kExitBug;
    }
    return vitrail::kExitOk;
}
