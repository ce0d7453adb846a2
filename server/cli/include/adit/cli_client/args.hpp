#pragma once

// Parsing of the `adit` command's argument values (numbers, points, polygons, boxes, dates,
// id lists). Every failure throws cli::UsageError naming the option and saying what is
// accepted, e.g. "--radius: 'x' is not a number; expected metres > 0". Numbers are read with
// std::from_chars: no locale, no partial reads.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace adit::cli_client {

/// A point or polygon vertex, m.
using Point = std::array<double, 3>;

/// A finite decimal number; `expected` says what is accepted (e.g. "metres > 0"), `ok` (when
/// given) checks the range. Throws cli::UsageError "NAME: 'TEXT' is not a number; expected
/// EXPECTED" or "NAME: 'TEXT' is out of range; expected EXPECTED".
double parse_number(std::string_view text, std::string_view name, std::string_view expected,
                    bool (*ok)(double) = nullptr);

/// A whole number in lo..hi; throws cli::UsageError "NAME: 'TEXT' is not an integer in lo..hi".
std::int64_t parse_integer(std::string_view text, std::string_view name, std::int64_t lo,
                           std::int64_t hi);

/// An id of the API (an integer >= 1); throws cli::UsageError "NAME: 'TEXT' is not an id;
/// expected an integer >= 1".
std::int64_t parse_id(std::string_view text, std::string_view name);

/// "x,y,z" (metres, spaces allowed around the numbers).
Point parse_point(std::string_view text, std::string_view name);

/// "x,y,z;x,y,z;..." with at least 3 vertices (planarity is the server's check).
std::vector<Point> parse_polygon(std::string_view text, std::string_view name);

/// An axis-aligned box "x0,y0,z0,x1,y1,z1" (min corner, then max corner), m.
std::array<Point, 2> parse_box(std::string_view text, std::string_view name);

/// Ids "1,2,3" (each >= 1, no repeats).
std::vector<std::int64_t> parse_id_list(std::string_view text, std::string_view name);

/// A date as Unix seconds: Unix seconds themselves ("1765951200", "1765951200.5") or ISO 8601
/// "YYYY-MM-DD", "YYYY-MM-DDTHH:MM[:SS[.fff]]" (a space may replace the T) with "Z" or a
/// "+HH:MM" / "-HH:MM" / "+HHMM" offset; without a zone, local time (a bare date: its local
/// midnight).
double parse_date(std::string_view text, std::string_view name);

}  // namespace adit::cli_client
