#pragma once
// Helpers of the end-to-end tests of the executable (tests/cli): scratch files, shell commands
// and mpirun. The executable itself is run by run_vitrail (support/paths.h).
#include <string>

namespace vitrail::test {

// temp_dir()/GROUP_<pid>/name (name "": the folder), the folder created (and emptied of a run
// of the same pid) when first asked for in this process: ctest runs each test case as its own
// process, several at once, so each has its own folder.
std::string scratch(const std::string& group, const std::string& name = "");
// scratch(group, name) with whatever stood there removed (an output a test checks is new).
std::string fresh_scratch(const std::string& group, const std::string& name);
// fresh_scratch(group, name) made an empty folder.
std::string fresh_scratch_dir(const std::string& group, const std::string& name);

// Runs `cmd` with the shell (std::system) and returns its exit code (-1: it did not exit).
int shell(const std::string& cmd);
// Runs `script` as `bash -c 'script'` (quoted here) and returns its exit code.
int bash(const std::string& script);

// Whether mpirun is on the PATH: the MPI tests skip with a message without it (it comes with
// the MPI the build found).
bool have_mpirun();
// The environment an mpirun job of the tests needs (run as root, more ranks than cores), as
// assignments to put before a command: "OMPI_ALLOW_RUN_AS_ROOT=1 ... ".
const std::string& mpi_env();
// "ENV timeout SECONDS mpirun --oversubscribe --bind-to none -np RANKS" (no executable), for a
// shell command line; `timeout` kills a job that hangs (exit code 124).
std::string mpirun(int ranks, int timeout_s);
// mpirun(ranks, timeout_s) + " 'vitrail' ": append the arguments of the executable.
std::string mpirun_vitrail(int ranks, int timeout_s);

// `vitrail partition --bays BAYS --domains K -q` into the folder `dir`, emptied first (a
// failure of the running test if it fails); returns dir.
std::string make_partition(const std::string& dir, int bays, int domains);
// The sum and the largest of the sub-models' resident bytes in a partition folder.
struct PartitionBytes {
    double total = 0, largest = 0;
};
PartitionBytes partition_bytes(const std::string& dir);

// Lines of `text` that contain `needle`.
int lines_with(const std::string& text, const std::string& needle);

}  // namespace vitrail::test
