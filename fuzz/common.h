#pragma once
// Shared by the libFuzzer targets (fuzz/README.md): a scratch folder per process for the
// readers that take a path, and the rule every target checks: bad input ends in an
// InputError (exit 2 in the executable). A crash, a sanitizer report, a hang, any other
// exception or a broken check() is a finding. VITRAIL_FUZZ_LENIENT=1 tolerates the last two
// (for a reader whose known findings are being fixed; crashes still count).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace vitrail::fuzz {

// A folder of this process under $TMPDIR (else /dev/shm, else /tmp), removed at exit.
const std::filesystem::path& scratch_dir();
// Writes `size` bytes to scratch_dir()/name (replacing the file); returns its path.
std::string write_file(const std::string& name, const uint8_t* data, size_t size);
// Aborts (a finding) with `what` when `ok` is false, unless lenient.
void check(bool ok, const char* what);
// The source tree's folder `relative` (e.g. "examples"), as configured by CMake.
std::filesystem::path source_path(const std::string& relative);

// Runs f(): an InputError is the expected end of bad input; any other exception is a finding.
template <typename F>
void run(F&& f);
// Aborts (a finding) unless lenient.
void unexpected_exception(const char* what);

}  // namespace vitrail::fuzz

#include "vitrail/core/error.h"

template <typename F>
void vitrail::fuzz::run(F&& f) {
    try {
        f();
    } catch (const vitrail::InputError&) {
    } catch (const std::exception& e) {
        unexpected_exception(e.what());
    } catch (...) {
        unexpected_exception("an exception that is not a std::exception");
    }
}
