#include "vitrail/core/paths.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "vitrail/core/config.h"
#include "vitrail/core/error.h"

namespace vitrail {
namespace fs = std::filesystem;

const fs::path& data_dir() {
    static const fs::path dir = [] {
        if (const char* env = std::getenv("VITRAIL_DATA_DIR"); env && *env) return fs::path(env);
        std::error_code ec;
        const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
        if (!ec) {
            const fs::path installed = exe.parent_path().parent_path() / "share" / "vitrail" / "data";
            if (fs::is_directory(installed, ec)) return installed;
        }
        return fs::path(VITRAIL_SOURCE_DATA_DIR);
    }();
    return dir;
}

fs::path data_file(const std::string& relative) {
    fs::path p = data_dir() / relative;
    std::error_code ec;
    if (!fs::exists(p, ec))
        input_error("bundled data file {} not found (set VITRAIL_DATA_DIR to vitrail's data/ folder)", p.string());
    return p;
}

fs::path temp_path_for(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    fs::path tmp = target;
    tmp += fmt::format(".tmp{}.{}", static_cast<long>(::getpid()), counter++);
    return tmp;
}

void remove_stale_temporaries(const fs::path& target) {
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    const std::string prefix = target.filename().string() + ".tmp";
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
        // <pid>.<n>, digits only.
        const size_t dot = name.find('.', prefix.size());
        if (dot == std::string::npos || dot == prefix.size() || dot + 1 == name.size()) continue;
        bool digits = true;
        for (size_t i = prefix.size(); i < name.size(); ++i)
            digits &= i == dot || (name[i] >= '0' && name[i] <= '9');
        if (!digits || dot - prefix.size() > 9) continue;
        const long pid = std::stol(name.substr(prefix.size(), dot - prefix.size()));
        if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
        if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
        std::error_code rm;
        fs::remove(it->path(), rm);
    }
}

void commit_temp(const fs::path& temp, const fs::path& target) {
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) input_error("{}: cannot write: {}", target.string(), ec.message());
}

fs::path writable_temp_dir(const std::string& option) {
    const char* env = std::getenv("TMPDIR");
    const fs::path dir = env && *env ? fs::path(env) : fs::path("/tmp");
    std::error_code ec;
    if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK | X_OK) != 0)
        input_error(
            "{}: the temporary folder '{}' (TMPDIR) is missing or not writable; set TMPDIR to a writable "
            "folder",
            option, dir.string());
    return dir;
}

namespace {

void write_all(int fd, std::initializer_list<std::string_view> parts, const fs::path& target) {
    for (std::string_view bytes : parts) {
        size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
            if (n < 0) {
                if (errno == EINTR) continue;
                input_error("{}: cannot write: {}", target.string(), std::strerror(errno));
            }
            done += static_cast<size_t>(n);
        }
    }
}

void close_checked(int fd, const fs::path& target) {
    if (::close(fd) != 0) input_error("{}: cannot write: {}", target.string(), std::strerror(errno));
}

}  // namespace

void write_file_atomically(const fs::path& target, std::string_view bytes) { write_file_atomically(target, {bytes}); }

void write_file_atomically(const fs::path& target, std::initializer_list<std::string_view> bytes) {
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    remove_stale_temporaries(target);
    // Never replace a folder, a device or a FIFO by a file.
    struct stat st {};
    if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
        input_error("{}: cannot write: exists and is not a regular file", target.string());
    int fd = ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
    if (fd >= 0) {
        // Unnamed until complete: a kill before linkat leaves nothing.
        const fs::path tmp = temp_path_for(target);
        try {
            write_all(fd, bytes, target);
            const std::string proc = fmt::format("/proc/self/fd/{}", fd);
            if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, tmp.c_str(), AT_SYMLINK_FOLLOW) != 0)
                input_error("{}: cannot write: {}", target.string(), std::strerror(errno));
        } catch (...) {
            ::close(fd);
            throw;
        }
        try {
            close_checked(fd, target);
            commit_temp(tmp, target);
        } catch (...) {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw;
        }
        return;
    }
    const int err = errno;
    if (err != EOPNOTSUPP && err != EISDIR && err != EINVAL && err != ENOENT)
        input_error("{}: cannot write: {}", target.string(), std::strerror(err));
    if (err == ENOENT && !fs::is_directory(folder))
        input_error("{}: cannot write: folder '{}' does not exist", target.string(), folder.string());
    // No O_TMPFILE here: a named temporary, removed on any error.
    write_atomically(target, [&](const fs::path& tmp) {
        const int f = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (f < 0) input_error("{}: cannot write: {}", target.string(), std::strerror(errno));
        try {
            write_all(f, bytes, target);
        } catch (...) {
            ::close(f);
            throw;
        }
        close_checked(f, target);
    });
}

}  // namespace vitrail
