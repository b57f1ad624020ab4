// Virtuelium's .mhdri spectral images (io/mhdri.h): the exact byte layout of its writer, the
// round trip, and malformed files refused with one line naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "support/paths.h"
#include "vitrail/core/error.h"
#include "vitrail/io/mhdri.h"

using namespace vitrail;
using namespace vitrail::io;
using vitrail::test::slurp;
using vitrail::test::temp_dir;

namespace {

std::string floats(std::initializer_list<float> v) {
    std::string s(v.size() * 4, '\0');
    std::memcpy(s.data(), std::data(v), s.size());
    return s;
}

std::string write_bytes(const std::string& name, const std::string& bytes) {
    const std::string p = temp_dir() + "/" + name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
}

// The InputError of reading `bytes` as a file (empty: none).
std::string read_error(const std::string& bytes) {
    const std::string p = write_bytes("mhdri_bad.mhdri", bytes);
    try {
        read_mhdri(p);
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.find(p), 0u) << m;                    // names the file first
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;  // one line
        return m;
    }
    return {};
}

}  // namespace

TEST(Mhdri, ChannelNames) {
    EXPECT_EQ(mhdri_channel_name(380.0f), "380nm");
    EXPECT_EQ(mhdri_channel_name(385.0f), "385nm");
    EXPECT_EQ(mhdri_channel_name(374.6875f), "374.6875nm");
    double l = 0;
    ASSERT_TRUE(parse_mhdri_channel_name("380nm", l));
    EXPECT_EQ(l, 380.0);
    ASSERT_TRUE(parse_mhdri_channel_name(" 412.5 nm ", l));
    EXPECT_EQ(l, 412.5);
    EXPECT_FALSE(parse_mhdri_channel_name("R", l));
    EXPECT_FALSE(parse_mhdri_channel_name("nm", l));
    EXPECT_FALSE(parse_mhdri_channel_name("-5nm", l));
    EXPECT_FALSE(parse_mhdri_channel_name("380nmx", l));
    EXPECT_FALSE(parse_mhdri_channel_name("380 um", l));
    EXPECT_TRUE(has_mhdri_extension("a/b.MHDRI"));
    EXPECT_FALSE(has_mhdri_extension("a/b.exr"));
}

// The bytes Virtuelium's MHDRImageParser::save writes: "MHDRI\n", "W\tH\tC\n", a name per line,
// then the float32 values pixel-interleaved, top row first.
TEST(Mhdri, WritesVirtueliumsExactLayout) {
    SpectralImage img(2, 1, {380.0f, 385.0f, 390.0f});
    const float v[6] = {0.5f, 1.0f, 1.5f, 2.0f, 2.5f, 3.0f};
    std::memcpy(img.data.data(), v, sizeof v);
    const std::string p = temp_dir() + "/mhdri_layout.mhdri";
    write_mhdri(p, img);
    const std::string expected =
        std::string("MHDRI\n2\t1\t3\n380nm\n385nm\n390nm\n") + floats({0.5f, 1.0f, 1.5f, 2.0f, 2.5f, 3.0f});
    EXPECT_EQ(slurp(p), expected);
    // Nothing but the file is left in the folder (temporary + rename).
    for (const auto& e : std::filesystem::directory_iterator(temp_dir()))
        EXPECT_EQ(e.path().filename().string().find("mhdri_layout.mhdri."), std::string::npos) << e.path();
}

