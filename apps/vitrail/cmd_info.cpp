// vitrail info SCENE: validates a scene and summarises it (triangles, materials, lights,
// bounding box, estimated memory).
#include <cstdio>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "scene_arg.h"
#include "vitrail/ddm/partition.h"
#include "vitrail/core/log.h"

namespace vitrail::app {

namespace {

const char* material_type(const scene::Material& m) { return m.type_name(); }

}  // namespace

void add_info_command(CLI::App& app) {
    struct Args {
        std::string scene;
        std::string up = "y";
        bool json = false;
    };
    auto a = std::make_shared<Args>();
    auto* cmd = app.add_subcommand("info", "Validate a scene and summarise it");
    cmd->add_option("scene", a->scene, "Scene JSON or model file (none: the built-in nave)");
    cmd->add_option("--up", a->up, "Up axis of a bare model file: y or z")->capture_default_str();
    cmd->add_flag("--json", a->json, "Machine-readable JSON on stdout");
    cmd->callback([a] {
        log::set_quiet(true);
        if (!a->scene.empty() && ddm::is_partition_dir(a->scene)) {
            std::fputs(ddm::describe_partition(a->scene).c_str(), stdout);
            return;
        }
        SceneArgOptions so;
        so.up_axis = a->up.empty() ? 'y' : a->up[0];
        const scene::Scene s = load_scene_arg(a->scene, so);
        const int64_t film_bytes = int64_t(s.camera.width) * s.camera.height * 3 * 8;
        nlohmann::json j;
        j["scene"] = s.source;
        j["triangles"] = s.stats.triangles;
        j["vertices"] = s.stats.vertices;
        j["degenerate_triangles_skipped"] = s.stats.degenerate_skipped;
        j["emissive_triangles"] = s.stats.emissive_triangles;
        j["bounds_min"] = {s.bounds.lo.x, s.bounds.lo.y, s.bounds.lo.z};
        j["bounds_max"] = {s.bounds.hi.x, s.bounds.hi.y, s.bounds.hi.z};
        j["camera"] = {{"eye", {s.camera.eye.x, s.camera.eye.y, s.camera.eye.z}},
                       {"look_at", {s.camera.look_at.x, s.camera.look_at.y, s.camera.look_at.z}},
                       {"fov_deg", s.camera.fov_deg},
                       {"type", scene::to_string(s.camera.type)},
                       {"width", s.camera.width},
                       {"height", s.camera.height}};
        // fov_deg is kept for every kind (scripts read it); an orthographic camera's field is its window.
        if (s.camera.type == scene::CameraType::Orthographic) j["camera"]["view_height_m"] = s.camera.view_height_m;
        nlohmann::json mats = nlohmann::json::array();
        for (const auto& m : s.materials)
            mats.push_back({{"name", m.name}, {"type", material_type(m)}, {"emissive", m.emissive}});
        j["materials"] = mats;
        nlohmann::json lights = nlohmann::json::array();
        for (const auto& sun : s.suns)
            lights.push_back({{"type", "sun"},
                              {"direction", {sun.to_sun.x, sun.to_sun.y, sun.to_sun.z}},
                              {"angular_diameter_deg", 2 * sun.half_angle_rad * 180 / kPi}});
        if (s.environment.present) lights.push_back({{"type", "environment"}});
        if (!s.area_lights.empty()) lights.push_back({{"type", "area"}, {"triangles", s.area_lights.triangles.size()}});
        for (const auto& pl : s.local_lights.points) {
            nlohmann::json l = {{"type", pl.spot ? "spot" : "point"}, {"position", {pl.position.x, pl.position.y, pl.position.z}}};
            if (pl.spot) l["direction"] = {pl.axis.x, pl.axis.y, pl.axis.z};
            lights.push_back(l);
        }
        for (const auto& b : s.local_lights.beams)
            lights.push_back({{"type", "beam"},
                              {"direction", {b.direction.x, b.direction.y, b.direction.z}},
                              {"cross_section_m2", b.cross_section}});
        j["lights"] = lights;
        j["memory_bytes"] = {
            {"scene", s.memory_bytes()}, {"film", film_bytes}, {"total", s.memory_bytes() + film_bytes}};
        if (a->json) {
            std::printf("%s\n", j.dump(2).c_str());
            return;
        }
        std::printf("scene       %s\n", s.source.c_str());
        std::printf("triangles   %zu (%zu vertices; %zu degenerate skipped; %zu emissive)\n", s.stats.triangles,
                    s.stats.vertices, s.stats.degenerate_skipped, s.stats.emissive_triangles);
        std::printf("bounds      (%.3f, %.3f, %.3f) - (%.3f, %.3f, %.3f) m\n", s.bounds.lo.x, s.bounds.lo.y,
                    s.bounds.lo.z, s.bounds.hi.x, s.bounds.hi.y, s.bounds.hi.z);
        std::string field;
        if (s.camera.type == scene::CameraType::Orthographic)
            field = fmt::format(", window {:.3g} m high", s.camera.view_height_m);
        else if (s.camera.type != scene::CameraType::LatLong)
            field = fmt::format(", fov {:.1f} deg", s.camera.fov_deg);
        std::printf("camera      %s, %d x %d%s\n", scene::to_string(s.camera.type), s.camera.width, s.camera.height,
                    field.c_str());
        std::printf("materials   %zu\n", s.materials.size());
        for (const auto& m : s.materials)
            std::printf("  %-24s %s%s\n", m.name.c_str(), material_type(m), m.emissive ? " (emissive)" : "");
        size_t spots = 0;
        for (const auto& pl : s.local_lights.points) spots += pl.spot;
        std::string more;
        if (!s.area_lights.empty()) more += fmt::format(", {} emissive triangles", s.area_lights.triangles.size());
        if (s.local_lights.points.size() > spots) more += fmt::format(", {} point", s.local_lights.points.size() - spots);
        if (spots) more += fmt::format(", {} spot", spots);
        if (!s.local_lights.beams.empty()) more += fmt::format(", {} beam", s.local_lights.beams.size());
        std::printf("lights      %zu sun(s)%s%s\n", s.suns.size(), s.environment.present ? ", environment" : "",
                    more.c_str());
        std::printf("memory      %.1f MiB (scene %.1f, film %.1f)\n", (s.memory_bytes() + film_bytes) / 1048576.0,
                    s.memory_bytes() / 1048576.0, film_bytes / 1048576.0);
    });
}

}  // namespace vitrail::app
