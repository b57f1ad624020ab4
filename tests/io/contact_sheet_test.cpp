// The contact sheet's pieces (io/contact_sheet.h, core/bitmap_font.h): box-filtered reduction,
// grid layout and labels.
#include <gtest/gtest.h>

#include "vitrail/core/bitmap_font.h"
#include "vitrail/io/contact_sheet.h"

using namespace vitrail;

TEST(ContactSheet, DownscaleAveragesBoxes) {
    ImageF img(4, 2, 3);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x)
            for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] = static_cast<float>(x + 4 * y + c);
    const ImageF half = io::downscale(img, 2);
    ASSERT_EQ(half.width, 2);
    ASSERT_EQ(half.height, 1);
    // Box of x in {0,1}, y in {0,1}: (0 + 1 + 4 + 5) / 4 = 2.5 in channel 0.
    EXPECT_FLOAT_EQ(half.pixel(0, 0)[0], 2.5f);
    EXPECT_FLOAT_EQ(half.pixel(1, 0)[2], 4.5f + 2);
    EXPECT_EQ(io::downscale(img, 8).width, 4) << "never enlarged";
}

TEST(ContactSheet, GridAndLabels) {
    std::vector<ImageF> frames(5, ImageF(20, 10, 3));
    for (auto& f : frames) std::fill(f.data.begin(), f.data.end(), 0.5f);
    io::ContactSheetLayout layout;
    layout.gap = 2;
    layout.label_scale = 1;
    const ImageF sheet = io::contact_sheet(frames, {"1", "2", "3", "4", "5"}, layout);
    // ceil(sqrt(5)) = 3 columns, 2 rows; label band 7 + 2 gaps.
    EXPECT_EQ(sheet.width, 2 + 3 * 22);
    EXPECT_EQ(sheet.height, 2 + 2 * (10 + 11));
    EXPECT_FLOAT_EQ(sheet.pixel(2, 2)[0], 0.5f);
    EXPECT_FLOAT_EQ(sheet.pixel(1, 1)[0], 0.12f) << "paper between frames";
    EXPECT_THROW(io::contact_sheet(frames, {"one label"}, layout), std::invalid_argument);
}

TEST(BitmapFont, GlyphsAreDrawnWhereAndAsWideAsSaid) {
    EXPECT_EQ(text_width("12:00", 1), 5 * 6 - 1);
    EXPECT_EQ(text_width("12:00", 2), 2 * (5 * 6 - 1));
    ImageF img(40, 10, 3);
    const float white[3] = {1, 1, 1};
    draw_text(img, 1, 1, "1", white, 1);
    // The "1" glyph: its stem is column 2 of the glyph, rows 0..6; the base row is 3 wide.
    for (int row = 0; row < 7; ++row) EXPECT_EQ(img.pixel(1 + 2, 1 + row)[0], 1.0f) << row;
    EXPECT_EQ(img.pixel(1 + 0, 1 + 3)[0], 0.0f);
    int lit = 0;
    for (float v : img.data) lit += v > 0;
    EXPECT_EQ(lit, 3 * (7 + 1 + 2)) << "10 pixels of the 1 (stem 7, flag 1, base 2 besides the stem) x 3 channels";
    draw_text(img, 38, 8, "88", white, 3);  // mostly outside: clipped, no crash
}
