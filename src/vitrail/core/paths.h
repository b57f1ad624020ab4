#pragma once
// Where vitrail finds its bundled data (data/ in the source tree): $VITRAIL_DATA_DIR, else
// <exe>/../share/vitrail/data, else the source tree it was built from.
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>

namespace vitrail {

const std::filesystem::path& data_dir();
// data_dir() / relative, with an InputError naming the path if it does not exist.
std::filesystem::path data_file(const std::string& relative);

// The folder for temporary files ($TMPDIR, else /tmp), checked to be a writable folder; an
// InputError naming `option` and TMPDIR otherwise.
std::filesystem::path writable_temp_dir(const std::string& option);

// Writes `bytes` to `target` atomically, the one way every writer of vitrail's outputs commits
// a file: the data go to an unnamed file in the target's folder (Linux O_TMPFILE), which is
// given a name (linkat) only once complete and then renamed over `target`, so a process killed
// mid-way leaves nothing behind, except when killed (SIGKILL) between the link and the rename,
// two system calls: that temporary is removed by the next write of `target`
// (remove_stale_temporaries). Where the file system has no O_TMPFILE, a named temporary
// (temp_path_for) is used instead. Errors of write and of close (a full disk) are InputErrors
// naming `target`; on any error nothing is left behind.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);
// The same with the file's content in consecutive parts (e.g. a header and a payload).
void write_file_atomically(const std::filesystem::path& target, std::initializer_list<std::string_view> parts);

// Writes a file atomically through a named temporary: `write` fills a temporary file next to
// `target`, which is then renamed over `target`. On any exception the temporary is removed.
// For writers that can only write to a path (prefer write_file_atomically).
template <typename F>
void write_atomically(const std::filesystem::path& target, F&& write);

// target.tmp<pid>.<n>: the name of a temporary of `target` (unique within this process).
std::filesystem::path temp_path_for(const std::filesystem::path& target);
void commit_temp(const std::filesystem::path& temp, const std::filesystem::path& target);
// Removes the temporaries of `target` (temp_path_for's names) whose process is no longer alive:
// a process killed between naming its temporary and renaming it leaves one (write_file_atomically
// and write_atomically call this first; so does removing a finished render's checkpoint).
void remove_stale_temporaries(const std::filesystem::path& target);

template <typename F>
void write_atomically(const std::filesystem::path& target, F&& write) {
    remove_stale_temporaries(target);
    const auto tmp = temp_path_for(target);
    try {
        write(tmp);
        commit_temp(tmp, target);
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw;
    }
}

}  // namespace vitrail
