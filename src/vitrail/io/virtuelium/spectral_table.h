#pragma once
// Virtuelium's spectral data files and its resampling rule (docs/virtuelium.md, "Units and the
// mapping rules"): any root element with <entry wavelength="nm" field="value" .../> children sorted by
// wavelength; a table is resampled onto the scene's band list by Virtuelium's rule, its
// last-interval quirk included.
#include <string>
#include <vector>

#include "vitrail/io/virtuelium/xml.h"

namespace vitrail::io::virtuelium {

struct SpectralTable {
    std::string file;
    std::string root;                 // the root element's name
    std::vector<double> wavelengths;  // strictly increasing (checked)
    std::vector<const XmlElement*> entries;
    XmlElement xml;  // owns the entries
};

// Reads a table (InputError "FILE:LINE: ..." on a bad entry or unsorted wavelengths).
SpectralTable read_spectral_table(const std::string& path);
// A band list: root <wavelengths>, strictly increasing, at least two bands.
std::vector<double> read_band_list(const std::string& path);

// Virtuelium's resampling of the table (wl, v) at `bands` (both increasing): linear between the
// entries on either side of a band; the first value below the table; and, once the walk has
// reached the last entry, the last value, also for bands between the last two entries (the
// last interval is not interpolated).
std::vector<double> resample_virtuelium(const std::vector<double>& wl, const std::vector<double>& v,
                                        const std::vector<double>& bands);

// The values of attribute `field` of every entry. A missing attribute reads as 0 (as in
// Virtuelium) unless `required`, when it is an InputError naming the file and the line.
std::vector<double> table_field(const SpectralTable& t, const std::string& field, bool required);
// table_field resampled onto the bands.
std::vector<double> resampled_field(const SpectralTable& t, const std::string& field, const std::vector<double>& bands,
                                    bool required);

// A number as Virtuelium reads it, but strict: the whole text must be a finite number.
// InputError "FILE:LINE: <element> attribute 'key': ..." otherwise.
double parse_number(const std::string& text, const std::string& file, const XmlElement& e, const std::string& key);

}  // namespace vitrail::io::virtuelium
