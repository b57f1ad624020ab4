// sun/time: ISO 8601 parsing, Julian days and their inverse. Input: one byte choosing the
// calendar, then the time text. A time that parses must come back from format_iso8601 and
// parse again to the same instant (to the second).
#include <cmath>
#include <string>

#include "common.h"
#include "vitrail/sun/time.h"

using namespace vitrail;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1 || size > 256) return 0;
    const sun::Calendar cal = static_cast<sun::Calendar>(data[0] % 3);
    const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
    fuzz::run([&] {
        const sun::CivilTime t = sun::parse_iso8601(text, cal);
        const double jd = sun::julian_day_ut(t, cal);
        fuzz::check(std::isfinite(jd), "julian_day_ut is finite");
        const double dt = sun::delta_t_seconds_for_jd(jd);
        fuzz::check(std::isfinite(dt), "Delta T is finite");
        (void)sun::to_string(t);
        // Round trip, where a double holds the instant to well under a second.
        if (std::abs(t.year) <= 100000) {
            const std::string again = sun::format_iso8601(jd, t.utc_offset_min, cal);
            const double jd2 = sun::julian_day_ut(sun::parse_iso8601(again, cal), cal);
            fuzz::check(std::abs(jd2 - jd) * 86400.0 <= 0.5 + 1e-3, "format_iso8601 -> parse_iso8601 round trip");
        }
    });
    return 0;
}
