#include "adit/cli_client/args.hpp"

#include "adit/cli/options.hpp"

#include <charconv>
#include <cmath>
#include <ctime>
#include <set>
#include <string>
#include <system_error>

namespace adit::cli_client {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t at = s.find(sep, start);
    parts.push_back(
        s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) return parts;
    start = at + 1;
  }
}

[[noreturn]] void fail(std::string_view name, const std::string& why) {
  throw cli::UsageError(std::string(name) + ": " + why);
}

// A finite number, the whole of `text` (a leading '+' allowed); nullopt otherwise.
std::optional<double> number_of(std::string_view text) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc{} || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Digits only, exactly `n` of them, at `s[at..]`.
std::optional<int> digits(std::string_view s, std::size_t at, std::size_t n) {
  if (at + n > s.size()) return std::nullopt;
  int v = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return std::nullopt;
    v = v * 10 + (s[i] - '0');
  }
  return v;
}

// Days from 1970-01-01 to y-m-d (proleptic Gregorian; H. Hinnant's days_from_civil).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int y, int m) {
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && leap(y) ? 29 : kDays[m - 1];
}

// ISO 8601 as Unix seconds; nullopt when `s` is not one of the accepted forms.
std::optional<double> iso_8601(std::string_view s) {
  const auto year = digits(s, 0, 4);
  const auto month = digits(s, 5, 2);
  const auto day = digits(s, 8, 2);
  if (!year || !month || !day || s[4] != '-' || s[7] != '-') return std::nullopt;
  if (*month < 1 || *month > 12 || *day < 1 || *day > days_in_month(*year, *month)) {
    return std::nullopt;
  }
  int hour = 0;
  int minute = 0;
  double second = 0.0;
  std::size_t at = 10;
  if (at < s.size()) {
    if (s[at] != 'T' && s[at] != 't' && s[at] != ' ') return std::nullopt;
    const auto h = digits(s, at + 1, 2);
    const auto mi = digits(s, at + 4, 2);
    if (!h || !mi || s[at + 3] != ':' || *h > 23 || *mi > 59) return std::nullopt;
    hour = *h;
    minute = *mi;
    at += 6;
    if (at < s.size() && s[at] == ':') {
      std::size_t end = at + 1;
      while (end < s.size() && ((s[end] >= '0' && s[end] <= '9') || s[end] == '.')) ++end;
      const std::string_view sec = s.substr(at + 1, end - at - 1);
      if (sec.size() < 2 || sec[0] == '.' || sec[1] == '.') return std::nullopt;
      const auto v = number_of(sec);
      if (!v || *v >= 61.0) return std::nullopt;  // 60: a leap second
      second = *v;
      at = end;
    }
  }
  const std::int64_t days =
      days_from_civil(*year, static_cast<unsigned>(*month), static_cast<unsigned>(*day));
  const double wall = static_cast<double>(days) * 86400.0 + hour * 3600.0 + minute * 60.0 + second;
  if (at == s.size()) {  // no zone: local time
    std::tm tm{};
    tm.tm_year = *year - 1900;
    tm.tm_mon = *month - 1;
    tm.tm_mday = *day;
    tm.tm_hour = hour;
    tm.tm_min = minute;
    tm.tm_sec = 0;
    tm.tm_isdst = -1;
    const std::time_t t = std::mktime(&tm);
    if (t == static_cast<std::time_t>(-1)) return std::nullopt;
    return static_cast<double>(t) + second;
  }
  const std::string_view zone = s.substr(at);
  if (zone == "Z" || zone == "z") return wall;
  if (zone[0] != '+' && zone[0] != '-') return std::nullopt;
  const auto zh = digits(zone, 1, 2);
  std::optional<int> zm;
  if (zone.size() == 6 && zone[3] == ':') {
    zm = digits(zone, 4, 2);
  } else if (zone.size() == 5) {
    zm = digits(zone, 3, 2);
  } else if (zone.size() == 3) {
    zm = 0;
  }
  if (!zh || !zm || *zh > 23 || *zm > 59) return std::nullopt;
  const double offset = (*zh * 3600.0 + *zm * 60.0) * (zone[0] == '+' ? 1.0 : -1.0);
  return wall - offset;
}

}  // namespace

double parse_number(std::string_view text, std::string_view name, std::string_view expected,
                    bool (*ok)(double)) {
  const auto v = number_of(text);
  if (!v)
    fail(name, "'" + std::string(text) + "' is not a number; expected " + std::string(expected));
  if (ok != nullptr && !ok(*v)) {
    fail(name, "'" + std::string(text) + "' is out of range; expected " + std::string(expected));
  }
  return *v;
}

