#include "adit/server/server_config.hpp"

#include "adit/server/event_hub.hpp"
#include "adit/server/schedule.hpp"
#include "adit/server/webhooks.hpp"

#include <arpa/inet.h>

#include <toml++/toml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace adit::server {

namespace {

// Every section and key, in the order --help lists them: the one table behind the parser's
// "accepted" lists and config_keys_help().
struct KeyDoc {
  const char* key;
  const char* accepted;
  const char* meaning;
};
struct SectionDoc {
  const char* name;
  bool array_of_tables;
  std::vector<KeyDoc> keys;
};

const std::vector<SectionDoc>& section_docs() {
  static const std::vector<SectionDoc> docs{
      {"database", false, {{"path", "a file path", "SQLite database, created when absent"}}},
      {"dds",
       false,
       {{"profile", "local, site, discovery-server",
         "network profile; local: loopback only, nothing leaves the host"},
        {"domain", "an integer in 0..232", "DDS domain id (the agents' --domain)"},
        {"interface", "an IPv4 address", "site profile: address of the network interface to use"},
        {"discovery_servers", "a list of \"IPv4:port\"",
         "discovery-server profile: the servers (fastdds discovery)"},
        {"shm", "true, false", "add Fast DDS's shared-memory transport"},
        {"profile_file", "a file path",
         "Fast DDS XML profile (deploy/dds/*.xml) used instead of the keys above but domain"},
        {"profile_name", "a profile name", "participant profile in profile_file; unset: its first"},
        {"announce_ms", "an integer > 0", "discovery announcement period, ms"},
        {"lease_ms", "an integer > announce_ms", "participant lease duration, ms"},
        {"heartbeat_ms", "an integer > 0", "reliable writers' heartbeat period, ms"}}},
      {"fleet",
       false,
       {{"lease_s", "a number > refresh_s", "silence after which a robot loses its task, s"},
        {"refresh_s", "a number > 0", "period of re-publishing the open assignments, s"}}},
      {"allocation",
       false,
       {{"objective", "makespan, total",
         "what the allocation minimises: the largest route or the sum of routes"},
        {"route_end", "open, closed", "routes end at their last task, or back home"},
        {"priority_weight", "a number >= 0",
         "cost (s) per priority unit per second of arrival: pulls urgent tasks earlier"},
        {"search_iterations", "an integer >= 0",
         "ruin-and-recreate iterations of the allocation search (work, not time)"},
        {"seed", "an integer >= 0", "seed of the allocation search"}}},
      {"log",
       false,
       {{"level", "trace, debug, info, warn, error", "lowest level logged"},
        {"file", "a file path", "also log to this file (appended); unset: stderr only"}}},
      {"schedules",
       true,
       {{"name", "a non-empty string, unique", "the schedule's name (required)"},
        {"every",
         "\"every N min\", \"every N h\", \"every day at HH:MM\", \"every <weekday> at "
         "HH:MM\" (UTC)",
         "when the mission recurs (required)"},
        {"map", "a map id", "the map whose tasks are inspected (required)"},
        {"tasks", "a list of distinct task ids > 0",
         "the tasks inspected; unset: every active task of the map"}}},
      {"api",
       false,
       {{"bind", "an IPv4 or IPv6 address, or localhost",
         "address the HTTP API listens on; beyond loopback it needs a token"},
        {"port", "an integer in 0..65535", "TCP port of the HTTP API; 0: any free port"},
        {"token", "a non-empty string",
         "bearer token every request needs (Authorization: Bearer ...); unset: none"},
        {"token_env", "an environment variable's name",
         "read the token from this variable at start (instead of token)"},
        {"max_body_bytes", "an integer >= 1", "largest JSON request body, bytes"},
        {"max_upload_bytes", "an integer >= 1", "largest map upload, bytes"},
        {"threads", "an integer in 1..256", "threads answering requests"}}},
      {"webhooks",
       true,
       {{"url", "http://host[:port]/path (plain HTTP)", "where the events are POSTed (required)"},
        {"secret", "a non-empty string",
         "HMAC-SHA256 key of the X-Adit-Signature header (it or secret_env required)"},
        {"secret_env", "an environment variable's name",
         "read the secret from this variable at start (instead of secret)"},
        {"events",
         "a list of event types (robot.state, progress, decision, task.finished, "
         "robot.lost, mission.ended, map.changed)",
         "the events POSTed; unset: task.finished, map.changed, robot.lost, mission.ended"},
        {"max_attempts", "an integer in 1..100", "tries per event before it is given up"},
        {"backoff_s", "a number in 0..3600",
         "wait after the first failed try, s; doubled after each"},
        {"timeout_s", "a number in (0, 600]", "connect and read timeout of each try, s"}}},
  };
  return docs;
}

std::string header_of(const SectionDoc& s) {
  return s.array_of_tables ? "[[" + std::string(s.name) + "]]" : "[" + std::string(s.name) + "]";
}

const SectionDoc& doc_of(std::string_view section) {
  for (const auto& s : section_docs()) {
    if (s.name == section) return s;
  }
  throw std::logic_error("server_config: no section '" + std::string(section) + "'");
}

std::string accepted_keys(const SectionDoc& s) {
  std::string out;
  for (const auto& k : s.keys) out += (out.empty() ? "" : ", ") + std::string(k.key);
  return out;
}

std::string accepted_sections() {
  std::string out;
  for (const auto& s : section_docs()) out += (out.empty() ? "" : ", ") + header_of(s);
  return out;
}

/// A bad value of one key: validate() throws it as it is (an invalid_argument naming the key),
/// the parser adds the file and the line of that key.
class KeyError : public std::invalid_argument {
 public:
  KeyError(std::string key, const std::string& message)
      : std::invalid_argument(message), key_(std::move(key)) {}
  [[nodiscard]] const std::string& key() const { return key_; }

