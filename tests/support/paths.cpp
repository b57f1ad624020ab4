#include "support/paths.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vitrail::test {

std::string test_data(const std::string& relative) { return std::string(VITRAIL_TEST_DATA_DIR) + "/" + relative; }

std::string shared_dir() {
    std::error_code ec;
    return std::filesystem::is_directory(VITRAIL_SHARED_DIR, ec) ? std::string(VITRAIL_SHARED_DIR) : "";
}

std::string vitrail_exe() { return VITRAIL_EXE; }
std::string temp_dir() { return VITRAIL_TEST_TMP; }

std::string test_case_dir(const std::string& group) {
    const std::string p =
        temp_dir() + "/" + group + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(p);
    return p;
}

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

RunResult run_vitrail(const std::string& args) {
    static int counter = 0;
    const std::string base = temp_dir() + "/run" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const std::string cmd = "'" + vitrail_exe() + "' " + args + " >" + base + ".out 2>" + base + ".err";
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(base + ".out");
    r.err = slurp(base + ".err");
    std::filesystem::remove(base + ".out");
    std::filesystem::remove(base + ".err");
    return r;
}

std::string write_temp(const std::string& name, const std::string& text) {
    const std::string path = temp_dir() + "/" + name;
    std::ofstream(path) << text;
    return path;
}

}  // namespace vitrail::test
