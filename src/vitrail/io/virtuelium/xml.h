#pragma once
// The XML subset Virtuelium's scene and data files are written in (docs/virtuelium.md, "Reading the
// files"): elements with attributes, names of letters and digits, values in double quotes
// (entities are not decoded), text between tags skipped, and <?...?>, <!...> and <!-- -->
// skipped. Anything else is an InputError "FILE:LINE: ..." (the file name as given).
#include <string>
#include <utility>
#include <vector>

namespace vitrail::io::virtuelium {

struct XmlElement {
    std::string name;
    int line = 0;                                                 // of the '<' that opens it
    std::vector<std::pair<std::string, std::string>> attributes;  // in file order
    std::vector<XmlElement> children;
    mutable std::vector<bool> used;  // per attribute: read through get()/has()

    // Virtuelium's look-up: case-sensitive; nullptr when absent. Marks the attribute as read.
    const std::string* find(const std::string& key) const;
    bool has(const std::string& key) const { return find(key) != nullptr; }
    // The names of the attributes nothing has read yet.
    std::vector<std::string> unread() const;
};

// Parses `text` (the content of `file`); the root element is returned.
XmlElement parse_xml(const std::string& text, const std::string& file);
// Reads and parses a file (a regular file, at most 256 MiB).
XmlElement read_xml_file(const std::string& path);

}  // namespace vitrail::io::virtuelium
