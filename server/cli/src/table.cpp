#include "adit/cli_client/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <utility>

namespace adit::cli_client {

namespace {

// Code points of UTF-8 text (continuation bytes not counted).
std::size_t width(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

bool missing(const std::optional<double>& v) { return !v || std::isnan(*v); }

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

Table::Table(std::vector<std::string> columns) {
  for (auto& c : columns) {
    const bool right = !c.empty() && c.front() == '>';
    right_.push_back(right);
    columns_.push_back(right ? c.substr(1) : std::move(c));
  }
}

void Table::add(std::vector<std::string> cells) {
  cells.resize(columns_.size());
  rows_.push_back(std::move(cells));
}

void Table::print(std::ostream& out, const std::string& empty) const {
  if (rows_.empty()) {
    if (!empty.empty()) out << empty << '\n';
    return;
  }
  std::vector<std::size_t> widths;
  for (const auto& c : columns_) widths.push_back(width(c));
  for (const auto& row : rows_) {
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], width(row[i]));
  }
  const auto print_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const std::string pad(widths[i] - width(row[i]), ' ');
      if (i > 0) line += "  ";
      line += right_[i] ? pad + row[i] : row[i] + (i + 1 < row.size() ? pad : "");
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << '\n';
  };
  print_row(columns_);
  for (const auto& row : rows_) print_row(row);
}

std::string format_time(std::optional<double> unix_s) {
  if (missing(unix_s)) return "-";
  const auto t = static_cast<std::time_t>(std::floor(*unix_s));
  std::tm tm{};
  if (localtime_r(&t, &tm) == nullptr) return fixed(*unix_s, 0);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

std::string format_metres(std::optional<double> m, int decimals) {
  return missing(m) ? "-" : fixed(*m, decimals) + " m";
}

std::string format_percent(std::optional<double> fraction) {
  return missing(fraction) ? "-" : fixed(*fraction * 100.0, 0) + "%";
}

std::string format_duration(std::optional<double> seconds) {
  if (missing(seconds)) return "-";
  const double s = std::max(0.0, *seconds);
  if (s < 60.0) return fixed(s, s < 10.0 ? 1 : 0) + " s";
  const auto total = static_cast<long long>(std::llround(s));
  if (total < 3600) return std::to_string(total / 60) + " min " + std::to_string(total % 60) + " s";
  return std::to_string(total / 3600) + " h " + std::to_string(total % 3600 / 60) + " min";
}

std::string format_bytes(std::uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes) / 1024.0;
  std::size_t unit = 0;
  while (v >= 1024.0 && unit + 1 < std::size(kUnits)) {
    v /= 1024.0;
    ++unit;
  }
  return fixed(v, 1) + " " + kUnits[unit];
}

std::string format_number(std::optional<double> v, int decimals) {
  if (missing(v)) return "-";
  std::string s = fixed(*v, decimals);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

}  // namespace adit::cli_client
