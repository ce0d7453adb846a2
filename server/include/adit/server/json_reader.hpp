#pragma once

// Typed reading of JSON documents (site.json, REST request bodies) where every failure names
// where the document came from and the JSON path of the bad value.

#include "adit/core/geometry.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace adit::server {

/// A value of a JSON document that is missing or not what is accepted. what() is
/// "<origin>: <path>: <why>"; path() is the JSON path ("$.tasks[2].roi").
class JsonFieldError : public std::invalid_argument {
 public:
  JsonFieldError(const std::string& origin, std::string path, const std::string& why)
      : std::invalid_argument(origin.empty() ? path + ": " + why
                                             : origin + ": " + path + ": " + why),
        path_(std::move(path)) {}
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Typed access to one JSON document; every failure throws JsonFieldError naming `origin`
/// (a file name, or empty for a request body) and the path. Stateless: thread-safe.
class JsonReader {
 public:
  using json = nlohmann::json;

  explicit JsonReader(std::string origin) : origin_(std::move(origin)) {}

  /// Parses `text`; a malformed document fails at "$" with the parser's byte position.
  [[nodiscard]] json parse(const std::string& text) const;

  [[noreturn]] void fail(const std::string& path, const std::string& why) const;
  /// The member `key` of `object`, nullptr when absent or null (fails when not an object).
  const json* find(const json& object, const std::string& path, const char* key) const;
  /// As find, failing "missing" when absent.
  const json& field(const json& object, const std::string& path, const char* key) const;
  /// A finite number.
  [[nodiscard]] double number(const json& v, const std::string& path) const;
  [[nodiscard]] double number(const json& object, const std::string& path, const char* key) const;
  /// An integer with |value| <= 1e9.
  [[nodiscard]] int integer(const json& v, const std::string& path) const;
  /// A positive id (1 .. 2^63 - 1).
  [[nodiscard]] std::int64_t id(const json& v, const std::string& path) const;
  [[nodiscard]] bool boolean(const json& v, const std::string& path) const;
  [[nodiscard]] std::string text(const json& v, const std::string& path) const;
  const json& array(const json& object, const std::string& path, const char* key) const;
  /// A position [x, y, z] of finite numbers.
  [[nodiscard]] core::Vec3 vec3(const json& v, const std::string& path) const;
  /// Fails unless every member of `object` is one of `keys` (names the first unknown one).
  void only(const json& object, const std::string& path,
            std::initializer_list<const char*> keys) const;

  /// Runs `make`, re-throwing any std::invalid_argument it throws (not a JsonFieldError) as a
  /// JsonFieldError at `path`.
  template <typename F>
  auto checked(const std::string& path, F&& make) const {
    try {
      return make();
    } catch (const JsonFieldError&) {
      throw;
    } catch (const std::invalid_argument& e) {
      fail(path, e.what());
    }
  }

 private:
  std::string origin_;
};

}  // namespace adit::server
