// vitrail partition [SCENE] --domains K -o DIR: cuts a scene into K sub-domains (spatial kd
// split balanced by bytes, straddling triangles duplicated) and writes one sub-model file per
// sub-domain plus the directory file DIR/partition.json (docs/ddm.md).
#include <filesystem>

#include "cli_util.h"
#include "commands.h"
#include "scene_arg.h"
#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/ddm/replicated_file.h"

namespace vitrail::app {
namespace {

struct PartitionArgs {
    std::string scene;
    std::string output;
    int domains = 0;
    int bays = 6;
    std::string up_axis = "y";
    bool quiet = false;
};

void run_partition(const PartitionArgs& a) {
    log::set_quiet(a.quiet);
    if (a.domains < 1 || a.domains > 4096) input_error("--domains: {} is outside [1, 4096]", a.domains);
    if (a.up_axis != "y" && a.up_axis != "z") input_error("--up: expected y or z, got '{}'", a.up_axis);
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path out = a.output;
    if (fs::exists(out, ec) && !fs::is_directory(out, ec)) input_error("-o {}: exists and is not a folder", a.output);
    if (fs::is_directory(out, ec) && !fs::is_empty(out, ec) && !ddm::is_partition_dir(out))
        input_error("-o {}: the folder is not empty and holds no partition (refusing to write into it)", a.output);
    SceneArgOptions so;
    so.bays = a.bays;
    so.up_axis = a.up_axis[0];
    if (!a.scene.empty() && ddm::is_partition_dir(a.scene)) input_error("{}: already a partition folder", a.scene);
    scene::LoadRecord record;
    so.load.record = &record;
    scene::Scene scene = load_scene_arg(a.scene, so);
    ddm::Partition p = ddm::partition_scene(scene, a.domains);
    p.replicated = ddm::make_replicated_part(std::move(scene), std::move(record));
    p.directory.source = {
        {"scene", a.scene.empty() ? std::string() : fs::absolute(a.scene).lexically_normal().string()},
        {"bays", a.bays},
        {"up", a.up_axis}};
    ddm::write_partition(p, out);
    if (!a.quiet) std::fputs(ddm::describe_partition(out).c_str(), stdout);
}

}  // namespace

void add_partition_command(CLI::App& app) {
    auto a = std::make_shared<PartitionArgs>();
    auto* cmd =
        app.add_subcommand("partition", "Cut a scene into sub-domains for decomposed (out-of-core, MPI) rendering");
    cmd->add_option("scene", a->scene, "Scene JSON, or a bare model; none: the built-in nave");
    cmd->add_option("--domains", a->domains, "Number of sub-domains K")->required();
    cmd->add_option("-o,--output", a->output, "Output folder (partition.json + one .vsm file per sub-domain)")
        ->required();
    cmd->add_option("--bays", a->bays, "Bays of the built-in nave")->capture_default_str();
    cmd->add_option("--up", a->up_axis, "Up axis of a bare model file: y or z")->capture_default_str();
    cmd->add_flag("-q,--quiet", a->quiet, "No summary");
    cmd->callback([a] { run_partition(*a); });
}

}  // namespace vitrail::app
