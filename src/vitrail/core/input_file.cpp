#include "vitrail/core/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vitrail/core/error.h"

namespace vitrail {

namespace {

const char* kind_of(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

[[noreturn]] void fail_stat(const std::string& path, const char* what, int err) {
    if (err == ENOENT || err == ENOTDIR) input_error("{}: {} not found (cannot open)", path, what);
    input_error("{}: cannot open {}: {}", path, what, std::strerror(err));
}

uint64_t check_stat(const std::string& path, const char* what, const struct stat& st, uint64_t max_bytes) {
    if (!S_ISREG(st.st_mode)) input_error("{}: {} is {}, not a regular file", path, what, kind_of(st.st_mode));
    const uint64_t size = static_cast<uint64_t>(st.st_size);
    if (size > max_bytes)
        input_error("{}: {} is {} bytes, more than the limit of {} bytes", path, what, size, max_bytes);
    return size;
}

}  // namespace

uint64_t check_regular_input(const std::string& path, const char* what, uint64_t max_bytes) {
    if (path.empty()) input_error("{}: empty path", what);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) fail_stat(path, what, errno);
    return check_stat(path, what, st, max_bytes);
}

std::string read_input_file(const std::string& path, const char* what, uint64_t max_bytes) {
    if (path.empty()) input_error("{}: empty path", what);
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) fail_stat(path, what, errno);
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) fail_stat(path, what, errno);
    const uint64_t size = check_stat(path, what, st, max_bytes);
    // A regular file: back to blocking reads.
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    std::string data(static_cast<size_t>(size), '\0');
    size_t got = 0;
    while (got < data.size()) {
        const ssize_t n = ::read(fd, data.data() + got, data.size() - got);
        if (n < 0) {
            if (errno == EINTR) continue;
            input_error("{}: cannot read {}: {}", path, what, std::strerror(errno));
        }
        if (n == 0) break;  // the file shrank while being read
        got += static_cast<size_t>(n);
    }
    data.resize(got);
    return data;
}

std::string read_text_input(const std::string& path, const char* what, uint64_t max_bytes) {
    std::string text = read_input_file(path, what, max_bytes);
    size_t line = 1, start = 0;
    while (start < text.size()) {
        const size_t nl = text.find('\n', start);
        const size_t end = nl == std::string::npos ? text.size() : nl;
        if (end - start > kMaxTextLineBytes)
            input_error("{}:{}: line longer than {} bytes (is this a {}?)", path, line, kMaxTextLineBytes, what);
        if (nl == std::string::npos) break;
        start = nl + 1;
        ++line;
    }
    return text;
}

}  // namespace vitrail