 private:
  std::string key_;
};

std::string number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

[[noreturn]] void bad(const std::string& key, const std::string& value, const std::string& what) {
  throw KeyError(key, key + " = " + value + ": " + what);
}

// The value rules, one place each: the parser calls them for each key it reads (so the
// message gets its line), validate() for the whole config (values set by flags or code).

void check_positive_seconds(const std::string& key, double v) {
  if (!std::isfinite(v) || v <= 0.0) bad(key, number_text(v), "accepted: a number > 0 (seconds)");
}

void check_fleet(const FleetConfig& f) {
  check_positive_seconds("[fleet] lease_s", f.lease_s);
  check_positive_seconds("[fleet] refresh_s", f.refresh_s);
  if (f.lease_s <= f.refresh_s) {
    bad("[fleet] lease_s", number_text(f.lease_s),
        "must exceed [fleet] refresh_s (" + number_text(f.refresh_s) +
            "): a robot would lose its task between two refreshes");
  }
}

void check_priority_weight(double v) {
  if (!std::isfinite(v) || v < 0.0) {
    bad("[allocation] priority_weight", number_text(v), "accepted: a number >= 0");
  }
}

void check_domain(int v) {
  if (v < 0 || v > wire::ParticipantConfig::kMaxDomainId) {
    bad("[dds] domain", std::to_string(v),
        "accepted: an integer in 0.." + std::to_string(wire::ParticipantConfig::kMaxDomainId));
  }
}

void check_dds(const wire::ParticipantConfig& d) {
  check_domain(d.domain_id);
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw KeyError("[dds]", std::string("[dds]: ") + e.what());
  }
}

void check_schedules(const std::vector<ScheduleConfig>& schedules) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < schedules.size(); ++i) {
    const auto& s = schedules[i];
    const std::string at = "[[schedules]] #" + std::to_string(i + 1) + " ";
    if (s.name.empty()) bad(at + "name", "''", "accepted: a non-empty string");
    if (!names.insert(s.name).second) {
      bad(at + "name", "'" + s.name + "'", "another schedule has this name; names are unique");
    }
    try {
      (void)Recurrence::parse(s.every);
    } catch (const std::invalid_argument& e) {
      bad(at + "every", "'" + s.every + "'", e.what());
    }
    if (s.map_id.empty()) bad(at + "map", "''", "accepted: a map id");
    std::set<std::int64_t> ids;
    for (const auto id : s.task_ids) {
      if (id <= 0) bad(at + "tasks", std::to_string(id), "accepted: task ids > 0");
      if (!ids.insert(id).second) bad(at + "tasks", std::to_string(id), "listed twice");
    }
  }
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

bool is_loopback(const std::string& bind) {
  if (bind == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, bind.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24U) == 127U;
  in6_addr v6{};
  if (inet_pton(AF_INET6, bind.c_str(), &v6) != 1) return false;
  if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
  return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
}

