// End to end: `vitrail render --time-range` as a day in film (apps/vitrail/sequence.h): one
// exposure for the sequence by default, --exposure auto-per-frame, the contact sheet and the
// H.264 video, and the bad-input contract of their options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "support/cli.h"
#include "support/paths.h"
#include "vitrail/io/image_io.h"
#include "vitrail/io/video.h"

using namespace vitrail;
using vitrail::test::run_vitrail;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) { return test::fresh_scratch_dir("sequence_cli", name); }

double mean_of(const std::string& png) {
    const ImageF img = io::read_png(png);
    double s = 0;
    for (float v : img.data) s += v;
    return s / static_cast<double>(img.data.size());
}

const char* kDay = " --time-range 1250-06-21T10:00:00+00:09 1250-06-21T20:00:00+00:09 5h";
const char* kSmall = "render --width 48 --height 27 --spp 2 --quiet";

void expect_bad_input(const std::string& args, const std::string& needle) {
    const auto r = run_vitrail(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
}

}  // namespace

TEST(SequenceCli, OneExposureForTheDayUnlessPerFrame) {
    const std::string shared = fresh_dir("seq_shared"), own = fresh_dir("seq_own");
    auto r = run_vitrail(std::string(kSmall) + kDay + " --video none -o " + shared + "/d.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_vitrail(std::string(kSmall) + kDay + " --video none --exposure auto-per-frame -o " + own + "/d.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const std::string& d : {shared, own}) {
        for (const char* f : {"/d_0000.png", "/d_0001.png", "/d_0002.png", "/d_contact.png"})
            EXPECT_TRUE(fs::exists(d + f)) << d << f;
        EXPECT_FALSE(fs::exists(d + "/d_0003.png"));
        EXPECT_FALSE(fs::exists(d + "/d.mp4")) << "--video none";
    }
    // The shared exposure is the brightest frame's own (the highest auto EV100): that frame is
    // the same either way, every other one is darker or equal, and 20:00 (the sun at the
    // horizon) is much darker than its own auto exposure makes it.
    int same = 0;
    for (const char* f : {"/d_0000.png", "/d_0001.png", "/d_0002.png"}) {
        const double m_shared = mean_of(shared + f), m_own = mean_of(own + f);
        EXPECT_LE(m_shared, m_own + 1e-6) << f;
        same += std::abs(m_shared - m_own) < 1e-6;
    }
    EXPECT_EQ(same, 1);
    EXPECT_LT(mean_of(shared + "/d_0002.png"), 0.5 * mean_of(own + "/d_0002.png"));
}

TEST(SequenceCli, ContactSheetHasAThumbnailAndAnHourPerFrame) {
    const std::string dir = fresh_dir("seq_sheet");
    const auto r = run_vitrail(std::string(kSmall) + kDay + " --video none -o " + dir + "/d.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ImageF sheet = io::read_png(dir + "/d_contact.png");
    // 3 frames: 2 columns, 2 rows of 48 x 27 thumbnails (never enlarged), a 6-pixel gap and a
    // label band of 7 font pixels plus two gaps (io/contact_sheet.h): "10:00" is 29 pixels wide
    // at scale 1, too wide for the thumbnail at scale 2.
    EXPECT_EQ(sheet.width, 6 + 2 * (48 + 6));
    EXPECT_EQ(sheet.height, 6 + 2 * (27 + 7 + 12));
    // The label band under the first frame holds white glyph pixels; the empty fourth cell
    // holds none.
    auto white_in = [&](int x0, int y0, int w, int h) {
        int n = 0;
        for (int y = y0; y < y0 + h; ++y)
            for (int x = x0; x < x0 + w; ++x) n += sheet.pixel(x, y)[0] > 0.9f;
        return n;
    };
    EXPECT_GT(white_in(6, 6 + 27 + 6, 48, 7), 20);
    EXPECT_EQ(white_in(6 + 54, 6 + 46 + 27 + 6, 48, 7), 0);
    // The frame's pixels are the thumbnail's (no downscale at this size).
    const ImageF f0 = io::read_png(dir + "/d_0000.png");
    EXPECT_NEAR(sheet.pixel(6 + 10, 6 + 10)[1], f0.pixel(10, 10)[1], 1.0 / 255);
}

TEST(SequenceCli, VideoThroughFfmpeg) {
    if (io::find_ffmpeg().empty()) GTEST_SKIP() << "ffmpeg is not installed (apt-get install ffmpeg)";
    const std::string dir = fresh_dir("seq_video");
    const auto r = run_vitrail(std::string(kSmall) + kDay + " --fps 2 -o " + dir + "/d.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string video = dir + "/d.mp4";
    ASSERT_TRUE(fs::exists(video)) << r.err;
    const std::string head = test::slurp(video).substr(0, 12);
    EXPECT_EQ(head.substr(4, 4), "ftyp") << "an MP4 file";
    // Nothing but the frames, the sheet and the video is left in the folder.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
    EXPECT_EQ(files, 5);
    // A video named on the command line.
    const std::string named = dir + "/day.mp4";
    ASSERT_EQ(
        run_vitrail(std::string(kSmall) + kDay + " --contact-sheet none --video " + named + " -o " + dir + "/e.png")
            .exit_code,
        0);
    EXPECT_TRUE(fs::exists(named));
    EXPECT_FALSE(fs::exists(dir + "/e_contact.png"));
}

TEST(SequenceCli, BadOptionsAreOneLineAndExitTwo) {
    const std::string dir = fresh_dir("seq_bad");
    expect_bad_input(std::string(kSmall) + kDay + " --fps 0 -o " + dir + "/d.png", "--fps");
    expect_bad_input(std::string(kSmall) + kDay + " --video " + dir + "/d.avi -o " + dir + "/d.png", "--video");
    expect_bad_input(std::string(kSmall) + kDay + " --contact-sheet " + dir + "/s.jpg -o " + dir + "/d.png",
                     "--contact-sheet");
    expect_bad_input(std::string(kSmall) + kDay + " --contact-sheet " + dir + "/missing/s.png -o " + dir + "/d.png",
                     "--contact-sheet");
    expect_bad_input(std::string(kSmall) + " --exposure auto-per-frame -o " + dir + "/d.png", "auto-per-frame");
    expect_bad_input(std::string(kSmall) + " --video none -o " + dir + "/d.png", "--video");
    EXPECT_TRUE(fs::is_empty(dir)) << "nothing written";
}
