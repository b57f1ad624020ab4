// Committing output files (core/paths.h write_file_atomically, used by every image, JSON and
// partition writer): complete or absent, never a temporary left, errors of write and close seen.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/paths.h"
#include "vitrail/core/error.h"
#include "vitrail/core/paths.h"
#include "vitrail/io/image_io.h"

using namespace vitrail;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) {
    const std::string d = test::temp_dir() + "/" + name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

size_t entries(const std::string& dir) {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
}

}  // namespace

TEST(OutputFiles, WritesAndReplacesLeavingNothingElse) {
    const std::string d = fresh_dir("atomic_ok");
    write_file_atomically(d + "/a.txt", "first");
    write_file_atomically(d + "/a.txt", {std::string_view("sec"), std::string_view("ond")});
    EXPECT_EQ(slurp(d + "/a.txt"), "second");
    EXPECT_EQ(entries(d), 1u);
    ImageF img(3, 2, 3);
    for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = float(i) / float(img.data.size());
    io::write_png8(d + "/i.png", img);
    io::write_exr(d + "/i.exr", img);
    std::vector<std::string> rgb = {"R", "G", "B"};
    EXPECT_EQ(io::read_exr(d + "/i.exr", &rgb).data, img.data);
    const ImageF png = io::read_png(d + "/i.png");
    EXPECT_EQ(png.width, 3);
    EXPECT_NEAR(png.data[5], img.data[5], 0.5f / 255.0f + 1e-6f);
    EXPECT_EQ(entries(d), 3u);
}

TEST(OutputFiles, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
    const std::string d = fresh_dir("atomic_full");
    write_file_atomically(d + "/a.txt", "old");
    // A file-size limit makes write() fail with EFBIG, as a full disk fails with ENOSPC.
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    rlimit small = old;
    small.rlim_cur = 1000;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string what;
    try {
        write_file_atomically(d + "/a.txt", std::string(5000, 'x'));
    } catch (const InputError& e) {
        what = e.what();
    }
    setrlimit(RLIMIT_FSIZE, &old);
    EXPECT_NE(what.find("a.txt: cannot write"), std::string::npos) << what;
    EXPECT_EQ(slurp(d + "/a.txt"), "old");
    EXPECT_EQ(entries(d), 1u);
}

// A process killed (SIGKILL) between naming its temporary and renaming it leaves
// target.tmp<pid>.<n>: the next write of that target removes it once that process is gone, and
// leaves alone a live process's temporary, another target's and other names.
TEST(OutputFiles, TheNextWriteRemovesAKilledWritersTemporary) {
    const std::string d = fresh_dir("atomic_stale");
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) _exit(0);
    ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // a pid no process has now
    const std::string stale = d + "/a.ckpt.tmp" + std::to_string(child) + ".3";
    const std::string live = d + "/a.ckpt.tmp" + std::to_string(::getppid()) + ".0";
    const std::string other = d + "/b.ckpt.tmp" + std::to_string(child) + ".0";
    const std::string odd = d + "/a.ckpt.tmpx.0";
    for (const auto& f : {stale, live, other, odd}) std::ofstream(f) << "partial";
    write_file_atomically(d + "/a.ckpt", "complete");
    EXPECT_EQ(slurp(d + "/a.ckpt"), "complete");
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(live)) << "a live process's temporary";
    EXPECT_TRUE(fs::exists(other)) << "another target's";
    EXPECT_TRUE(fs::exists(odd));
    EXPECT_EQ(entries(d), 4u);
}

TEST(OutputFiles, NeverReplacesAFolderOrAFifo) {
    const std::string d = fresh_dir("atomic_special");
    fs::create_directories(d + "/sub");
    ASSERT_EQ(::mkfifo((d + "/fifo").c_str(), 0644), 0);
    EXPECT_THROW(write_file_atomically(d + "/sub", "x"), InputError);
    EXPECT_THROW(write_file_atomically(d + "/fifo", "x"), InputError);
    EXPECT_THROW(write_file_atomically(d + "/no/such/x", "x"), InputError);
    EXPECT_TRUE(fs::is_fifo(d + "/fifo"));
    EXPECT_EQ(entries(d), 2u);
}
