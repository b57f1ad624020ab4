#include "vitrail/io/virtuelium/spectral_table.h"

#include <cmath>
#include <cstdlib>

#include "vitrail/core/error.h"

namespace vitrail::io::virtuelium {

double parse_number(const std::string& text, const std::string& file, const XmlElement& e, const std::string& key) {
    const char* s = text.c_str();
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (text.empty() || end == s || *end != '\0' || !std::isfinite(v))
        input_error("{}:{}: <{}> attribute '{}': '{}' is not a finite number", file, e.line, e.name, key, text);
    return v;
}

SpectralTable read_spectral_table(const std::string& path) {
    SpectralTable t;
    t.file = path;
    t.xml = read_xml_file(path);
    t.root = t.xml.name;
    for (const XmlElement& c : t.xml.children) {
        if (c.name != "entry")
            input_error("{}:{}: <{}> in a spectral table (expected <entry wavelength=...>)", path, c.line, c.name);
        const std::string* w = c.find("wavelength");
        if (!w) input_error("{}:{}: <entry> without a wavelength", path, c.line);
        const double nm = parse_number(*w, path, c, "wavelength");
        if (!(nm > 0)) input_error("{}:{}: wavelength {} nm must be positive", path, c.line, nm);
        if (!t.wavelengths.empty() && !(nm > t.wavelengths.back()))
            input_error("{}:{}: wavelength {} nm does not follow {} nm (entries must be sorted, increasing)", path,
                        c.line, nm, t.wavelengths.back());
        t.wavelengths.push_back(nm);
        t.entries.push_back(&c);
    }
    if (t.entries.empty()) input_error("{}: the table has no <entry> elements", path);
    return t;
}

std::vector<double> read_band_list(const std::string& path) {
    SpectralTable t = read_spectral_table(path);
    if (t.root != "wavelengths")
        input_error("{}:{}: a band list's root must be <wavelengths>, not <{}>", path, t.xml.line, t.root);
    if (t.wavelengths.size() < 2) input_error("{}: a band list needs at least two wavelengths", path);
    return t.wavelengths;
}

std::vector<double> resample_virtuelium(const std::vector<double>& wl, const std::vector<double>& v,
                                        const std::vector<double>& bands) {
    std::vector<double> out(bands.size(), 0.0);
    size_t c = 0;  // the entry the walk stands on
    const size_t last = wl.size() - 1;
    for (size_t i = 0; i < bands.size();) {
        if (c == last) {
            out[i++] = v[c];  // the quirk: also for bands between the last two entries
        } else if (wl[c] < bands[i]) {
            ++c;
        } else if (c == 0) {
            out[i++] = v[0];
        } else {
            const double f = (bands[i] - wl[c - 1]) / (wl[c] - wl[c - 1]);
            out[i++] = v[c - 1] * (1.0 - f) + v[c] * f;
        }
    }
    return out;
}

std::vector<double> table_field(const SpectralTable& t, const std::string& field, bool required) {
    std::vector<double> v;
    v.reserve(t.entries.size());
    for (const XmlElement* e : t.entries) {
        const std::string* s = e->find(field);
        if (!s) {
            if (required) input_error("{}:{}: <entry> has no '{}'", t.file, e->line, field);
            v.push_back(0.0);
        } else {
            v.push_back(parse_number(*s, t.file, *e, field));
        }
    }
    return v;
}

std::vector<double> resampled_field(const SpectralTable& t, const std::string& field, const std::vector<double>& bands,
                                    bool required) {
    return resample_virtuelium(t.wavelengths, table_field(t, field, required), bands);
}

}  // namespace vitrail::io::virtuelium
