#include "adit/server/json_reader.hpp"

#include <cmath>
#include <limits>

namespace adit::server {

JsonReader::json JsonReader::parse(const std::string& text) const {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    fail("$", "malformed JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
}

void JsonReader::fail(const std::string& path, const std::string& why) const {
  throw JsonFieldError(origin_, path, why);
}

const JsonReader::json* JsonReader::find(const json& object, const std::string& path,
                                         const char* key) const {
  if (!object.is_object()) fail(path, "expected an object, got " + object.dump());
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

const JsonReader::json& JsonReader::field(const json& object, const std::string& path,
                                          const char* key) const {
  const json* v = find(object, path, key);
  if (v == nullptr) fail(path + "." + key, "missing");
  return *v;
}

double JsonReader::number(const json& v, const std::string& path) const {
  if (!v.is_number()) fail(path, "expected a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(path, "expected a finite number");
  return d;
}

double JsonReader::number(const json& object, const std::string& path, const char* key) const {
  return number(field(object, path, key), path + "." + key);
}

int JsonReader::integer(const json& v, const std::string& path) const {
  if (!v.is_number_integer()) fail(path, "expected an integer, got " + v.dump());
  const auto i = v.get<std::int64_t>();
  if (i < -1'000'000'000 || i > 1'000'000'000) fail(path, "expected |value| <= 1e9");
  return static_cast<int>(i);
}

std::int64_t JsonReader::id(const json& v, const std::string& path) const {
  if (!v.is_number_integer()) fail(path, "expected a positive integer id, got " + v.dump());
  if (v.is_number_unsigned() &&
      v.get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    fail(path, "expected an id below 2^63, got " + v.dump());
  }
  const auto i = v.get<std::int64_t>();
  if (i < 1) fail(path, "expected a positive integer id, got " + v.dump());
  return i;
}

bool JsonReader::boolean(const json& v, const std::string& path) const {
  if (!v.is_boolean()) fail(path, "expected true or false, got " + v.dump());
  return v.get<bool>();
}

std::string JsonReader::text(const json& v, const std::string& path) const {
  if (!v.is_string()) fail(path, "expected a string, got " + v.dump());
  return v.get<std::string>();
}

const JsonReader::json& JsonReader::array(const json& object, const std::string& path,
                                          const char* key) const {
  const json& v = field(object, path, key);
  if (!v.is_array()) fail(path + "." + key, "expected an array, got " + v.dump());
  return v;
}

core::Vec3 JsonReader::vec3(const json& v, const std::string& path) const {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    fail(path, "expected [x, y, z] (three numbers), got " + v.dump());
  }
  const core::Vec3 p(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!p.allFinite()) fail(path, "expected finite coordinates");
  return p;
}

void JsonReader::only(const json& object, const std::string& path,
                      std::initializer_list<const char*> keys) const {
  if (!object.is_object()) fail(path, "expected an object, got " + object.dump());
  for (const auto& [key, value] : object.items()) {
    bool known = false;
    for (const char* k : keys) known = known || key == k;
    if (known) continue;
    std::string accepted;
    for (const char* k : keys) accepted += std::string(accepted.empty() ? "" : ", ") + k;
    fail(path + "." + key, "unknown member; accepted: " + accepted);
  }
}

}  // namespace adit::server
