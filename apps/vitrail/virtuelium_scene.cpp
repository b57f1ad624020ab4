#include "virtuelium_scene.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "vitrail/core/error.h"
#include "vitrail/core/log.h"
#include "vitrail/io/obj_writer.h"

namespace vitrail::app {
namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out.good()) input_error("{}: cannot write", p.string());
}

void write_files(const io::virtuelium::ImportedScene& imp, const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir / "spectra", ec);
    if (ec) input_error("{}: cannot create the folder: {}", (dir / "spectra").string(), ec.message());
    for (const auto& f : imp.files) write_text(dir / f.name, f.text);
}

// A scratch folder removed on every exit path.
struct TempDir {
    fs::path path;
    TempDir() {
        std::string tmpl = (fs::temp_directory_path() / "vitrail-virtuelium-XXXXXX").string();
        if (!::mkdtemp(tmpl.data()))
            input_error("cannot create a temporary folder in {}", fs::temp_directory_path().string());
        path = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

std::string notes_text(const io::virtuelium::ImportedScene& imp) {
    std::string t;
    for (const auto& n : imp.notes) t += n + "\n";
    if (!imp.render_options.empty()) {
        std::string opts;
        for (const auto& o : imp.render_options) opts += " " + o;
        t += "Virtuelium's colour handler: render with" + opts + "\n";
    }
    return t;
}

}  // namespace

scene::Scene load_virtuelium_scene(const std::string& path, const scene::LoadOptions& options) {
    const io::virtuelium::ImportedScene imp = io::virtuelium::import_scene(path);
    TempDir tmp;
    write_files(imp, tmp.path);
    scene::Scene s = scene::load_scene_json(imp.scene, path, tmp.path.string(), imp.meshes, options);
    for (const auto& n : imp.notes) log::note(n);
    if (!imp.render_options.empty()) {
        std::string opts;
        for (const auto& o : imp.render_options) opts += " " + o;
        log::note(fmt::format("{}: Virtuelium's colour handler: render with{}", path, opts));
    }
    s.source = path;
    return s;
}

void write_converted_scene(const io::virtuelium::ImportedScene& imp, const std::string& dir) {
    const fs::path d(dir);
    std::error_code ec;
    if (fs::exists(d, ec) && !fs::is_directory(d, ec)) input_error("-o {}: exists and is not a folder", dir);
    if (fs::exists(d / "scene.json", ec)) input_error("-o {}: already holds a scene.json (not overwritten)", dir);
    // Check the scene loads before anything is written (no files left behind on an error).
    {
        TempDir tmp;
        write_files(imp, tmp.path);
        scene::LoadOptions lo;
        scene::load_scene_json(imp.scene, dir + "/scene.json", tmp.path.string(), imp.meshes, lo);
    }
    const bool existed = fs::exists(d, ec);
    try {
        write_files(imp, d);
        fs::create_directories(d / "meshes", ec);
        if (ec) input_error("{}: cannot create the folder: {}", (d / "meshes").string(), ec.message());
        for (const auto& [file, mesh] : imp.meshes) {
            const fs::path obj = d / file;
            io::write_obj(obj.string(), mesh, obj.stem().string() + ".mtl");
        }
        write_text(d / "scene.json", imp.scene.dump(2) + "\n");
        write_text(d / "virtuelium-notes.txt", notes_text(imp));
    } catch (...) {
        if (!existed) fs::remove_all(d, ec);
        throw;
    }
}

}  // namespace vitrail::app
