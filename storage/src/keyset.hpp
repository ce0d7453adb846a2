#pragma once

#include "adit/storage/records.hpp"
#include "sqlite.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

// Keyset paging: every list query is ordered by a unique sort key; a page after a cursor
// continues with `WHERE (key) > (cursor key)` (or < for newest-first orders) on the index of
// that order, never an OFFSET scan. The cursor is the sort key of the last item of the page
// before, written as opaque URL-safe text: "<query>.<field>.<field>...", each field a type
// letter and its value - i<decimal> (integer), r<16 hex digits> (the bits of a double: exact),
// s<hex bytes> (text).

namespace adit::storage::internal {

/// The sort key of a list query.
struct Keyset {
  const char* query;    ///< the query's name, in its cursors and errors (e.g. "task_runs")
  const char* columns;  ///< the key as SQL expressions in order (e.g. "a.created_s, a.id")
  const char* types;    ///< one letter per key column: 'i' integer, 'r' real, 's' text
  bool descending{false};
};

/// One decoded value of a cursor.
using KeyValue = std::variant<std::int64_t, double, std::string>;

/// A decoded cursor: the key values of the last item of the page before; empty: from the
/// start.
struct Cursor {
  std::vector<KeyValue> values;
  [[nodiscard]] bool empty() const { return values.empty(); }
};

/// Checks the page (limit 1..Page::kMaxLimit, offset 0 with a cursor) and decodes its
/// cursor; throws std::invalid_argument naming page.after, page.offset or page.limit.
[[nodiscard]] Cursor check_page(const Page& page, const Keyset& key);

/// The cursor text of `values` (one per key column, of its type).
[[nodiscard]] std::string encode_cursor(const Keyset& key, const std::vector<KeyValue>& values);

/// The two statements of a list query: the first page, and a page after a cursor.
struct PagedSql {
  std::string first;
  std::string after;
  /// The statement for `cursor`.
  [[nodiscard]] const char* get(const Cursor& cursor) const {
    return cursor.empty() ? first.c_str() : after.c_str();
  }
};

/// "SELECT <columns>, <key columns> FROM <from> [WHERE <where>] [GROUP BY <group_by>]
/// ORDER BY <key> LIMIT ?<limit_param> OFFSET ?<limit_param + 1>"; the page after a cursor
/// adds "(key) > (?<limit_param + 2>, ...)" (< when descending) to WHERE, or to HAVING with
/// a GROUP BY.
[[nodiscard]] PagedSql paged_sql(const Keyset& key, std::string_view columns, std::string_view from,
                                 std::string_view where, int limit_param,
                                 std::string_view group_by = {});

/// Binds LIMIT (page.limit + 1, to learn whether more follow), OFFSET and the cursor's
/// values at `limit_param`, +1, +2 ...
void bind_page(Query& q, int limit_param, const Page& page, const Cursor& cursor);

/// The cursor after the current row of `q`, whose last columns are the key's.
[[nodiscard]] std::string cursor_of_row(const Query& q, const Keyset& key);

/// Steps `q` to the end of the page, converting each row with `row(q)`; sets `more` and
/// `next` from the key columns that end each row.
template <typename T, typename Row>
PageOf<T> collect(Query& q, const Page& page, const Keyset& key, Row&& row) {
  PageOf<T> out;
  std::string next;
  while (q.step()) {
    if (out.items.size() == page.limit) {
      out.more = true;
      out.next = std::move(next);
      break;
    }
    out.items.push_back(row(q));
    if (out.items.size() == page.limit) next = cursor_of_row(q, key);
  }
  return out;
}

}  // namespace adit::storage::internal
