// Calendars, Julian days, ISO 8601 parsing and Delta T.
#include <gtest/gtest.h>

#include <cmath>

#include "vitrail/core/error.h"
#include "vitrail/sun/tables.h"
#include "vitrail/sun/time.h"

using namespace vitrail;
using namespace vitrail::sun;

// Reda & Andreas (2008) Table A4.1, copied to data/sun/spa/julian_day_examples.csv. Dates are
// UT; before 1582-10-15 they are Julian-calendar dates (the report's rule).
TEST(JulianDay, ReportTableA41) {
    const auto t = detail::read_text_table("sun/spa/julian_day_examples.csv");
    ASSERT_EQ(t.rows.size(), 16u);
    for (size_t i = 0; i < t.rows.size(); ++i) {
        CivilTime c;
        c.year = static_cast<int>(t.number(i, 0));
        c.month = static_cast<int>(t.number(i, 1));
        c.day = static_cast<int>(t.number(i, 2));
        c.hour = static_cast<int>(t.number(i, 3));
        c.minute = static_cast<int>(t.number(i, 4));
        c.second = t.number(i, 5);
        // The table prints JD to 0.1 day where the time is not a multiple of 2.4 h... all its
        // values are exact decimals of the inputs, so 1e-6 day is only float round-off.
        EXPECT_NEAR(julian_day_ut(c), t.number(i, 6), 1e-6) << to_string(c);
    }
}

// 1250-06-21 in the Julian calendar, by hand with Meeus eq. 7.1 (M = 6 > 2, so Y, M unchanged;
// B = 0 for the Julian calendar):
//   INT(365.25 * (1250 + 4716)) = INT(2179081.5) = 2179081
//   INT(30.6001 * (6 + 1))      = INT(214.2007)  = 214
//   JD = 2179081 + 214 + 21 + 0 - 1524.5 = 2177791.5 at 0h UT.
// Cross-check from Table A4.1's 837-04-10 (JD 2026871.8 at 07:12, i.e. 2026871.5 at 0h):
// 413 Julian years to 1250-04-10 contain 103 leap days (840..1248), so +150848 days gives
// 2177719.5, and 1250-04-10 -> 06-21 is 20 + 31 + 21 = 72 days: 2177791.5.
TEST(JulianDay, Medieval1250JulianByHand) {
    EXPECT_DOUBLE_EQ(julian_day(1250, 6, 21.0, false), 2177791.5);
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("1250-06-21T00:00:00Z")), 2177791.5);
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("1250-06-21T12:00:00+00:00"), Calendar::Julian), 2177792.0);
    // Read as proleptic Gregorian the same writing is 7 days earlier: the calendars differ by
    // INT(Y/100) - INT(Y/400) - 2 = 12 - 3 - 2 = 7 days in 1250.
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("1250-06-21T00:00:00Z", Calendar::Gregorian), Calendar::Gregorian),
                     2177791.5 - 7.0);
    // A local time with an offset: 14:00 at UTC+02:00 is 12:00 UT.
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("1250-06-21T14:00:00+02:00")), 2177792.0);
}

TEST(JulianDay, GregorianReformIsContiguous) {
    // Thursday 4 October 1582 (Julian) was followed by Friday 15 October 1582 (Gregorian).
    EXPECT_DOUBLE_EQ(julian_day(1582, 10, 4.0, false) + 1.0, julian_day(1582, 10, 15.0, true));
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("1582-10-15T00:00:00Z")), 2299160.5);
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("1582-10-04T00:00:00Z")), 2299159.5);
}

TEST(JulianDay, CalendarDateRoundTrips) {
    for (bool greg : {false, true}) {
        for (double jd = 0.25; jd < 2.6e6; jd += 12345.678) {
            const CalendarDate d = calendar_date(jd, greg);
            EXPECT_NEAR(julian_day(d.year, d.month, d.day, greg), jd, 1e-6) << jd << " greg " << greg;
        }
    }
    const CalendarDate d = calendar_date(2177791.5, false);
    EXPECT_EQ(d.year, 1250);
    EXPECT_EQ(d.month, 6);
    EXPECT_DOUBLE_EQ(d.day, 21.0);
    // Year 0 (1 BC): Julian-Gregorian difference is INT(0/100) - INT(0/400) - 2 = -2 days.
    EXPECT_DOUBLE_EQ(julian_day(0, 3, 1.0, true) - julian_day(0, 3, 1.0, false), 2.0);
}

TEST(Iso8601, ParsesOffsetsZuluFractionsAndNegativeYears) {
    CivilTime t = parse_iso8601("2003-10-17T12:30:30-07:00");
    EXPECT_EQ(t.year, 2003);
    EXPECT_EQ(t.month, 10);
    EXPECT_EQ(t.day, 17);
    EXPECT_EQ(t.hour, 12);
    EXPECT_EQ(t.minute, 30);
    EXPECT_DOUBLE_EQ(t.second, 30.0);
    EXPECT_EQ(t.utc_offset_min, -420);
    EXPECT_NEAR(julian_day_ut(t), 2452930.312847222, 1e-8);

    t = parse_iso8601("-0500-03-21T12:00:00+00:00");
    EXPECT_EQ(t.year, -500);
    EXPECT_EQ(t.utc_offset_min, 0);
    t = parse_iso8601("2000-01-01T12:00:00.250Z");
    EXPECT_DOUBLE_EQ(t.second, 0.25);
    EXPECT_DOUBLE_EQ(julian_day_ut(parse_iso8601("2000-01-01T12:00:00Z")), 2451545.0);
    t = parse_iso8601("2000-01-01T05:30:00+05:30");
    EXPECT_EQ(t.utc_offset_min, 330);
    EXPECT_DOUBLE_EQ(julian_day_ut(t), 2451544.5);
}

