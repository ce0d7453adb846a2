#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace adit::server {

/// When a recurring mission (a storage::ScheduleRecord's spec) is due: every fixed interval,
/// or at a time of day every day or on one weekday. Times of day are UTC and times are Unix
/// seconds, so there is no daylight saving time: "every day at 06:00" is 06:00 UTC all year.
/// Pure functions of their arguments (no clock inside); an immutable value, thread-safe.
class Recurrence {
 public:
  enum class Kind {
    kInterval,  ///< "every N min" / "every N h"
    kDaily,     ///< "every day at HH:MM"
    kWeekly,    ///< "every <weekday> at HH:MM"
  };

  /// Parses a spec, case-insensitive, words separated by blanks:
  ///   "every N min" ("minute", "minutes") or "every N h" ("hour", "hours"): N a positive
  ///     integer, the interval 1 min to 366 days;
  ///   "every day at HH:MM" and "every <weekday> at HH:MM" ("monday" .. "sunday"): HH 0..23
  ///     (one or two digits), MM two digits 00..59, UTC (an optional trailing "UTC" is
  ///     accepted).
  /// Throws std::invalid_argument quoting the spec, saying what is wrong and listing the
  /// accepted forms.
  [[nodiscard]] static Recurrence parse(std::string_view spec);

  /// The first due time strictly after `t_s` (Unix s): t_s + the interval for the interval
  /// forms, the next HH:MM (UTC) after t_s on any day or on the weekday otherwise. Throws
  /// std::invalid_argument on a non-finite time.
  [[nodiscard]] double next_due_after(double t_s) const;
  /// When a schedule created at `created_s` (Unix s) first runs: at creation for the
  /// interval forms, the next HH:MM after creation otherwise. Throws like next_due_after.
  [[nodiscard]] double first_due(double created_s) const;
  /// The due time after a run that was due at `due_s`, seen at `now_s` (both Unix s): the
  /// first due time strictly after `now_s`, keeping the interval forms' phase (due_s + k
  /// intervals): runs missed while the server was down are skipped, not made up in a burst.
  /// Throws like next_due_after.
  [[nodiscard]] double next_due(double due_s, double now_s) const;

  /// The canonical spec: "every N min", "every N h", "every day at HH:MM",
  /// "every monday at HH:MM"; parse(to_string()) gives an equal value.
  [[nodiscard]] std::string to_string() const;

  [[nodiscard]] Kind kind() const { return kind_; }
  /// The interval, s (interval forms; 0 otherwise).
  [[nodiscard]] double interval_s() const;
  /// Minutes after 00:00 UTC (daily/weekly forms; 0 otherwise).
  [[nodiscard]] int minute_of_day() const { return minute_of_day_; }
  /// 0 = Monday .. 6 = Sunday (weekly form; nullopt otherwise).
  [[nodiscard]] std::optional<int> weekday() const;

  bool operator==(const Recurrence&) const = default;

 private:
  Recurrence() = default;
  Kind kind_{Kind::kInterval};
  long count_{0};      ///< N of the interval forms
  bool hours_{false};  ///< interval unit: hours, else minutes
  int minute_of_day_{0};
  int weekday_{0};
};

}  // namespace adit::server