bool is_address(const std::string& bind) {
  in_addr v4{};
  in6_addr v6{};
  return bind == "localhost" || inet_pton(AF_INET, bind.c_str(), &v4) == 1 ||
         inet_pton(AF_INET6, bind.c_str(), &v6) == 1;
}

void check_api(const ApiConfig& a) {
  if (!is_address(a.bind)) {
    bad("[api] bind", quoted(a.bind), "accepted: an IPv4 or IPv6 address, or localhost");
  }
  if (a.port < 0 || a.port > 65535) {
    bad("[api] port", std::to_string(a.port), "accepted: an integer in 0..65535");
  }
  if (a.threads < 1 || a.threads > 256) {
    bad("[api] threads", std::to_string(a.threads), "accepted: an integer in 1..256");
  }
  if (a.max_body_bytes < 1) bad("[api] max_body_bytes", "0", "accepted: an integer >= 1");
  if (a.max_upload_bytes < 1) bad("[api] max_upload_bytes", "0", "accepted: an integer >= 1");
  if (a.token.empty() && !is_loopback(a.bind)) {
    bad("[api] bind", quoted(a.bind),
        a.bind +
            " is not a loopback address; set [api] token (or [api] token_env) to serve "
            "beyond this machine");
  }
}

// `at` names the hook in messages: "[[webhooks]] #2 ".
void check_webhook(const WebhookConfig& w, const std::string& at) {
  try {
    (void)parse_http_url(w.url);
  } catch (const std::invalid_argument& e) {
    bad(at + "url", quoted(w.url), e.what());
  }
  if (w.secret.empty()) {
    bad(at + "secret", "''", "accepted: a non-empty string (set secret or secret_env)");
  }
  if (w.events.empty()) bad(at + "events", "[]", "accepted: a non-empty list of event types");
  std::set<std::string> seen;
  const auto& known = server_event_types();
  for (const auto& type : w.events) {
    if (std::find(known.begin(), known.end(), type) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      bad(at + "events", quoted(type), "unknown event type; accepted: " + list);
    }
    if (!seen.insert(type).second) bad(at + "events", quoted(type), "listed twice");
  }
  if (w.max_attempts < 1 || w.max_attempts > 100) {
    bad(at + "max_attempts", std::to_string(w.max_attempts), "accepted: an integer in 1..100");
  }
  if (!std::isfinite(w.backoff_s) || w.backoff_s < 0.0 || w.backoff_s > 3600.0) {
    bad(at + "backoff_s", number_text(w.backoff_s), "accepted: a number in 0..3600 (seconds)");
  }
  if (!std::isfinite(w.timeout_s) || w.timeout_s <= 0.0 || w.timeout_s > 600.0) {
    bad(at + "timeout_s", number_text(w.timeout_s), "accepted: a number in (0, 600] (seconds)");
  }
}

std::string webhook_at(std::size_t index) {
  return "[[webhooks]] #" + std::to_string(index + 1) + " ";
}

void check_webhooks(const std::vector<WebhookConfig>& hooks) {
  for (std::size_t i = 0; i < hooks.size(); ++i) check_webhook(hooks[i], webhook_at(i));
}

std::string_view to_string(core::AllocationObjective o) {
  return o == core::AllocationObjective::kMakespan ? "makespan" : "total";
}
std::string_view to_string(core::RouteEnd r) {
  return r == core::RouteEnd::kOpen ? "open" : "closed";
}

// ---- parsing -------------------------------------------------------------------------------