std::int64_t parse_integer(std::string_view text, std::string_view name, std::int64_t lo,
                           std::int64_t hi) {
  const std::string_view t = trim(text);
  std::int64_t v = 0;
  const char* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, v);
  if (t.empty() || ec != std::errc{} || ptr != end || v < lo || v > hi) {
    fail(name, "'" + std::string(text) + "' is not an integer in " + std::to_string(lo) + ".." +
                   std::to_string(hi));
  }
  return v;
}

std::int64_t parse_id(std::string_view text, std::string_view name) {
  const std::string_view t = trim(text);
  std::int64_t v = 0;
  const char* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, v);
  if (t.empty() || ec != std::errc{} || ptr != end || v < 1) {
    fail(name, "'" + std::string(text) + "' is not an id; expected an integer >= 1");
  }
  return v;
}

Point parse_point(std::string_view text, std::string_view name) {
  const auto parts = split(text, ',');
  if (parts.size() != 3) {
    fail(name, "'" + std::string(text) + "' has " + std::to_string(parts.size()) +
                   " coordinates; expected x,y,z (metres)");
  }
  Point p{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto v = number_of(parts[i]);
    if (!v) {
      fail(name, "'" + std::string(text) + "': '" + std::string(trim(parts[i])) +
                     "' is not a number; expected x,y,z (metres)");
    }
    p[i] = *v;
  }
  return p;
}

std::vector<Point> parse_polygon(std::string_view text, std::string_view name) {
  std::vector<Point> vertices;
  const auto parts = split(text, ';');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (trim(parts[i]).empty() && i + 1 == parts.size() && i > 0) break;  // a trailing ';'
    vertices.push_back(
        parse_point(parts[i], std::string(name) + " vertex " + std::to_string(i + 1)));
  }
  if (vertices.size() < 3) {
    fail(name, "'" + std::string(text) + "' has " + std::to_string(vertices.size()) +
                   " vertices; expected at least 3 as \"x,y,z;x,y,z;x,y,z\" (metres)");
  }
  return vertices;
}

std::array<Point, 2> parse_box(std::string_view text, std::string_view name) {
  const auto parts = split(text, ',');
  const std::string expected = "expected x0,y0,z0,x1,y1,z1 (metres, min corner then max corner)";
  if (parts.size() != 6) {
    fail(name, "'" + std::string(text) + "' has " + std::to_string(parts.size()) + " numbers; " +
                   expected);
  }
  std::array<Point, 2> box{};
  for (std::size_t i = 0; i < 6; ++i) {
    const auto v = number_of(parts[i]);
    if (!v) {
      fail(name, "'" + std::string(text) + "': '" + std::string(trim(parts[i])) +
                     "' is not a number; " + expected);
    }
    box[i / 3][i % 3] = *v;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    if (box[0][k] > box[1][k]) {
      fail(name, "'" + std::string(text) + "': the min corner's " + std::string(1, "xyz"[k]) +
                     " exceeds the max corner's; " + expected);
    }
  }
  return box;
}

std::vector<std::int64_t> parse_id_list(std::string_view text, std::string_view name) {
  std::vector<std::int64_t> ids;
  std::set<std::int64_t> seen;
  for (const std::string_view part : split(text, ',')) {
    const std::string_view t = trim(part);
    std::int64_t v = 0;
    const char* end = t.data() + t.size();
    const auto [ptr, ec] = std::from_chars(t.data(), end, v);
    if (t.empty() || ec != std::errc{} || ptr != end || v < 1) {
      fail(name, "'" + std::string(t) + "' is not an id; expected ids >= 1 as \"1,2,3\"");
    }
    if (!seen.insert(v).second) fail(name, "id " + std::to_string(v) + " appears twice");
    ids.push_back(v);
  }
  return ids;
}

double parse_date(std::string_view text, std::string_view name) {
  const std::string_view t = trim(text);
  const bool plain = !t.empty() && t.find_first_not_of("0123456789.") == std::string_view::npos;
  if (const auto v = plain ? number_of(t) : iso_8601(t)) return *v;
  fail(name,
       "'" + std::string(text) +
           "' is not a date; expected ISO 8601 (2026-12-17T06:00:00Z, 2026-12-17T07:00+01:00, "
           "2026-12-17 local time) or Unix seconds");
}

}  // namespace adit::cli_client
