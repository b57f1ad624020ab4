#include "vitrail/core/params.h"

#include <cmath>
#include <limits>

#include "vitrail/core/error.h"
#include "vitrail/core/input_file.h"

namespace vitrail {

namespace {

// nlohmann reports a number that overflows a double (1e400) as out_of_range.406 without a
// position; a second, SAX-only pass over the text finds where the parser stopped.
struct ErrorPosition : nlohmann::json_sax<Json> {
    size_t at = 0;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception&) override {
        at = position;
        return false;
    }
};

void line_column(const std::string& text, size_t byte, size_t& line, size_t& column) {
    line = 1;
    column = 1;
    const size_t end = std::min<size_t>(byte > 0 ? byte - 1 : 0, text.size());
    for (size_t i = 0; i < end; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
}

}  // namespace

Json parse_json_text(const std::string& text, const std::string& file) {
    try {
        return Json::parse(text);
    } catch (const Json::out_of_range& e) {
        ErrorPosition where;
        Json::sax_parse(text, &where);
        size_t line = 1, column = 1;
        line_column(text, where.at, line, column);
        std::string what = e.what();
        if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
        input_error("{}:{}:{}: malformed JSON: {}", file, line, column, what);
    } catch (const Json::parse_error& e) {
        // Byte offset -> line and column (1-based).
        size_t line = 1, column = 1;
        line_column(text, e.byte, line, column);
        std::string what = e.what();
        // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, column 5: ..."
        if (auto pos = what.rfind(": "); pos != std::string::npos) what = what.substr(pos + 2);
        input_error("{}:{}:{}: malformed JSON: {}", file, line, column, what);
    }
}

Json parse_json_file(const std::string& path) { return parse_json_text(read_input_file(path, "JSON file"), path); }

size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string nearest_word(const std::string& word, const std::vector<std::string>& candidates) {
    std::string best;
    size_t best_d = std::string::npos;
    for (const auto& c : candidates) {
        const size_t d = edit_distance(word, c);
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    // A plausible typo: at most a third of the word wrong (and at least one edit allowed).
    if (best_d == std::string::npos || best_d > std::max<size_t>(2, word.size() / 3)) return "";
    return best;
}

JsonObject::JsonObject(const Json& json, std::string file, std::string pointer)
    : m_json(json), m_file(std::move(file)), m_pointer(std::move(pointer)) {
    if (!m_json.is_object()) input_error("{}: {}: expected a JSON object", m_file, m_pointer.empty() ? "/" : m_pointer);
}

std::string JsonObject::where(const std::string& key) const { return fmt::format("{}: {}/{}", m_file, m_pointer, key); }

void JsonObject::fail(const std::string& key, const std::string& message) const {
    if (key.empty()) input_error("{}: {}: {}", m_file, m_pointer.empty() ? "/" : m_pointer, message);
    input_error("{}: {}", where(key), message);
}

bool JsonObject::has(const std::string& key) { return find(key) != nullptr; }

const Json* JsonObject::find(const std::string& key) {
    m_known.insert(key);
    auto it = m_json.find(key);
    return it == m_json.end() ? nullptr : &*it;
}

const Json& JsonObject::required(const std::string& key) {
    const Json* j = find(key);
    if (!j) fail("", fmt::format("missing required key '{}'", key));
    return *j;
}

static double as_number(const JsonObject& o, const std::string& key, const Json& j) {
    if (!j.is_number()) o.fail(key, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) o.fail(key, "expected a finite number");
    // vitrail computes in single precision: a number must also be finite as a float.
    if (std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max()))
        o.fail(key, fmt::format("{} is too large (beyond the single-precision range)", v));
    return v;
}

double JsonObject::number(const std::string& key) { return as_number(*this, key, required(key)); }
double JsonObject::number(const std::string& key, double fallback) {
    const Json* j = find(key);
    return j ? as_number(*this, key, *j) : fallback;
}
double JsonObject::number_in(const std::string& key, double fallback, double lo, double hi) {
    const double v = number(key, fallback);
    if (v < lo || v > hi) fail(key, fmt::format("value {} is outside [{}, {}]", v, lo, hi));
    return v;
}
int64_t JsonObject::integer_in(const std::string& key, int64_t fallback, int64_t lo, int64_t hi) {
    const Json* j = find(key);
    if (!j) return fallback;
    if (!j->is_number_integer()) fail(key, "expected an integer");
    if (j->is_number_unsigned() && j->get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
        fail(key, fmt::format("value {} is outside [{}, {}]", j->get<uint64_t>(), lo, hi));
    const int64_t v = j->get<int64_t>();
    if (v < lo || v > hi) fail(key, fmt::format("value {} is outside [{}, {}]", v, lo, hi));
    return v;
}
bool JsonObject::boolean(const std::string& key, bool fallback) {
    const Json* j = find(key);
    if (!j) return fallback;
    if (!j->is_boolean()) fail(key, "expected true or false");
    return j->get<bool>();
}
std::string JsonObject::string(const std::string& key) {
    const Json& j = required(key);
    if (!j.is_string()) fail(key, "expected a string");
    return j.get<std::string>();
}
std::string JsonObject::string(const std::string& key, const std::string& fallback) {
    return has(key) ? string(key) : fallback;
}
static Vec3f as_vec3(const JsonObject& o, const std::string& key, const Json& j) {
    if (!j.is_array() || j.size() != 3) o.fail(key, "expected an array of 3 numbers");
    Vec3f v;
    for (int i = 0; i < 3; ++i) {
        if (!j[i].is_number()) o.fail(key, "expected an array of 3 numbers");
        v[i] = j[i].get<float>();
        if (!std::isfinite(v[i])) o.fail(key, "expected finite numbers");
    }
    return v;
}
Vec3f JsonObject::vec3(const std::string& key) { return as_vec3(*this, key, required(key)); }
Vec3f JsonObject::vec3(const std::string& key, Vec3f fallback) {
    const Json* j = find(key);
    return j ? as_vec3(*this, key, *j) : fallback;
}
JsonObject JsonObject::object(const std::string& key) {
    const Json& j = required(key);
    if (!j.is_object()) fail(key, "expected a JSON object");
    return JsonObject(j, m_file, m_pointer + "/" + key);
}

void JsonObject::expect_keys(const std::vector<std::string>& keys) {
    m_known.insert(keys.begin(), keys.end());
    finish();
}

void JsonObject::finish() const {
    for (auto it = m_json.begin(); it != m_json.end(); ++it) {
        if (m_known.count(it.key())) continue;
        const std::string near = nearest_word(it.key(), {m_known.begin(), m_known.end()});
        if (near.empty()) fail(it.key(), "unknown key");
        fail(it.key(), fmt::format("unknown key (did you mean '{}'?)", near));
    }
}

}  // namespace vitrail