std::string show(const toml::node& node) {
  std::ostringstream os;
  os << toml::node_view<const toml::node>(&node);
  return os.str();
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "a list";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

class Reader {
 public:
  Reader(std::string source, std::filesystem::path base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  /// "site.toml:12: " for a node.
  [[nodiscard]] std::string where(const toml::node& node) const { return where(line_of(node)); }
  [[nodiscard]] std::string where(std::uint32_t line) const {
    return source_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": ";
  }

  /// Calls `f(key, node)` for each key of `table` (section `s`, named `prefix` in messages),
  /// refusing keys it does not know; remembers each key's line.
  template <typename F>
  void each_key(const toml::table& table, const SectionDoc& s, const std::string& prefix, F&& f) {
    for (const auto& [key, node] : table) {
      const std::string name = prefix + " " + std::string(key.str());
      bool known = false;
      for (const auto& k : s.keys) known = known || key.str() == k.key;
      if (!known) {
        throw std::invalid_argument(where(line_of(key, node)) + name +
                                    ": unknown key; accepted: " + accepted_keys(s));
      }
      lines_[name] = line_of(key, node);
      try {
        f(std::string(key.str()), name, node);
      } catch (const KeyError& e) {
        throw std::invalid_argument(where(node) + e.what());
      }
    }
  }

  [[nodiscard]] std::string text(const std::string& name, const toml::node& node) const {
    if (const auto* v = node.as_string()) return v->get();
    bad(name, show(node), "expected a string, got " + type_name(node));
  }
  [[nodiscard]] std::filesystem::path path(const std::string& name, const toml::node& node) const {
    const std::string t = text(name, node);
    if (t.empty()) bad(name, show(node), "accepted: a file path (not empty)");
    const std::filesystem::path p(t);
    return p.is_relative() ? base_dir_ / p : p;
  }
  [[nodiscard]] std::int64_t integer(const std::string& name, const toml::node& node,
                                     std::int64_t lo, std::int64_t hi,
                                     const std::string& accepted) const {
    const auto* v = node.as_integer();
    if (v == nullptr) bad(name, show(node), "expected an integer, got " + type_name(node));
    if (v->get() < lo || v->get() > hi) bad(name, show(node), "accepted: " + accepted);
    return v->get();
  }
  [[nodiscard]] double number(const std::string& name, const toml::node& node) const {
    if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
    if (const auto* f = node.as_floating_point()) return f->get();
    bad(name, show(node), "expected a number, got " + type_name(node));
  }
  [[nodiscard]] bool boolean(const std::string& name, const toml::node& node) const {
    if (const auto* b = node.as_boolean()) return b->get();
    bad(name, show(node), "expected true or false, got " + type_name(node));
  }
  template <typename E>
  [[nodiscard]] E choice(const std::string& name, const toml::node& node,
                         const std::vector<std::pair<const char*, E>>& names) const {
    const std::string t = text(name, node);
    std::string list;
    for (const auto& [n, e] : names) {
      if (t == n) return e;
      list += (list.empty() ? "" : ", ") + std::string(n);
    }
    bad(name, show(node), "accepted: " + list);
  }
  /// The value of the environment variable named at `node` (refused when unset or empty).
  [[nodiscard]] std::string from_env(const std::string& name, const toml::node& node) const {
    const std::string var = text(name, node);
    const char* value = var.empty() ? nullptr : std::getenv(var.c_str());
    if (value == nullptr || *value == '\0') {
      bad(name, show(node), "the environment variable '" + var + "' is not set (or empty)");
    }
    return value;
  }
  [[nodiscard]] const toml::array& list(const std::string& name, const toml::node& node) const {
    if (const auto* a = node.as_array()) return *a;
    bad(name, show(node), "expected a list, got " + type_name(node));
  }

  /// Remembers that `key` (a section header such as "[dds]") was set at `node`.
  void note(const std::string& key, const toml::node& node) { lines_[key] = line_of(node); }

  /// The line where `key` (as "[section] key") was set, 0 when it was not.
  [[nodiscard]] std::uint32_t line_of_key(const std::string& key) const {
    const auto it = lines_.find(key);
    return it == lines_.end() ? 0 : it->second;
  }

 private:
  static std::uint32_t line_of(const toml::node& node) { return node.source().begin.line; }
  static std::uint32_t line_of(const toml::key& key, const toml::node& node) {
    return key.source().begin.line > 0 ? key.source().begin.line : line_of(node);
  }

  std::string source_;
  std::filesystem::path base_dir_;
  std::map<std::string, std::uint32_t> lines_;
};

void read_database(Reader& r, const toml::table& t, ServerConfig& c) {
  r.each_key(t, doc_of("database"), "[database]",
             [&](const std::string&, const std::string& name, const toml::node& n) {
               c.database = r.path(name, n);
             });
}

void read_dds(Reader& r, const toml::table& t, ServerConfig& c) {
  auto& d = c.dds;
  const auto ms = [&](const std::string& name, const toml::node& n) {
    return std::chrono::milliseconds(r.integer(name, n, 1, std::numeric_limits<std::int32_t>::max(),
                                               "an integer > 0 (milliseconds)"));
  };
  r.each_key(t, doc_of("dds"), "[dds]",
             [&](const std::string& key, const std::string& name, const toml::node& n) {
               if (key == "profile") {
                 d.profile = r.choice<wire::NetworkProfile>(
                     name, n,
                     {{"local", wire::NetworkProfile::kLocal},
                      {"site", wire::NetworkProfile::kSite},
                      {"discovery-server", wire::NetworkProfile::kDiscoveryServer}});
               } else if (key == "domain") {
                 d.domain_id = static_cast<int>(r.integer(
                     name, n, 0, wire::ParticipantConfig::kMaxDomainId,
                     "an integer in 0.." + std::to_string(wire::ParticipantConfig::kMaxDomainId)));
               } else if (key == "interface") {
                 d.interface_address = r.text(name, n);
               } else if (key == "discovery_servers") {
                 d.discovery_servers.clear();
                 for (const auto& s : r.list(name, n))
                   d.discovery_servers.push_back(r.text(name, s));
               } else if (key == "shm") {
                 d.shared_memory = r.boolean(name, n);
               } else if (key == "profile_file") {
                 d.profile_file = r.path(name, n).string();
               } else if (key == "profile_name") {
                 d.profile_name = r.text(name, n);
               } else if (key == "announce_ms") {
                 d.announcement_period = ms(name, n);
               } else if (key == "lease_ms") {
                 d.lease_duration = ms(name, n);
               } else {
                 d.heartbeat_period = ms(name, n);
               }
             });
}

void read_fleet(Reader& r, const toml::table& t, ServerConfig& c) {
  r.each_key(t, doc_of("fleet"), "[fleet]",
             [&](const std::string& key, const std::string& name, const toml::node& n) {
               const double v = r.number(name, n);
               check_positive_seconds(name, v);
               if (key == "lease_s") {
                 c.fleet.lease_s = v;
               } else {
                 c.fleet.refresh_s = v;
               }
             });
}

void read_allocation(Reader& r, const toml::table& t, ServerConfig& c) {
  auto& a = c.allocation;
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  r.each_key(
      t, doc_of("allocation"), "[allocation]",
      [&](const std::string& key, const std::string& name, const toml::node& n) {
        if (key == "objective") {
          a.objective = r.choice<core::AllocationObjective>(
              name, n,
              {{"makespan", core::AllocationObjective::kMakespan},
               {"total", core::AllocationObjective::kTotal}});
        } else if (key == "route_end") {
          a.route_end = r.choice<core::RouteEnd>(
              name, n, {{"open", core::RouteEnd::kOpen}, {"closed", core::RouteEnd::kClosed}});
        } else if (key == "priority_weight") {
          a.priority_weight = r.number(name, n);
          check_priority_weight(a.priority_weight);
        } else if (key == "search_iterations") {
          a.search_iterations =
              static_cast<std::size_t>(r.integer(name, n, 0, kMax, "an integer >= 0"));
        } else {
          a.seed = static_cast<std::uint64_t>(r.integer(name, n, 0, kMax, "an integer >= 0"));
        }
      });
}

void read_log(Reader& r, const toml::table& t, ServerConfig& c) {
  r.each_key(t, doc_of("log"), "[log]",
             [&](const std::string& key, const std::string& name, const toml::node& n) {
               if (key == "level") {
                 c.log.level = r.choice<LogLevel>(name, n,
                                                  {{"trace", LogLevel::kTrace},
                                                   {"debug", LogLevel::kDebug},
                                                   {"info", LogLevel::kInfo},
                                                   {"warn", LogLevel::kWarn},
                                                   {"error", LogLevel::kError}});
               } else {
                 c.log.file = r.path(name, n);
               }
             });
}

void read_api(Reader& r, const toml::table& t, ServerConfig& c) {
  auto& a = c.api;
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  r.each_key(t, doc_of("api"), "[api]",
             [&](const std::string& key, const std::string& name, const toml::node& n) {
               if (key == "bind") {
                 a.bind = r.text(name, n);
               } else if (key == "port") {
                 a.port = static_cast<int>(r.integer(name, n, 0, 65535, "an integer in 0..65535"));
               } else if (key == "token" || key == "token_env") {
                 if (t.contains(key == "token" ? "token_env" : "token")) {
                   bad(name, "(not shown)", "set one of [api] token and [api] token_env, not both");
                 }
                 if (key == "token") {
                   a.token = r.text(name, n);
                   if (a.token.empty()) bad(name, "''", "accepted: a non-empty string");
                 } else {
                   a.token = r.from_env(name, n);
                   a.token_env = r.text(name, n);
                 }
               } else if (key == "max_body_bytes") {
                 a.max_body_bytes =
                     static_cast<std::size_t>(r.integer(name, n, 1, kMax, "an integer >= 1"));
               } else if (key == "max_upload_bytes") {
                 a.max_upload_bytes =
                     static_cast<std::size_t>(r.integer(name, n, 1, kMax, "an integer >= 1"));
               } else {
                 a.threads = static_cast<int>(r.integer(name, n, 1, 256, "an integer in 1..256"));
               }
             });
}

void read_webhooks(Reader& r, const toml::node& node, ServerConfig& c) {
  const auto* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    throw std::invalid_argument(r.where(node) + "webhooks: expected [[webhooks]] tables, got " +
                                type_name(node));
  }
  const SectionDoc& doc = doc_of("webhooks");
  for (const auto& entry : *array) {
    const auto& table = *entry.as_table();
    WebhookConfig w;
    const std::string prefix = "[[webhooks]] #" + std::to_string(c.webhooks.size() + 1);
    r.each_key(table, doc, prefix,
               [&](const std::string& key, const std::string& name, const toml::node& n) {
                 if (key == "url") {
                   w.url = r.text(name, n);
                 } else if (key == "secret" || key == "secret_env") {
                   if (table.contains(key == "secret" ? "secret_env" : "secret")) {
                     bad(name, "(not shown)", "set one of secret and secret_env, not both");
                   }
                   if (key == "secret") {
                     w.secret = r.text(name, n);
                   } else {
                     w.secret = r.from_env(name, n);
                     w.secret_env = r.text(name, n);
                   }
                 } else if (key == "events") {
                   w.events.clear();
                   for (const auto& type : r.list(name, n)) w.events.push_back(r.text(name, type));
                 } else if (key == "max_attempts") {
                   w.max_attempts =
                       static_cast<int>(r.integer(name, n, 1, 100, "an integer in 1..100"));
                 } else if (key == "backoff_s") {
                   w.backoff_s = r.number(name, n);
                 } else {
                   w.timeout_s = r.number(name, n);
                 }
               });
    const char* missing = !table.contains("url") ? "'url'"
                          : !table.contains("secret") && !table.contains("secret_env")
                              ? "'secret' or 'secret_env'"
                              : nullptr;
    if (missing != nullptr) {
      throw std::invalid_argument(r.where(table) + prefix + ": missing key " + missing +
                                  "; required: url, and secret or secret_env");
    }
    c.webhooks.push_back(std::move(w));
  }
}

void read_schedules(Reader& r, const toml::node& node, ServerConfig& c) {
  const auto* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    throw std::invalid_argument(r.where(node) + "schedules: expected [[schedules]] tables, got " +
                                type_name(node));
  }
  const SectionDoc& doc = doc_of("schedules");
  for (const auto& entry : *array) {
    const auto& table = *entry.as_table();
    ScheduleConfig s;
    const std::string prefix = "[[schedules]] #" + std::to_string(c.schedules.size() + 1);
    std::set<std::string> seen;
    r.each_key(table, doc, prefix,
               [&](const std::string& key, const std::string& name, const toml::node& n) {
                 seen.insert(key);
                 if (key == "name") {
                   s.name = r.text(name, n);
                 } else if (key == "every") {
                   s.every = r.text(name, n);
                 } else if (key == "map") {
                   s.map_id = r.text(name, n);
                 } else {
                   for (const auto& id : r.list(name, n)) {
                     s.task_ids.push_back(r.integer(
                         name, id, 1, std::numeric_limits<std::int64_t>::max(), "task ids > 0"));
                   }
                 }
               });
    for (const char* required : {"name", "every", "map"}) {
      if (seen.count(required) == 0) {
        throw std::invalid_argument(r.where(table) + prefix + ": missing key '" + required +
                                    "'; required: name, every, map");
      }
    }
    c.schedules.push_back(std::move(s));
  }
}

}  // namespace

