#include "vitrail/io/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

extern char** environ;

namespace vitrail::io {

std::string find_ffmpeg() {
    const char* path = std::getenv("PATH");
    if (!path) return {};
    std::string dirs(path);
    size_t start = 0;
    while (start <= dirs.size()) {
        const size_t end = std::min(dirs.find(':', start), dirs.size());
        const std::string dir = dirs.substr(start, end - start);
        if (!dir.empty()) {
            const std::string candidate = dir + "/ffmpeg";
            if (::access(candidate.c_str(), X_OK) == 0) return candidate;
        }
        start = end + 1;
    }
    return {};
}

namespace {

bool write_all(int fd, const unsigned char* data, size_t n) {
    while (n > 0) {
        const ssize_t w = ::write(fd, data, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        data += w;
        n -= static_cast<size_t>(w);
    }
    return true;
}

}  // namespace

void write_h264(const std::string& path, const std::vector<ImageF>& frames, double fps) {
    namespace fs = std::filesystem;
    if (frames.empty()) throw std::invalid_argument("write_h264: no frames");
    if (!(fps > 0 && std::isfinite(fps))) throw std::invalid_argument("write_h264: fps must be positive");
    const std::string ffmpeg = find_ffmpeg();
    if (ffmpeg.empty()) throw std::runtime_error("ffmpeg is not installed (apt-get install ffmpeg)");
    const int w = frames[0].width, h = frames[0].height;
    const fs::path target(path);
    const fs::path tmp = target.parent_path() / fmt::format(".{}.tmp{}.mp4", target.filename().string(), ::getpid());

    const std::string size = fmt::format("{}x{}", w, h), rate = fmt::format("{}", fps);
    std::vector<std::string> args = {ffmpeg,
                                     "-hide_banner",
                                     "-loglevel",
                                     "error",
                                     "-y",
                                     "-f",
                                     "rawvideo",
                                     "-pix_fmt",
                                     "rgb24",
                                     "-s",
                                     size,
                                     "-framerate",
                                     rate,
                                     "-i",
                                     "pipe:0",
                                     "-vf",
                                     "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                     "-c:v",
                                     "libx264",
                                     "-pix_fmt",
                                     "yuv420p",
                                     "-movflags",
                                     "+faststart",
                                     "-f",
                                     "mp4",
                                     tmp.string()};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("ffmpeg: cannot create a pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);  // its status is the one line
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[0]);
    if (rc != 0) {
        ::close(fds[1]);
        throw std::runtime_error(fmt::format("cannot start {}", ffmpeg));
    }
    // A dying ffmpeg must not kill vitrail with SIGPIPE: the write fails and its status says why.
    struct sigaction ignore {
    }, previous{};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGPIPE, &ignore, &previous);
    bool ok = true;
    std::vector<unsigned char> row(size_t(w) * h * 3);
    for (const ImageF& f : frames) {
        if (f.width != w || f.height != h || f.channels != 3) {
            ok = false;
            break;
        }
        for (size_t i = 0; i < row.size(); ++i) {
            const float v = std::isfinite(f.data[i]) ? std::clamp(f.data[i], 0.0f, 1.0f) : 0.0f;
            row[i] = static_cast<unsigned char>(std::lround(v * 255.0f));
        }
        if (!write_all(fds[1], row.data(), row.size())) {
            ok = false;
            break;
        }
    }
    ::close(fds[1]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    ::sigaction(SIGPIPE, &previous, nullptr);
    std::error_code ec;
    if (!ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fs::remove(tmp, ec);
        throw std::runtime_error(fmt::format("{}: ffmpeg failed (status {})", path, status));
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw std::runtime_error(fmt::format("{}: cannot rename the video into place", path));
    }
}

}  // namespace vitrail::io
