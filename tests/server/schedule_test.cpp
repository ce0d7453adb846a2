// Recurrence: parsing schedule specs and their due times, against Unix times computed by hand
// (and checked with `date -u -d '2026-12-17 06:00 UTC' +%s`). UTC: no daylight saving time.

#include "adit/server/schedule.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::server {
namespace {

constexpr double kHour = 3600.0;
constexpr double kDay = 86400.0;
constexpr double kWeek = 7 * kDay;
// 2026-12-17 (a Thursday) 00:00 UTC.
constexpr double kDec17 = 1797465600.0;
constexpr double kDec17At0559 = kDec17 + 5 * kHour + 59 * 60;  // 1797487140
constexpr double kDec17At0600 = 1797487200.0;
constexpr double kDec18At0600 = 1797573600.0;
constexpr double kDec21At0600 = 1797832800.0;  // Monday

TEST(Recurrence, IntervalFormsParseInEveryAcceptedSpellingToACanonicalForm) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"every 8 h", "every 8 h"},
      {"every 8 hours", "every 8 h"},
      {"every 1 hour", "every 1 h"},
      {"EVERY 8 Hours", "every 8 h"},
      {"  every   30\tmin ", "every 30 min"},
      {"every 1 minute", "every 1 min"},
      {"every 90 minutes", "every 90 min"},
      {"every 8784 h", "every 8784 h"}};
  for (const auto& [spec, canonical] : cases) {
    const auto r = Recurrence::parse(spec);
    EXPECT_EQ(r.kind(), Recurrence::Kind::kInterval) << spec;
    EXPECT_EQ(r.to_string(), canonical) << spec;
    EXPECT_EQ(Recurrence::parse(r.to_string()), r) << spec;
    EXPECT_FALSE(r.weekday()) << spec;
  }
  EXPECT_EQ(Recurrence::parse("every 8 h").interval_s(), 8 * kHour);
  EXPECT_EQ(Recurrence::parse("every 90 minutes").interval_s(), 90 * 60.0);
  EXPECT_EQ(Recurrence::parse("every 1 min").interval_s(), 60.0);
  EXPECT_EQ(Recurrence::parse("every 8784 h").interval_s(), 366 * kDay);
}

TEST(Recurrence, AnIntervalIsDueAtCreationThenOneIntervalAfterEachTime) {
  const auto r = Recurrence::parse("every 8 h");
  EXPECT_EQ(r.first_due(kDec17At0559), kDec17At0559);
  EXPECT_EQ(r.next_due_after(kDec17At0600), kDec17At0600 + 8 * kHour);
  EXPECT_EQ(Recurrence::parse("every 30 min").next_due_after(kDec17At0559 + 0.25),
            kDec17At0559 + 0.25 + 1800.0);
}

TEST(Recurrence, DailyIsDueAtTheNextTimeOfDayStrictlyAfter) {
  const auto r = Recurrence::parse("every day at 06:00");
  EXPECT_EQ(r.kind(), Recurrence::Kind::kDaily);
  EXPECT_EQ(r.minute_of_day(), 360);
  EXPECT_EQ(r.to_string(), "every day at 06:00");
  // 2026-12-17 05:59 UTC -> 06:00 the same day; 06:00 exactly -> the next day.
  EXPECT_EQ(r.next_due_after(kDec17At0559), kDec17At0600);
  EXPECT_EQ(r.next_due_after(kDec17At0600 - 0.5), kDec17At0600);
  EXPECT_EQ(r.next_due_after(kDec17At0600), kDec18At0600);
  EXPECT_EQ(r.next_due_after(kDec17At0600 + 1), kDec18At0600);
  EXPECT_EQ(r.next_due_after(kDec17), kDec17At0600);
  // Created before 06:00: due that day; at 06:00 exactly or later: the next.
  EXPECT_EQ(r.first_due(kDec17At0559), kDec17At0600);
  EXPECT_EQ(r.first_due(kDec17At0600), kDec18At0600);
  // Across the year: 2026-12-31 23:30 UTC -> 2027-01-01 00:15 UTC.
  EXPECT_EQ(Recurrence::parse("every day at 00:15").next_due_after(1798759800.0), 1798762500.0);
  // Into a leap day: 2028-02-28 13:00 -> 2028-02-29 12:00.
  EXPECT_EQ(Recurrence::parse("every day at 12:00").next_due_after(1835355600.0), 1835438400.0);
  // One-digit hours, an explicit UTC, upper case: the same recurrence.
  EXPECT_EQ(Recurrence::parse("Every Day At 6:00 UTC"), r);
  EXPECT_EQ(Recurrence::parse("every day at 23:59").to_string(), "every day at 23:59");
  EXPECT_EQ(Recurrence::parse("every day at 0:05").to_string(), "every day at 00:05");
}

