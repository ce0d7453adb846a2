#include "commands.hpp"

#include "adit/cli_client/table.hpp"

#include <cmath>
#include <cstdio>

namespace adit::cli_client::internal {

using nlohmann::json;

void on_parsed(CLI::App* sub, Action& chosen, Action action) {
  sub->callback([&chosen, action = std::move(action)] { chosen = action; });
}

const json* find(const json& j, std::string_view path) {
  const json* at = &j;
  while (!path.empty()) {
    const std::size_t dot = path.find('.');
    const std::string key(path.substr(0, dot));
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
    if (!at->is_object()) return nullptr;
    const auto it = at->find(key);
    if (it == at->end()) return nullptr;
    at = &*it;
  }
  return at->is_null() ? nullptr : at;
}

std::string text(const json& j, std::string_view path, std::string fallback) {
  const json* v = find(j, path);
  if (v == nullptr) return fallback;
  if (v->is_string()) return v->get<std::string>();
  if (v->is_number_integer()) return std::to_string(v->get<std::int64_t>());
  if (v->is_number()) return format_number(v->get<double>());
  if (v->is_boolean()) return v->get<bool>() ? "yes" : "no";
  return v->dump();
}

std::optional<double> number(const json& j, std::string_view path) {
  const json* v = find(j, path);
  if (v == nullptr || !v->is_number()) return std::nullopt;
  return v->get<double>();
}

const json* find_any(const json& j, std::initializer_list<std::string_view> paths) {
  for (const auto p : paths) {
    if (const json* v = find(j, p)) return v;
  }
  return nullptr;
}

std::string text_any(const json& j, std::initializer_list<std::string_view> paths,
                     std::string fallback) {
  for (const auto p : paths) {
    if (find(j, p) != nullptr) return text(j, p);
  }
  return fallback;
}

std::optional<double> number_any(const json& j, std::initializer_list<std::string_view> paths) {
  for (const auto p : paths) {
    if (const auto v = number(j, p)) return v;
  }
  return std::nullopt;
}

const json& items_of(const json& list) {
  const json* items = find(list, "items");
  if (items == nullptr || !items->is_array()) {
    throw BadAnswerError("the server's answer is not a list {items, next}");
  }
  return *items;
}

bool print_json(Context& c, const json& j) {
  if (!c.json) return false;
  c.out << j.dump(2) << '\n';
  return true;
}

std::string position_text(const json* p) {
  if (p == nullptr || !p->is_array() || p->size() != 3) return "-";
  std::string s;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(*p)[i].is_number()) return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", (*p)[i].get<double>());
    s += (i ? ", " : "") + std::string(buf);
  }
  return s;
}

std::string pose_text(const json* pose) {
  if (pose == nullptr) return "-";
  if (pose->is_array()) return position_text(pose);
  if (!pose->is_object()) return "-";
  const json xyz = json::array({pose->value("x", json(nullptr)), pose->value("y", json(nullptr)),
                                pose->value("z", json(nullptr))});
  return position_text(&xyz);
}

}  // namespace adit::cli_client::internal
