#pragma once
// One function per subcommand, each in its own file (cmd_<name>.cpp). A subcommand's callback
// throws vitrail::InputError for bad input; main() turns that into one line and exit code 2.
#include <CLI/CLI.hpp>

namespace vitrail::app {

void add_render_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_generate_command(CLI::App& app);
void add_sun_command(CLI::App& app);
void add_fresnel_command(CLI::App& app);
void add_color_command(CLI::App& app);
void add_partition_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_exposure_command(CLI::App& app);

}  // namespace vitrail::app