TEST(Mhdri, RoundTripIsExact) {
    SpectralImage img(7, 5, {360.0f, 374.6875f, 512.3f, 829.9f});
    for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = std::ldexp(static_cast<float>(i) * 0.37f, -7) + 1e-30f;
    const std::string p = temp_dir() + "/mhdri_roundtrip.mhdri";
    write_mhdri(p, img);
    // "MHDRI\n" "7\t5\t4\n" "360nm\n" "374.6875nm\n" "512.3nm\n" "829.9nm\n", then 7 x 5 x 4 floats.
    EXPECT_EQ(std::filesystem::file_size(p), 6u + 6 + 6 + 11 + 8 + 8 + 7 * 5 * 4 * 4);
    const SpectralImage back = read_spectral_mhdri(p);
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.wavelengths_nm, img.wavelengths_nm);
    EXPECT_EQ(back.data, img.data);
    // Any channel names (another colour handler) through the generic reader.
    MhdriImage rgb;
    rgb.width = 1;
    rgb.height = 2;
    rgb.channels = {"R", "G", "B"};
    rgb.data = {1, 2, 3, 4, 5, 6};
    write_mhdri(p, rgb);
    const MhdriImage b = read_mhdri(p);
    EXPECT_EQ(b.channels, rgb.channels);
    EXPECT_EQ(b.data, rgb.data);
    EXPECT_THROW(read_spectral_mhdri(p), InputError);  // "R" is not a wavelength
}

TEST(Mhdri, ReadsWindowsLineEndingsAndSpaces) {
    const std::string p =
        write_bytes("mhdri_crlf.mhdri", std::string("MHDRI\r\n1 1  2\r\n400nm\r\n500nm\r\n") + floats({0.25f, 4.0f}));
    const SpectralImage s = read_spectral_mhdri(p);
    EXPECT_EQ(s.wavelengths_nm, (std::vector<float>{400.0f, 500.0f}));
    EXPECT_EQ(s.data, (std::vector<float>{0.25f, 4.0f}));
}

TEST(Mhdri, MalformedFilesAreOneLineNamingTheFile) {
    const std::string body = floats({1, 2});
    EXPECT_NE(read_error("").find("not an .mhdri"), std::string::npos);
    EXPECT_NE(read_error("P6\n1\t1\t2\n").find("not an .mhdri"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\n").find("second line"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\tx\t2\n").find("second line"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n-1\t1\t2\na\nb\n" + body).find("second line"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n0\t1\t2\na\nb\n" + body).find("out of range"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t99999999\na\n").find("out of range"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t99999999999999999999\n").find("second line"), std::string::npos);
    // Huge counts are refused by the file's size, before anything is allocated.
    EXPECT_NE(read_error("MHDRI\n1048576\t1048576\t65536\na\n").find("truncated"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1048576\t1048576\t1\na\n" + body).find("needs 4398046511104 bytes"),
              std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t2\na\n").find("channel name 2 of 2 is missing"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t2\na\nb\n" + floats({1})).find("needs 8 bytes"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t2\na\nb\n" + body + "x").find("the file has 9"), std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t2\n" + std::string(2000, 'a') + "\nb\n" + body).find("longer than"),
              std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t2\na\nb\n" + floats({1, NAN})).find("channel 'b' is not finite"),
              std::string::npos);
    EXPECT_NE(read_error("MHDRI\n1\t1\t2\na\nb\n" + floats({INFINITY, 1})).find("not finite"), std::string::npos);
    // Spectral reading: wavelengths that do not increase.
    const std::string p = write_bytes("mhdri_order.mhdri", "MHDRI\n1\t1\t2\n500nm\n400nm\n" + body);
    try {
        read_spectral_mhdri(p);
        ADD_FAILURE() << "decreasing wavelengths accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("strictly increase"), std::string::npos) << e.what();
    }
    // A missing file.
    EXPECT_THROW(read_mhdri(temp_dir() + "/mhdri_none.mhdri"), InputError);
}

TEST(Mhdri, WriterRefusesInconsistentImages) {
    MhdriImage m;
    m.width = 2;
    m.height = 1;
    m.channels = {"380nm"};
    m.data = {1.0f};  // 2 values expected
    const std::string p = temp_dir() + "/mhdri_refused.mhdri";
    std::filesystem::remove(p);
    EXPECT_THROW(write_mhdri(p, m), InputError);
    m.data = {1.0f, 2.0f};
    m.channels = {"a\nb"};
    EXPECT_THROW(write_mhdri(p, m), InputError);
    EXPECT_FALSE(std::filesystem::exists(p));
}
