#pragma once
// What io's EXR writers share: an OpenEXR output stream into memory (EXR files are encoded in
// memory and then committed with write_file_atomically, core/paths.h, like every other
// output), and the colour tag of their RGB channels.
#include <ImfHeader.h>
#include <ImfIO.h>

#include <cstring>
#include <string>

namespace vitrail::color {
class RgbColorSpace;
}

namespace vitrail::io {

// The `chromaticities` attribute of `space` (null: sRGB), image_io.h.
void add_chromaticities(Imf::Header& header, const color::RgbColorSpace* space);

class MemoryExrStream : public Imf::OStream {
public:
    MemoryExrStream() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        const size_t end = m_pos + static_cast<size_t>(n);
        if (end > m_data.size()) m_data.resize(end);
        std::memcpy(m_data.data() + m_pos, c, static_cast<size_t>(n));
        m_pos = end;
    }
    uint64_t tellp() override { return m_pos; }
    void seekp(uint64_t pos) override { m_pos = static_cast<size_t>(pos); }
    const std::string& bytes() const { return m_data; }

private:
    std::string m_data;
    size_t m_pos = 0;
};

}  // namespace vitrail::io