std::string_view to_string(LogLevel level) {
  switch (level) {
    case LogLevel::kTrace: return "trace";
    case LogLevel::kDebug: return "debug";
    case LogLevel::kInfo: return "info";
    case LogLevel::kWarn: return "warn";
    case LogLevel::kError: return "error";
  }
  return "unknown";
}

LogLevel log_level_from_string(std::string_view name) {
  for (const auto l :
       {LogLevel::kTrace, LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarn, LogLevel::kError}) {
    if (to_string(l) == name) return l;
  }
  throw std::invalid_argument("unknown log level '" + std::string(name) +
                              "'; accepted: trace, debug, info, warn, error");
}

ServerConfig::ServerConfig() { dds.name = "adit-server"; }

void ServerConfig::validate() const {
  if (database.empty()) bad("[database] path", "''", "accepted: a file path (not empty)");
  check_dds(dds);
  check_fleet(fleet);
  check_priority_weight(allocation.priority_weight);
  check_schedules(schedules);
  check_api(api);
  check_webhooks(webhooks);
}

const std::vector<std::string>& default_webhook_events() {
  static const std::vector<std::string> types{"task.finished", "map.changed", "robot.lost",
                                              "mission.ended"};
  return types;
}

void WebhookConfig::validate() const { check_webhook(*this, "[[webhooks]] "); }

