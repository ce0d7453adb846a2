#pragma once

// JSON text written value by value into a string, without building a tree: the records the
// API lists in pages of up to 1,000 (history, runs, progress) are written with it, about ten
// times faster than an nlohmann::json tree and its dump (bench_api BM_*_Json).

#include <concepts>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adit::server {

/// Appends JSON to a string: begin/end objects and arrays, keys, values; commas are put
/// where they belong. Numbers as the shortest text that reads back the same double (a
/// double always has a '.' or an exponent, so it stays a float for typed clients);
/// non-finite doubles as null (JSON has no NaN). Strings are escaped (control characters,
/// quote, backslash); their bytes are passed through as UTF-8. The caller nests correctly
/// (a key before each member of an object, none in an array). Not thread-safe.
class JsonWriter {
 public:
  explicit JsonWriter(std::string& out) : out_(&out) { first_.reserve(16); }

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  /// The name of the next member of the current object.
  JsonWriter& key(std::string_view name);

  JsonWriter& value(std::string_view text);
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(const std::string& text) { return value(std::string_view(text)); }
  JsonWriter& value(double v);
  JsonWriter& value(bool v);
  template <std::integral T>
  requires(!std::same_as<T, bool>) JsonWriter& value(T v) {
    if constexpr (std::is_signed_v<T>)
      return integer(static_cast<std::int64_t>(v));
    else
      return unsigned_integer(static_cast<std::uint64_t>(v));
  }
  template <typename T>
  JsonWriter& value(const std::optional<T>& v) {
    return v ? value(*v) : null();
  }
  JsonWriter& null();
  /// A value that is JSON text already (e.g. an nlohmann::json's dump()).
  JsonWriter& raw(std::string_view json);

  /// key(name) then value(v).
  template <typename T>
  JsonWriter& member(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }

 private:
  void separate();  // a comma before the second and later items of an object or array
  JsonWriter& integer(std::int64_t v);
  JsonWriter& unsigned_integer(std::uint64_t v);

  std::string* out_;
  std::vector<std::uint8_t> first_;  // per open object / array: nothing written in it yet
  bool after_key_{false};
};

}  // namespace adit::server
