// ISO 8601 parsing, calendars, Julian days and Delta T (see time.h for the references).
#include "vitrail/sun/time.h"

#include <cctype>
#include <cmath>

#include "vitrail/core/error.h"
#include "vitrail/sun/tables.h"

namespace vitrail::sun {

namespace {

constexpr int kMinYear = -2000, kMaxYear = 6000;

// A tiny cursor over the time string; every failure names the field and the whole input.
struct Cursor {
    const std::string& s;
    size_t i = 0;
    [[noreturn]] void fail(const std::string& what) const {
        input_error("time '{}': {} (expected YYYY-MM-DDTHH:MM:SS+HH:MM or ...Z)", s, what);
    }
    bool at_end() const { return i >= s.size(); }
    char peek() const { return at_end() ? '\0' : s[i]; }
    void expect(char c, const char* field) {
        if (peek() != c) fail(fmt::format("expected '{}' {}", c, field));
        ++i;
    }
    // Exactly `n` digits (or at least n if !exact).
    long digits(int n, bool exact, const char* field) {
        size_t start = i;
        while (!at_end() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
        const size_t len = i - start;
        if (len < static_cast<size_t>(n) || (exact && len != static_cast<size_t>(n)) || len > 9)
            fail(fmt::format("bad {}", field));
        return std::stol(s.substr(start, len));
    }
};

}  // namespace

bool is_leap_year(int year, bool gregorian) {
    // Astronomical years: year 0 and -4 are leap years in both calendars (floor-mod).
    auto mod = [](int a, int b) { return ((a % b) + b) % b; };
    if (!gregorian) return mod(year, 4) == 0;
    return (mod(year, 4) == 0 && mod(year, 100) != 0) || mod(year, 400) == 0;
}

int days_in_month(int year, int month, bool gregorian) {
    static const int days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (month == 2 && is_leap_year(year, gregorian)) return 29;
    return days[month - 1];
}

bool uses_gregorian(int year, int month, int day, Calendar calendar) {
    switch (calendar) {
        case Calendar::Julian: return false;
        case Calendar::Gregorian: return true;
        case Calendar::Auto: break;
    }
    // Gregorian from Friday 1582-10-15 (Inter gravissimas); everything before is Julian.
    if (year != 1582) return year > 1582;
    if (month != 10) return month > 10;
    return day >= 15;
}

CivilTime parse_iso8601(const std::string& text, Calendar calendar) {
    Cursor c{text};
    CivilTime t;
    int sign = 1;
    if (c.peek() == '-' || c.peek() == '+') {
        sign = c.peek() == '-' ? -1 : 1;
        ++c.i;
    }
    t.year = sign * static_cast<int>(c.digits(4, false, "year (at least 4 digits)"));
    // The solar position algorithm (Reda & Andreas 2004, sun/spa.h) is stated valid for the
    // years -2000 to 6000: outside them the sun's position is not computed.
    if (t.year < kMinYear || t.year > kMaxYear)
        c.fail(fmt::format("year {} is outside the supported years {} to {}", t.year, kMinYear, kMaxYear));
    c.expect('-', "after the year");
    t.month = static_cast<int>(c.digits(2, true, "month"));
    c.expect('-', "after the month");
    t.day = static_cast<int>(c.digits(2, true, "day"));
    if (c.peek() != 'T' && c.peek() != 't') c.fail("expected 'T' between date and time");
    ++c.i;
    t.hour = static_cast<int>(c.digits(2, true, "hour"));
    c.expect(':', "after the hour");
    t.minute = static_cast<int>(c.digits(2, true, "minute"));
    c.expect(':', "after the minute");
    t.second = static_cast<double>(c.digits(2, true, "second"));
    if (c.peek() == '.' || c.peek() == ',') {
        ++c.i;
        const size_t start = c.i;
        while (!c.at_end() && std::isdigit(static_cast<unsigned char>(c.s[c.i]))) ++c.i;
        if (c.i == start) c.fail("bad fraction of a second");
        t.second += std::stod("0." + text.substr(start, c.i - start));
    }
    if (c.at_end()) c.fail("missing UTC offset (add Z or +HH:MM / -HH:MM)");
    if (c.peek() == 'Z' || c.peek() == 'z') {
        ++c.i;
        t.utc_offset_min = 0;
    } else if (c.peek() == '+' || c.peek() == '-') {
        const int osign = c.peek() == '-' ? -1 : 1;
        ++c.i;
        const int oh = static_cast<int>(c.digits(2, true, "offset hours"));
        int om = 0;
        if (c.peek() == ':') ++c.i;
        om = static_cast<int>(c.digits(2, true, "offset minutes"));
        if (oh > 18 || om > 59) c.fail("UTC offset out of range (at most +-18:00)");
        t.utc_offset_min = osign * (oh * 60 + om);
    } else {
        c.fail("bad UTC offset");
    }
    if (!c.at_end()) c.fail(fmt::format("unexpected text '{}' after the offset", text.substr(c.i)));
    if (t.month < 1 || t.month > 12) c.fail(fmt::format("month {} out of range 1-12", t.month));
    const bool greg = uses_gregorian(t.year, t.month, t.day, calendar);
    const int dim = days_in_month(t.year, t.month, greg);
    if (t.day < 1 || t.day > dim)
        c.fail(fmt::format("day {} out of range 1-{} for {:04d}-{:02d} in the {} calendar", t.day, dim, t.year, t.month,
                           greg ? "Gregorian" : "Julian"));
    if (t.hour > 23) c.fail(fmt::format("hour {} out of range 0-23", t.hour));
    if (t.minute > 59) c.fail(fmt::format("minute {} out of range 0-59", t.minute));
    if (t.second >= 61.0) c.fail("second out of range 0-60");
    return t;
}

Calendar parse_calendar(const std::string& name) {
    if (name == "auto") return Calendar::Auto;
    if (name == "julian") return Calendar::Julian;
    if (name == "gregorian") return Calendar::Gregorian;
    input_error("calendar '{}': expected auto, julian or gregorian", name);
}

std::string to_string(Calendar c) {
    switch (c) {
        case Calendar::Julian: return "julian";
        case Calendar::Gregorian: return "gregorian";
        case Calendar::Auto: break;
    }
    return "auto";
}

std::string to_string(const CivilTime& t) {
    const int off = std::abs(t.utc_offset_min);
    const std::string year = t.year < 0 ? fmt::format("-{:04d}", -t.year) : fmt::format("{:04d}", t.year);
    const std::string sec = t.second == std::floor(t.second) ? fmt::format("{:02d}", static_cast<int>(t.second))
                                                             : fmt::format("{:06.3f}", t.second);
    return fmt::format("{}-{:02d}-{:02d}T{:02d}:{:02d}:{}{}{:02d}:{:02d}", year, t.month, t.day, t.hour, t.minute, sec,
                       t.utc_offset_min < 0 ? '-' : '+', off / 60, off % 60);
}

double julian_day(int year, int month, double day_fraction, bool gregorian) {
    // Meeus (1998) eq. 7.1; Reda & Andreas (2008) eq. 4.
    double y = year, m = month;
    if (month <= 2) {
        y -= 1;
        m += 12;
    }
    double b = 0.0;
    if (gregorian) {
        const double a = std::floor(y / 100.0);
        b = 2.0 - a + std::floor(a / 4.0);
    }
    return std::floor(365.25 * (y + 4716.0)) + std::floor(30.6001 * (m + 1.0)) + day_fraction + b - 1524.5;
}

double julian_day_ut(const CivilTime& t, Calendar calendar) {
    const bool greg = uses_gregorian(t.year, t.month, t.day, calendar);
    const double day = t.day + (t.hour + (t.minute + t.second / 60.0) / 60.0) / 24.0;
    return julian_day(t.year, t.month, day, greg) - t.utc_offset_min / 1440.0;
}

CalendarDate calendar_date(double jd, bool gregorian) {
    // Meeus (1998) ch. 7, with floor for INT.
    const double z = std::floor(jd + 0.5);
    const double f = jd + 0.5 - z;
    double a = z;
    if (gregorian) {
        const double alpha = std::floor((z - 1867216.25) / 36524.25);
        a = z + 1.0 + alpha - std::floor(alpha / 4.0);
    }
    const double b = a + 1524.0;
    const double c = std::floor((b - 122.1) / 365.25);
    const double d = std::floor(365.25 * c);
    const double e = std::floor((b - d) / 30.6001);
    CalendarDate out{};
    out.day = b - d - std::floor(30.6001 * e) + f;
    out.month = static_cast<int>(e < 14.0 ? e - 1.0 : e - 13.0);
    out.year = static_cast<int>(out.month > 2 ? c - 4716.0 : c - 4715.0);
    return out;
}

std::string format_iso8601(double jd_ut, int utc_offset_min, Calendar calendar) {
    // Round to the second first so that 23:59:59.7 carries into the next day correctly.
    const double jd_local = std::floor((jd_ut + utc_offset_min / 1440.0) * 86400.0 + 0.5) / 86400.0;
    const bool greg = calendar == Calendar::Gregorian || (calendar == Calendar::Auto && jd_local >= 2299160.5);
    const CalendarDate d = calendar_date(jd_local, greg);
    CivilTime t;
    t.year = d.year;
    t.month = d.month;
    t.day = static_cast<int>(std::floor(d.day));
    long secs = std::lround((d.day - t.day) * 86400.0);
    if (secs >= 86400) secs = 86399;  // cannot happen after the rounding above; stay in the day
    t.hour = static_cast<int>(secs / 3600);
    t.minute = static_cast<int>(secs / 60 % 60);
    t.second = static_cast<double>(secs % 60);
    t.utc_offset_min = utc_offset_min;
    return to_string(t);
}

double decimal_year(int year, int month) { return year + (month - 0.5) / 12.0; }

static double eval_piece(const detail::DeltaTPiece& p, double y) {
    const double u = (y - p.u_offset) / p.u_scale;
    double s = 0.0;
    for (size_t k = p.c.size(); k-- > 0;) s = s * u + p.c[k];
    return s;
}

double delta_t_seconds(double y) {
    // Espenak (2014 revision, EclipseWise) from 2005 on; Espenak & Meeus (2006) before.
    for (const auto* pieces : {&detail::delta_t_pieces_2014(), &detail::delta_t_pieces_2006()})
        for (const auto& p : *pieces)
            if (y >= p.year_from && y < p.year_to) return eval_piece(p, y);
    // Long-term parabola of Morrison & Stephenson (2004) as used by the canon beyond its span.
    const double u = (y - 1820.0) / 100.0;
    return -20.0 + 32.0 * u * u;
}

double delta_t_seconds_for_jd(double jd_ut) {
    const CalendarDate d = calendar_date(jd_ut, jd_ut >= 2299160.5);
    return delta_t_seconds(decimal_year(d.year, d.month));
}

}  // namespace vitrail::sun