ServerConfig parse_server_config(std::string_view text, const std::string& source,
                                 const std::filesystem::path& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.source().begin.line) + ": " +
                                std::string(e.description()));
  }
  ServerConfig config;
  Reader reader(source, base_dir);
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    const SectionDoc* section = nullptr;
    for (const auto& s : section_docs()) {
      if (s.name == name) section = &s;
    }
    if (section == nullptr) {
      throw std::invalid_argument(reader.where(node) + name +
                                  ": unknown section; accepted: " + accepted_sections());
    }
    if (section->array_of_tables) {
      if (name == "schedules") read_schedules(reader, node, config);
      if (name == "webhooks") read_webhooks(reader, node, config);
      continue;
    }
    const auto* table = node.as_table();
    if (table == nullptr) {
      throw std::invalid_argument(reader.where(node) + name + ": expected the section [" + name +
                                  "], got " + type_name(node));
    }
    reader.note("[" + name + "]", *table);
    if (name == "database") read_database(reader, *table, config);
    if (name == "dds") read_dds(reader, *table, config);
    if (name == "fleet") read_fleet(reader, *table, config);
    if (name == "allocation") read_allocation(reader, *table, config);
    if (name == "log") read_log(reader, *table, config);
    if (name == "api") read_api(reader, *table, config);
  }
  // What spans keys (lease_s against refresh_s, the DDS profile's needs, unique names).
  try {
    config.validate();
  } catch (const KeyError& e) {
    throw std::invalid_argument(reader.where(reader.line_of_key(e.key())) + e.what());
  }
  return config;
}

