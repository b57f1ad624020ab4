#include "vitrail/io/virtuelium/xml.h"

#include <cctype>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"

namespace vitrail::io::virtuelium {

const std::string* XmlElement::find(const std::string& key) const {
    used.resize(attributes.size(), false);
    for (size_t i = 0; i < attributes.size(); ++i)
        if (attributes[i].first == key) {
            used[i] = true;
            return &attributes[i].second;
        }
    return nullptr;
}

std::vector<std::string> XmlElement::unread() const {
    used.resize(attributes.size(), false);
    std::vector<std::string> r;
    for (size_t i = 0; i < attributes.size(); ++i)
        if (!used[i]) r.push_back(attributes[i].first);
    return r;
}

namespace {

class Parser {
public:
    Parser(const std::string& text, const std::string& file) : m_s(text), m_file(file) {}

    XmlElement document() {
        skip_misc();
        if (at_end()) fail("no root element");
        XmlElement root = element();
        skip_misc();
        if (!at_end()) fail("content after the root element");
        return root;
    }

private:
    [[noreturn]] void fail(const std::string& what) const { input_error("{}:{}: {}", m_file, m_line, what); }
    bool at_end() const { return m_pos >= m_s.size(); }
    char peek(size_t k = 0) const { return m_pos + k < m_s.size() ? m_s[m_pos + k] : '\0'; }
    void advance() {
        if (m_s[m_pos] == '\n') ++m_line;
        ++m_pos;
    }
    bool starts(const char* lit) const { return m_s.compare(m_pos, std::char_traits<char>::length(lit), lit) == 0; }
    void skip_space() {
        while (!at_end() && std::isspace(static_cast<unsigned char>(peek()))) advance();
    }
    void skip_until(const char* end, const char* what) {
        const int line = m_line;
        while (!at_end() && !starts(end)) advance();
        if (at_end()) {
            m_line = line;
            fail(std::string("unterminated ") + what);
        }
        for (size_t i = 0; end[i]; ++i) advance();
    }
    // Text, comments, <?...?> and <!...> between elements.
    void skip_misc() {
        for (;;) {
            while (!at_end() && peek() != '<') advance();  // text content is skipped
            if (at_end()) return;
            if (starts("<!--"))
                skip_until("-->", "comment");
            else if (starts("<?"))
                skip_until("?>", "<?...?>");
            else if (starts("<!"))
                skip_until(">", "<!...>");
            else
                return;
        }
    }
    std::string name(const char* what) {
        std::string n;
        while (!at_end() && std::isalnum(static_cast<unsigned char>(peek()))) {
            n += peek();
            advance();
        }
        if (n.empty()) {
            const char c = peek();
            fail(fmt::format("expected {} (letters and digits), found {}", what,
                             at_end() ? std::string("the end of the file") : fmt::format("'{}'", c)));
        }
        return n;
    }
    XmlElement element() {
        if (++m_depth > 256) fail("elements nested more than 256 deep");
        XmlElement e;
        e.line = m_line;
        advance();  // '<'
        e.name = name("an element name");
        for (;;) {
            skip_space();
            if (at_end()) fail(fmt::format("unterminated <{}>", e.name));
            if (peek() == '/' && peek(1) == '>') {
                advance();
                advance();
                --m_depth;
                return e;
            }
            if (peek() == '>') {
                advance();
                break;
            }
            const int line = m_line;
            std::string key = name(fmt::format("an attribute name in <{}>", e.name).c_str());
            skip_space();
            if (peek() != '=') fail(fmt::format("<{}>: attribute '{}' has no '=\"value\"'", e.name, key));
            advance();
            skip_space();
            if (peek() != '"') fail(fmt::format("<{}>: the value of '{}' must be in double quotes", e.name, key));
            advance();
            std::string value;
            while (!at_end() && peek() != '"') {
                value += peek();
                advance();
            }
            if (at_end()) {
                m_line = line;
                fail(fmt::format("<{}>: unterminated value of '{}'", e.name, key));
            }
            advance();
            for (const auto& a : e.attributes)
                if (a.first == key) {
                    m_line = line;
                    fail(fmt::format("<{}>: attribute '{}' given twice", e.name, key));
                }
            e.attributes.emplace_back(std::move(key), std::move(value));
        }
        // Children until the closing tag.
        for (;;) {
            skip_misc();
            if (at_end()) {
                m_line = e.line;
                fail(fmt::format("<{}> is never closed", e.name));
            }
            if (peek(1) == '/') {
                advance();
                advance();
                const std::string closing = name("an element name after '</'");
                if (closing != e.name)
                    fail(fmt::format("</{}> closes <{}> opened at line {}", closing, e.name, e.line));
                skip_space();
                if (peek() != '>') fail(fmt::format("expected '>' after </{}", closing));
                advance();
                --m_depth;
                return e;
            }
            e.children.push_back(element());
        }
    }

    const std::string& m_s;
    const std::string& m_file;
    size_t m_pos = 0;
    int m_line = 1;
    int m_depth = 0;
};

}  // namespace

XmlElement parse_xml(const std::string& text, const std::string& file) { return Parser(text, file).document(); }

XmlElement read_xml_file(const std::string& path) {
    return parse_xml(read_input_file(path, "Virtuelium XML file"), path);
}

}  // namespace vitrail::io::virtuelium
