#include "support/cli.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>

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

std::string fresh_scratch(const std::string& group, const std::string& name) {
    const std::string p = scratch(group, name);
    fs::remove_all(p);
    return p;
}

std::string fresh_scratch_dir(const std::string& group, const std::string& name) {
    const std::string p = fresh_scratch(group, name);
    fs::create_directories(p);
    return p;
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

std::string mpirun_vitrail(int ranks, int timeout_s) { return mpirun(ranks, timeout_s) + " '" + vitrail_exe() + "' "; }

std::string make_partition(const std::string& dir, int bays, int domains) {
    fs::remove_all(dir);
    const auto r = run_vitrail("partition --bays " + std::to_string(bays) + " --domains " + std::to_string(domains) +
                               " -q -o '" + dir + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return dir;
}

PartitionBytes partition_bytes(const std::string& dir) {
    const auto j = nlohmann::json::parse(slurp(dir + "/partition.json"));
    PartitionBytes b;
    for (const auto& s : j.at("sub_models")) {
        b.total += s.at("resident_bytes").get<double>();
        b.largest = std::max(b.largest, s.at("resident_bytes").get<double>());
    }
    return b;
}

int lines_with(const std::string& text, const std::string& needle) {
    std::istringstream in(text);
    int n = 0;
    for (std::string line; std::getline(in, line);)
        if (line.find(needle) != std::string::npos) ++n;
    return n;
}

}  // namespace vitrail::test