ServerConfig load_server_config(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw std::invalid_argument("config file '" + file.string() +
                                "' cannot be read (missing or not permitted)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::invalid_argument("config file '" + file.string() + "': read error");
  return parse_server_config(text.str(), file.string(),
                             std::filesystem::absolute(file).parent_path());
}

std::string to_toml(const ServerConfig& c) {
  toml::table root;
  root.insert("database", toml::table{{"path", c.database.string()}});
  toml::table dds{{"profile", std::string(wire::to_string(c.dds.profile))},
                  {"domain", c.dds.domain_id},
                  {"shm", c.dds.shared_memory},
                  {"announce_ms", static_cast<std::int64_t>(c.dds.announcement_period.count())},
                  {"lease_ms", static_cast<std::int64_t>(c.dds.lease_duration.count())},
                  {"heartbeat_ms", static_cast<std::int64_t>(c.dds.heartbeat_period.count())}};
  if (!c.dds.interface_address.empty()) dds.insert("interface", c.dds.interface_address);
  if (!c.dds.discovery_servers.empty()) {
    toml::array servers;
    for (const auto& s : c.dds.discovery_servers) servers.push_back(s);
    dds.insert("discovery_servers", std::move(servers));
  }
  if (!c.dds.profile_file.empty()) dds.insert("profile_file", c.dds.profile_file);
  if (!c.dds.profile_name.empty()) dds.insert("profile_name", c.dds.profile_name);
  root.insert("dds", std::move(dds));
  root.insert("fleet", toml::table{{"lease_s", c.fleet.lease_s}, {"refresh_s", c.fleet.refresh_s}});
  root.insert(
      "allocation",
      toml::table{{"objective", std::string(to_string(c.allocation.objective))},
                  {"route_end", std::string(to_string(c.allocation.route_end))},
                  {"priority_weight", c.allocation.priority_weight},
                  {"search_iterations", static_cast<std::int64_t>(c.allocation.search_iterations)},
                  {"seed", static_cast<std::int64_t>(c.allocation.seed)}});
  toml::table log{{"level", std::string(to_string(c.log.level))}};
  if (!c.log.file.empty()) log.insert("file", c.log.file.string());
  root.insert("log", std::move(log));
  if (!c.schedules.empty()) {
    toml::array schedules;
    for (const auto& s : c.schedules) {
      toml::table t{{"name", s.name}, {"every", s.every}, {"map", s.map_id}};
      if (!s.task_ids.empty()) {
        toml::array ids;
        for (const auto id : s.task_ids) ids.push_back(id);
        t.insert("tasks", std::move(ids));
      }
      schedules.push_back(std::move(t));
    }
    root.insert("schedules", std::move(schedules));
  }
  toml::table api{{"bind", c.api.bind},
                  {"port", c.api.port},
                  {"max_body_bytes", static_cast<std::int64_t>(c.api.max_body_bytes)},
                  {"max_upload_bytes", static_cast<std::int64_t>(c.api.max_upload_bytes)},
                  {"threads", c.api.threads}};
  if (!c.api.token_env.empty()) {
    api.insert("token_env", c.api.token_env);
  } else if (!c.api.token.empty()) {
    api.insert("token", c.api.token);
  }
  root.insert("api", std::move(api));
  if (!c.webhooks.empty()) {
    toml::array hooks;
    for (const auto& w : c.webhooks) {
      toml::array events;
      for (const auto& e : w.events) events.push_back(e);
      toml::table t{{"url", w.url},
                    {"events", std::move(events)},
                    {"max_attempts", w.max_attempts},
                    {"backoff_s", w.backoff_s},
                    {"timeout_s", w.timeout_s}};
      if (!w.secret_env.empty()) {
        t.insert("secret_env", w.secret_env);
      } else {
        t.insert("secret", w.secret);
      }
      hooks.push_back(std::move(t));
    }
    root.insert("webhooks", std::move(hooks));
  }
  std::ostringstream os;
  os << root << '\n';
  return os.str();
}

std::string summary(const ServerConfig& c) {
  std::ostringstream os;
  os << "database " << c.database.string() << "; dds " << wire::to_string(c.dds.profile)
     << " domain " << c.dds.domain_id
     << (c.dds.profile_file.empty() ? "" : " profile_file " + c.dds.profile_file)
     << "; fleet lease " << c.fleet.lease_s << " s, refresh " << c.fleet.refresh_s
     << " s; allocation " << to_string(c.allocation.objective) << " "
     << to_string(c.allocation.route_end) << " routes, priority weight "
     << c.allocation.priority_weight << ", " << c.allocation.search_iterations
     << " search iterations, seed " << c.allocation.seed << "; log " << to_string(c.log.level)
     << (c.log.file.empty() ? "" : " to " + c.log.file.string()) << "; " << c.schedules.size()
     << " schedule(s); api " << c.api.bind << ":" << c.api.port << " "
     << (c.api.token.empty() ? "without token" : "with token") << ", " << c.api.threads
     << " threads, body <= " << c.api.max_body_bytes << " B, upload <= " << c.api.max_upload_bytes
     << " B; " << c.webhooks.size() << " webhook(s)";
  for (const auto& w : c.webhooks) {
    // The URL without its query (it may carry a key); never the secret.
    std::string url = w.url;
    try {
      url = loggable_url(parse_http_url(w.url));
    } catch (const std::invalid_argument&) {
      url = "(bad URL)";
    }
    os << " " << url << " [";
    for (std::size_t i = 0; i < w.events.size(); ++i) os << (i ? "," : "") << w.events[i];
    os << "]";
  }
  return os.str();
}

std::string config_keys_help() {
  // The defaults as to_toml writes them.
  const toml::table defaults = toml::parse(to_toml(ServerConfig{}));
  std::ostringstream os;
  os << "Configuration file (--config, TOML; every key optional; relative paths are taken from "
        "the file's folder; unknown sections and keys are refused):\n";
  for (const auto& s : section_docs()) {
    os << "  " << header_of(s) << "\n";
    for (const auto& k : s.keys) {
      os << "    " << k.key << ": " << k.meaning << "; accepted: " << k.accepted;
      if (const auto* section = defaults.get_as<toml::table>(s.name)) {
        if (const auto* value = section->get(k.key)) os << "; default: " << show(*value);
      }
      os << "\n";
    }
  }
  return os.str();
}

}  // namespace adit::server