static std::string error_of(const std::string& s, Calendar c = Calendar::Auto) {
    try {
        parse_iso8601(s, c);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(Iso8601, RejectsBadInputWithTheField) {
    EXPECT_NE(error_of("2003-10-17T12:30:30").find("missing UTC offset"), std::string::npos);
    EXPECT_NE(error_of("2003-13-17T12:30:30Z").find("month 13"), std::string::npos);
    EXPECT_NE(error_of("2003-02-29T12:30:30Z").find("day 29"), std::string::npos);
    EXPECT_NE(error_of("2003-10-17T24:00:00Z").find("hour 24"), std::string::npos);
    EXPECT_NE(error_of("2003-10-17 12:30:30Z").find("'T'"), std::string::npos);
    EXPECT_NE(error_of("noon").find("year"), std::string::npos);
    EXPECT_NE(error_of("2003-10-17T12:30:30+25:00").find("offset"), std::string::npos);
    EXPECT_NE(error_of("2003-10-17T12:30:30Zjunk").find("unexpected"), std::string::npos);
    // 1500 is a leap year in the Julian calendar (the default before 1582) but not in the
    // Gregorian one; 1900 is not, 2000 is.
    EXPECT_EQ(error_of("1500-02-29T12:00:00Z"), "");
    EXPECT_NE(error_of("1500-02-29T12:00:00Z", Calendar::Gregorian), "");
    EXPECT_NE(error_of("1900-02-29T12:00:00Z"), "");
    EXPECT_EQ(error_of("2000-02-29T12:00:00Z"), "");
    EXPECT_EQ(parse_calendar("julian"), Calendar::Julian);
    EXPECT_THROW(parse_calendar("mayan"), InputError);
}

// Values of the Espenak & Meeus (2006) polynomials quoted in the data README (computed from
// the CSV independently), and the polynomials' constant terms.
TEST(DeltaT, EspenakMeeusValues) {
    EXPECT_NEAR(delta_t_seconds(1200.0), 736.4, 0.05);
    EXPECT_NEAR(delta_t_seconds(1250.5), 601.5, 0.05);
    EXPECT_NEAR(delta_t_seconds(1300.0), 491.9, 0.05);
    EXPECT_NEAR(delta_t_seconds(2000.0), 63.86, 1e-9);  // 1986-2005 piece, u = 0
    EXPECT_NEAR(delta_t_seconds(2005.0), 64.69, 1e-9);  // 2014 revision, u = 0
    EXPECT_NEAR(delta_t_seconds(2015.0), 67.62, 1e-9);  // 2014 revision, u = 0
    EXPECT_NEAR(delta_t_seconds(0.0), 10583.6, 1e-9);   // -500..500 piece, u = 0
    // Long-term parabola outside -1999..3000: -20 + 32 u^2, u = (y - 1820)/100.
    EXPECT_NEAR(delta_t_seconds(-3000.0), -20.0 + 32.0 * 48.2 * 48.2, 1e-6);
    // The pieces join within a fraction of a second (largest jump 0.25 s at 1600... and the
    // 2014/2006 switch at 2005: 64.69 vs 64.83).
    for (double y : {-500.0, 500.0, 1600.0, 1700.0, 1800.0, 1860.0, 1900.0, 1920.0, 1941.0, 1961.0, 1986.0, 2015.0})
        EXPECT_NEAR(delta_t_seconds(y - 1e-9), delta_t_seconds(y), 1.0) << y;
    // For a JD: 1250-06-21 Julian -> y = 1250 + 5.5/12.
    EXPECT_NEAR(delta_t_seconds_for_jd(2177792.0), delta_t_seconds(1250.0 + 5.5 / 12.0), 1e-9);
}

TEST(Iso8601, FormatRoundTrips) {
    for (const char* s : {"2003-10-17T12:30:30-07:00", "1250-06-21T12:00:00+00:00", "-0500-03-21T12:00:00+00:00",
                          "1582-10-15T00:00:00+01:00", "1582-10-04T23:59:59+00:00"}) {
        const CivilTime t = parse_iso8601(s);
        EXPECT_EQ(format_iso8601(julian_day_ut(t), t.utc_offset_min), s);
        EXPECT_EQ(to_string(t), s);
    }
    // 23:59:59.6 rounds into the next day (and month).
    EXPECT_EQ(format_iso8601(julian_day_ut(parse_iso8601("2001-01-31T23:59:59.6Z")), 0), "2001-02-01T00:00:00+00:00");
}
