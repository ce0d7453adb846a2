#pragma once

// Plain-text tables and value formats of the `adit` command's readable output: units on
// every number (m, %, s), local time for the `_s` timestamps of the API.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace adit::cli_client {

/// Columns of left-aligned text, or right-aligned numbers (a column named with a leading
/// '>' is right-aligned: the '>' is not printed), two spaces apart, a header line first.
/// Cells beyond the header's columns are dropped, missing ones are blank.
class Table {
 public:
  explicit Table(std::vector<std::string> columns);
  /// Appends a row.
  void add(std::vector<std::string> cells);
  [[nodiscard]] std::size_t rows() const { return rows_.size(); }
  /// Prints the header and the rows (widths from the widest cell, in UTF-8 code points);
  /// `empty` instead when there is no row (nothing if `empty` is empty).
  void print(std::ostream& out, const std::string& empty = "") const;

 private:
  std::vector<std::string> columns_;
  std::vector<bool> right_;
  std::vector<std::vector<std::string>> rows_;
};

/// Unix seconds as local time "YYYY-MM-DD HH:MM:SS"; "-" for nullopt.
std::string format_time(std::optional<double> unix_s);
/// Metres with `decimals` decimals and the unit: "12.3 m"; "-" for nullopt or NaN.
std::string format_metres(std::optional<double> m, int decimals = 1);
/// A fraction in [0, 1] as a percentage: "85%"; "-" for nullopt or NaN.
std::string format_percent(std::optional<double> fraction);
/// A duration: "45 s", "12 min 5 s", "2 h 3 min"; "-" for nullopt or NaN.
std::string format_duration(std::optional<double> seconds);
/// A size: "512 B", "12.3 KiB", "4.5 MiB", "1.2 GiB".
std::string format_bytes(std::uint64_t bytes);
/// A number with up to `decimals` decimals, trailing zeros dropped: "0.25", "2"; "-" for
/// nullopt or NaN.
std::string format_number(std::optional<double> v, int decimals = 3);

}  // namespace adit::cli_client
