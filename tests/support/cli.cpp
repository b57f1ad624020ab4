#include "support/cli.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "support/paths.h"

namespace vitrail::test {

namespace fs = std::filesystem;

std::string scratch(const std::string& group, const std::string& name) {
    static std::mutex m;
    static std::map<std::string, std::string> made;
    std::lock_guard<std::mutex> lock(m);
    auto it = made.find(group);
    if (it == made.end()) {
        const std::string d = temp_dir() + "/" + group + "_" + std::to_string(::getpid());
        fs::remove_all(d);
        fs::create_directories(d);
        it = made.emplace(group, d).first;
    }
    return name.empty() ? it->second : it->second + "/" + name;
}

int shell(const std::string& cmd) {
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int bash(const std::string& script) {
    std::string q;
    for (char c : script) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
    return shell("bash -c '" + q + "'");
}

bool have_mpirun() { return shell("command -v mpirun >/dev/null 2>&1") == 0; }

const std::string& mpi_env() {
    static const std::string env =
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 ";
    return env;
}

std::string mpirun(int ranks, int timeout_s) {
    return mpi_env() + "timeout " + std::to_string(timeout_s) + " mpirun --oversubscribe --bind-to none -np " +
           std::to_string(ranks);
}

std::string mpirun_vitrail(int ranks, int timeout_s) {
    return mpirun(ranks, timeout_s) + " '" + vitrail_exe() + "' ";
}

int lines_with(const std::string& text, const std::string& needle) {
    std::istringstream in(text);
    int n = 0;
    for (std::string line; std::getline(in, line);)
        if (line.find(needle) != std::string::npos) ++n;
    return n;
}

}  // namespace vitrail::test
