#include "adit/server/schedule.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace adit::server {
namespace {

constexpr double kMinute = 60.0;
constexpr double kDay = 86400.0;
constexpr double kMaxInterval = 366.0 * kDay;

constexpr std::array<std::string_view, 7> kWeekdays{"monday", "tuesday",  "wednesday", "thursday",
                                                    "friday", "saturday", "sunday"};

[[noreturn]] void bad_spec(std::string_view spec, const std::string& why) {
  throw std::invalid_argument(
      "schedule spec \"" + std::string(spec) + "\": " + why +
      "; accepted: \"every N min\" or \"every N h\" (also minute(s), hour(s); N a positive "
      "integer, 1 min to 366 days), \"every day at HH:MM\", \"every <weekday> at HH:MM\" "
      "(monday..sunday; times UTC)");
}

// Lower-case words separated by blanks.
std::vector<std::string> words(std::string_view spec) {
  std::vector<std::string> out;
  std::string word;
  for (const char ch : spec) {
    if (std::isspace(static_cast<unsigned char>(ch)) != 0) {
      if (!word.empty()) out.push_back(std::move(word));
      word.clear();
    } else {
      word.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
    }
  }
  if (!word.empty()) out.push_back(std::move(word));
  return out;
}

// Digits only, into `value`; false on anything else or overflow.
bool digits(std::string_view text, long& value) {
  if (text.empty() || text.size() > 9) return false;
  for (const char ch : text) {
    if (ch < '0' || ch > '9') return false;
  }
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

// "HH:MM" (HH one or two digits 0..23, MM two digits 00..59) as minutes after midnight.
int time_of_day(std::string_view spec, std::string_view text) {
  const auto colon = text.find(':');
  long h = 0;
  long m = 0;
  if (colon == std::string_view::npos || colon == 0 || colon > 2 || text.size() - colon != 3 ||
      !digits(text.substr(0, colon), h) || !digits(text.substr(colon + 1), m)) {
    bad_spec(spec, "\"" + std::string(text) + "\" is not a time HH:MM");
  }
  if (h > 23 || m > 59) {
    bad_spec(spec, "\"" + std::string(text) + "\" is not a time of day (00:00 to 23:59)");
  }
  return static_cast<int>(h * 60 + m);
}

void require_finite(double t_s, std::string_view what) {
  if (!std::isfinite(t_s)) {
    throw std::invalid_argument("Recurrence: " + std::string(what) +
                                " must be a finite Unix time (s)");
  }
}

std::string two_digits(int v) {
  std::string s = std::to_string(v);
  if (s.size() < 2) s.insert(s.begin(), '0');
  return s;
}

}  // namespace

Recurrence Recurrence::parse(std::string_view spec) {
  const auto w = words(spec);
  if (w.empty()) bad_spec(spec, "it is empty");
  if (w[0] != "every") bad_spec(spec, "it must start with \"every\"");
  if (w.size() < 2) bad_spec(spec, "it is incomplete");
  Recurrence r;
  long n = 0;
  const char lead = w[1][0];
  if (std::isdigit(static_cast<unsigned char>(lead)) != 0 || lead == '-' || lead == '+') {
    if (!digits(w[1], n) || n < 1) {
      bad_spec(spec, "\"" + w[1] + "\" is not a positive integer count");
    }
    if (w.size() < 3) bad_spec(spec, "a unit (min, minutes, h, hours) must follow the count");
    if (w.size() > 3) bad_spec(spec, "unexpected words after the unit");
    const auto& unit = w[2];
    if (unit == "h" || unit == "hour" || unit == "hours") {
      r.hours_ = true;
    } else if (unit == "min" || unit == "minute" || unit == "minutes") {
      r.hours_ = false;
    } else {
      bad_spec(spec, "\"" + unit + "\" is not a unit (min, minutes, h, hours)");
    }
    r.kind_ = Kind::kInterval;
    r.count_ = n;
    if (r.interval_s() > kMaxInterval) bad_spec(spec, "the interval exceeds 366 days");
    return r;
  }
  if (w[1] == "day") {
    r.kind_ = Kind::kDaily;
  } else {
    r.kind_ = Kind::kWeekly;
    bool found = false;
    for (std::size_t i = 0; i < kWeekdays.size(); ++i) {
      if (w[1] == kWeekdays[i]) {
        r.weekday_ = static_cast<int>(i);
        found = true;
      }
    }
    if (!found) bad_spec(spec, "\"" + w[1] + "\" is neither a count, \"day\" nor a weekday");
  }
  if (w.size() < 4 || w[2] != "at") bad_spec(spec, "\"at HH:MM\" must follow \"" + w[1] + "\"");
  r.minute_of_day_ = time_of_day(spec, w[3]);
  if (w.size() > 5 || (w.size() == 5 && w[4] != "utc")) {
    bad_spec(spec, "unexpected words after the time (times are UTC)");
  }
  return r;
}

double Recurrence::interval_s() const {
  if (kind_ != Kind::kInterval) return 0.0;
  return static_cast<double>(count_) * (hours_ ? 60.0 * kMinute : kMinute);
}

std::optional<int> Recurrence::weekday() const {
  if (kind_ != Kind::kWeekly) return std::nullopt;
  return weekday_;
}

double Recurrence::next_due_after(double t_s) const {
  require_finite(t_s, "the time");
  if (kind_ == Kind::kInterval) return t_s + interval_s();
  const double day = std::floor(t_s / kDay);  // days since 1970-01-01 (a Thursday)
  double candidate = day * kDay + minute_of_day_ * kMinute;
  if (kind_ == Kind::kWeekly) {
    // Monday = 0: 1970-01-01 was weekday 3.
    const double today = std::fmod(std::fmod(day + 3.0, 7.0) + 7.0, 7.0);
    candidate += (weekday_ - today) * kDay;
    if (candidate <= t_s) candidate += 7.0 * kDay;
  } else if (candidate <= t_s) {
    candidate += kDay;
  }
  return candidate;
}

double Recurrence::first_due(double created_s) const {
  require_finite(created_s, "the creation time");
  return kind_ == Kind::kInterval ? created_s : next_due_after(created_s);
}

double Recurrence::next_due(double due_s, double now_s) const {
  require_finite(due_s, "the due time");
  require_finite(now_s, "the time now");
  if (kind_ != Kind::kInterval) return next_due_after(std::max(due_s, now_s));
  const double step = interval_s();
  if (now_s < due_s) return due_s + step;
  // The smallest due_s + k * step (k >= 1) strictly after now_s.
  double k = std::floor((now_s - due_s) / step) + 1.0;
  double next = due_s + k * step;
  while (next <= now_s) next = due_s + (++k) * step;  // rounding at the boundary
  return next;
}

std::string Recurrence::to_string() const {
  const std::string at =
      " at " + two_digits(minute_of_day_ / 60) + ":" + two_digits(minute_of_day_ % 60);
  switch (kind_) {
    case Kind::kInterval: return "every " + std::to_string(count_) + (hours_ ? " h" : " min");
    case Kind::kDaily: return "every day" + at;
    case Kind::kWeekly:
      return "every " + std::string(kWeekdays[static_cast<std::size_t>(weekday_)]) + at;
  }
  return {};
}

}  // namespace adit::server
