#pragma once
// Paths and process helpers for tests (compiled with the locations CMake knows).
#include <string>

namespace vitrail::test {

std::string test_data(const std::string& relative);  // tests/data/<relative>
std::string shared_dir();                            // ../shared beside the checkout ("" if absent)
std::string vitrail_exe();                           // the built executable
std::string temp_dir();                              // a scratch folder in the build tree
// temp_dir()/group/<the running test's name>, created: one folder per test (ctest may run the
// tests of one file in parallel processes).
std::string test_case_dir(const std::string& group);

struct RunResult {
    int exit_code = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};
// Runs the vitrail executable with `args` (shell-quoted by the caller where needed).
RunResult run_vitrail(const std::string& args);
// The whole content of a file ("" when it cannot be read).
std::string slurp(const std::string& path);
// Writes `text` to temp_dir()/name and returns the path.
std::string write_temp(const std::string& name, const std::string& text);

}  // namespace vitrail::test