TEST(Recurrence, WeeklyIsDueOnItsWeekdayAtTheTimeStrictlyAfter) {
  const auto r = Recurrence::parse("every monday at 06:00");
  EXPECT_EQ(r.kind(), Recurrence::Kind::kWeekly);
  EXPECT_EQ(r.weekday(), 0);
  EXPECT_EQ(r.to_string(), "every monday at 06:00");
  EXPECT_EQ(Recurrence::parse(r.to_string()), r);
  // Thursday 2026-12-17 05:59 -> Monday 2026-12-21 06:00.
  EXPECT_EQ(r.next_due_after(kDec17At0559), kDec21At0600);
  EXPECT_EQ(r.first_due(kDec17At0559), kDec21At0600);
  // Monday 06:00 exactly -> the Monday after; Monday 2026-12-14 05:00 -> 06:00 that day.
  EXPECT_EQ(r.next_due_after(kDec21At0600), kDec21At0600 + kWeek);
  EXPECT_EQ(r.next_due_after(1797228000.0 - kHour), 1797228000.0);
  // On its own weekday before the time: the same day (2026-12-17 is a Thursday).
  EXPECT_EQ(Recurrence::parse("every thursday at 06:00").next_due_after(kDec17At0559),
            kDec17At0600);
  EXPECT_EQ(Recurrence::parse("every thursday at 06:00").next_due_after(kDec17At0600),
            kDec17At0600 + kWeek);
  // Before 1970: Wednesday 1969-12-31 23:00 UTC is -3600.
  EXPECT_EQ(Recurrence::parse("every wednesday at 23:00").next_due_after(-7200.0), -3600.0);
  EXPECT_EQ(Recurrence::parse("every sunday at 12:30").weekday(), 6);
}

TEST(Recurrence, NextDueAfterARunSkipsWhatWasMissedAndKeepsThePhase) {
  const auto r = Recurrence::parse("every 8 h");
  // Run on time (seen 30 s late): next 8 h after the due time, not after the run.
  EXPECT_EQ(r.next_due(kDec17At0600, kDec17At0600 + 30), kDec17At0600 + 8 * kHour);
  // Down for 25 h: the runs due at +8, +16, +24 h are skipped; the next is +32 h.
  EXPECT_EQ(r.next_due(kDec17At0600, kDec17At0600 + 25 * kHour), kDec17At0600 + 32 * kHour);
  // Seen exactly at a due time: that one counts as missed, the next is strictly after.
  EXPECT_EQ(r.next_due(kDec17At0600, kDec17At0600 + 16 * kHour), kDec17At0600 + 24 * kHour);
  // A clock behind the due time: one interval after it.
  EXPECT_EQ(r.next_due(kDec17At0600, kDec17At0600 - 5), kDec17At0600 + 8 * kHour);
  const auto daily = Recurrence::parse("every day at 06:00");
  EXPECT_EQ(daily.next_due(kDec17At0600, kDec17At0600 + 2 * kDay + kHour), kDec17At0600 + 3 * kDay);
  EXPECT_EQ(daily.next_due(kDec17At0600, kDec17At0600 + 1), kDec18At0600);
}

TEST(Recurrence, NonFiniteTimesAreRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const char* spec : {"every 8 h", "every day at 06:00", "every friday at 07:00"}) {
    const auto r = Recurrence::parse(spec);
    EXPECT_THROW(static_cast<void>(r.next_due_after(nan)), std::invalid_argument) << spec;
    EXPECT_THROW(static_cast<void>(r.first_due(inf)), std::invalid_argument) << spec;
    EXPECT_THROW(static_cast<void>(r.next_due(0.0, -inf)), std::invalid_argument) << spec;
  }
}

TEST(Recurrence, BadSpecsAreRefusedQuotingThemSayingWhyAndListingTheForms) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"", "it is empty"},
      {"   ", "it is empty"},
      {"every", "it is incomplete"},
      {"every 8", "a unit (min, minutes, h, hours) must follow the count"},
      {"every day", "\"at HH:MM\" must follow \"day\""},
      {"daily at 06:00", "must start with \"every\""},
      {"every 0 h", "\"0\" is not a positive integer count"},
      {"every -3 h", "\"-3\" is not a positive integer count"},
      {"every 2.5 h", "\"2.5\" is not a positive integer count"},
      {"every 8h", "\"8h\" is not a positive integer count"},
      {"every 99999999999 min", "is not a positive integer count"},
      {"every 8 days", "\"days\" is not a unit"},
      {"every 8 h please", "unexpected words after the unit"},
      {"every 8785 h", "exceeds 366 days"},
      {"every day at 6", "\"6\" is not a time HH:MM"},
      {"every day at 06:5", "\"06:5\" is not a time HH:MM"},
      {"every day at 006:00", "is not a time HH:MM"},
      {"every day at 24:00", "\"24:00\" is not a time of day"},
      {"every day at 06:60", "is not a time of day"},
      {"every day 06:00", "\"at HH:MM\" must follow \"day\""},
      {"every day at", "\"at HH:MM\" must follow \"day\""},
      {"every funday at 06:00", "\"funday\" is neither a count, \"day\" nor a weekday"},
      {"every day at 06:00 CET", "unexpected words after the time"},
      {"every monday at 06:00 utc now", "unexpected words after the time"},
  };
  for (const auto& [spec, why] : cases) {
    try {
      static_cast<void>(Recurrence::parse(spec));
      ADD_FAILURE() << "accepted \"" << spec << "\"";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("\"" + spec + "\""), std::string::npos) << message;
      EXPECT_NE(message.find(why), std::string::npos) << message;
      EXPECT_NE(message.find("accepted: \"every N min\""), std::string::npos) << message;
      EXPECT_NE(message.find("\"every day at HH:MM\""), std::string::npos) << message;
      EXPECT_NE(message.find("UTC"), std::string::npos) << message;
    }
  }
}

}  // namespace
}  // namespace adit::server
