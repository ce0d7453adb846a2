#include "keyset.hpp"

#include <bit>
#include <charconv>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace adit::storage::internal {
namespace {

constexpr char kHex[] = "0123456789abcdef";

[[noreturn]] void not_a_cursor(const Page& page, const Keyset& key) {
  constexpr std::size_t kShown = 200;
  const std::string shown =
      page.after.size() > kShown ? page.after.substr(0, kShown) + "..." : page.after;
  throw std::invalid_argument("page.after: '" + shown + "' is not a cursor of " + key.query +
                              "; pass the `next` of the page before");
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Decodes one field of type `type`; false when it is not one.
bool decode_field(std::string_view field, char type, KeyValue& out) {
  if (field.empty() || field[0] != type) return false;
  const std::string_view v = field.substr(1);
  switch (type) {
    case 'i': {
      std::int64_t i = 0;
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), i);
      if (v.empty() || ec != std::errc() || end != v.data() + v.size()) return false;
      out = i;
      return true;
    }
    case 'r': {
      if (v.size() != 16) return false;
      std::uint64_t bits = 0;
      for (const char c : v) {
        const int d = hex_digit(c);
        if (d < 0) return false;
        bits = (bits << 4) | static_cast<std::uint64_t>(d);
      }
      out = std::bit_cast<double>(bits);
      return true;
    }
    case 's': {
      if (v.size() % 2 != 0) return false;
      std::string s;
      s.reserve(v.size() / 2);
      for (std::size_t k = 0; k < v.size(); k += 2) {
        const int hi = hex_digit(v[k]);
        const int lo = hex_digit(v[k + 1]);
        if (hi < 0 || lo < 0) return false;
        s.push_back(static_cast<char>((hi << 4) | lo));
      }
      out = std::move(s);
      return true;
    }
    default: return false;
  }
}

void encode_field(std::string& out, const KeyValue& value) {
  if (const auto* i = std::get_if<std::int64_t>(&value)) {
    out += 'i';
    out += std::to_string(*i);
  } else if (const auto* d = std::get_if<double>(&value)) {
    out += 'r';
    const auto bits = std::bit_cast<std::uint64_t>(*d);
    for (int shift = 60; shift >= 0; shift -= 4) out += kHex[(bits >> shift) & 0xf];
  } else {
    out += 's';
    for (const char c : std::get<std::string>(value)) {
      const auto b = static_cast<unsigned char>(c);
      out += kHex[b >> 4];
      out += kHex[b & 0xf];
    }
  }
}

}  // namespace

Cursor check_page(const Page& page, const Keyset& key) {
  if (page.limit == 0 || page.limit > Page::kMaxLimit) {
    throw std::invalid_argument("page.limit must be in 1.." + std::to_string(Page::kMaxLimit) +
                                " (got " + std::to_string(page.limit) + ")");
  }
  if (page.offset > static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())) {
    throw std::invalid_argument("page.offset too large");
  }
  Cursor cursor;
  if (page.after.empty()) return cursor;
  if (page.offset != 0) {
    throw std::invalid_argument("page.offset must be 0 with a cursor (page.after), got " +
                                std::to_string(page.offset));
  }
  const std::string_view text = page.after;
  const std::size_t name_end = text.find('.');
  if (name_end == std::string_view::npos || text.substr(0, name_end) != key.query) {
    not_a_cursor(page, key);
  }
  std::size_t start = name_end + 1;
  for (const char* type = key.types; *type != '\0'; ++type) {
    if (start > text.size()) not_a_cursor(page, key);
    const std::size_t end = std::min(text.find('.', start), text.size());
    KeyValue value;
    if (!decode_field(text.substr(start, end - start), *type, value)) not_a_cursor(page, key);
    cursor.values.push_back(std::move(value));
    start = end + 1;
  }
  if (start <= text.size()) not_a_cursor(page, key);  // more fields than the key has
  return cursor;
}

std::string encode_cursor(const Keyset& key, const std::vector<KeyValue>& values) {
  std::string out = key.query;
  for (const auto& v : values) {
    out += '.';
    encode_field(out, v);
  }
  return out;
}

PagedSql paged_sql(const Keyset& key, std::string_view columns, std::string_view from,
                   std::string_view where, int limit_param, std::string_view group_by) {
  // ORDER BY each key column (DESC when descending); the cursor's parameters in order.
  std::string order;
  std::string params;
  std::string_view rest = key.columns;
  for (std::size_t k = 0; key.types[k] != '\0'; ++k) {
    const std::size_t comma = std::min(rest.find(','), rest.size());
    if (k > 0) {
      order.append(", ");
      params.append(", ");
    }
    order.append(rest.substr(0, comma));
    if (key.descending) order.append(" DESC");
    params.append("?").append(std::to_string(limit_param + 2 + static_cast<int>(k)));
    rest.remove_prefix(std::min(comma + 1, rest.size()));
    while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
  }
  std::string condition;
  condition.append("(").append(key.columns).append(key.descending ? ") < (" : ") > (");
  condition.append(params).append(")");

  std::string head;
  head.append("SELECT ").append(columns).append(", ").append(key.columns).append(" FROM ");
  head.append(from);
  std::string tail;
  tail.append(" ORDER BY ").append(order).append(" LIMIT ?");
  tail.append(std::to_string(limit_param)).append(" OFFSET ?");
  tail.append(std::to_string(limit_param + 1));
  std::string filter;
  if (!where.empty()) filter.append(" WHERE (").append(where).append(")");

  PagedSql sql;
  if (group_by.empty()) {
    sql.first = head + filter + tail;
    sql.after = head + filter + (where.empty() ? " WHERE " : " AND ") + condition + tail;
  } else {
    const std::string group = std::string(" GROUP BY ").append(group_by);
    sql.first = head + filter + group + tail;
    sql.after = head + filter + group + " HAVING " + condition + tail;
  }
  return sql;
}

void bind_page(Query& q, int limit_param, const Page& page, const Cursor& cursor) {
  q.bind(limit_param, static_cast<std::int64_t>(page.limit + 1));
  q.bind(limit_param + 1, static_cast<std::int64_t>(page.offset));
  int index = limit_param + 2;
  for (const auto& v : cursor.values) {
    std::visit([&](const auto& x) { q.bind(index, x); }, v);
    ++index;
  }
}

std::string cursor_of_row(const Query& q, const Keyset& key) {
  const int n = static_cast<int>(std::strlen(key.types));
  const int first = q.columns() - n;
  std::vector<KeyValue> values;
  for (int k = 0; k < n; ++k) {
    switch (key.types[k]) {
      case 'i': values.emplace_back(q.int64(first + k)); break;
      case 'r': values.emplace_back(q.real(first + k)); break;
      default: values.emplace_back(q.text(first + k)); break;
    }
  }
  return encode_cursor(key, values);
}

}  // namespace adit::storage::internal
