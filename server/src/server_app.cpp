#include "adit/server/server_app.hpp"

#include "adit/server/api_routes.hpp"
#include "adit/server/event_hub.hpp"
#include "adit/server/event_log.hpp"
#include "adit/server/http_api.hpp"
#include "adit/server/logging.hpp"
#include "adit/server/schedule.hpp"
#include "adit/server/site.hpp"
#include "adit/server/webhooks.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "adit/wire/dds_bus.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <csignal>
#include <set>
#include <string>

namespace adit::server {

namespace {

// How often the loop wakes to look at the signal and step the Coordinator: the latency of
// every decision (a robot finishing gets its next task within a tick).
constexpr std::chrono::milliseconds kTick{50};

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The [[schedules]] of the configuration that the database does not hold yet (by name) are
// added, first due per their recurrence; stored ones are kept as they are (their next due
// time survives restarts).
void sync_schedules(const ServerConfig& config, storage::SqliteStore& store, EventLog& events) {
  std::set<std::string> stored;
  storage::Page page{0, storage::Page::kMaxLimit};
  for (;;) {
    const auto p = store.schedules(page);
    for (const auto& r : p.items) stored.insert(r.schedule.name);
    if (!p.more) break;
    page.offset += p.items.size();
  }
  for (const ScheduleConfig& s : config.schedules) {
    if (stored.count(s.name)) continue;
    storage::NewSchedule n;
    n.name = s.name;
    n.spec = Recurrence::parse(s.every).to_string();
    n.map_id = s.map_id;
    n.task_ids = s.task_ids;
    n.created_by = "config";
    n.next_due_s = Recurrence::parse(s.every).first_due(unix_now());
    const auto added = store.add_schedule(n, "config");
    if (!added.ok()) {
      events.record(spdlog::level::warn, "server", "schedule.refused", "schedule:" + s.name,
                    added.reason);
    }
  }
}

HttpOptions http_options(const ApiConfig& c) {
  HttpOptions o;
  o.bind = c.bind;
  o.port = c.port;
  o.token = c.token;
  o.max_body_bytes = c.max_body_bytes;
  o.max_upload_bytes = c.max_upload_bytes;
  o.threads = static_cast<std::size_t>(c.threads);
  return o;
}

// Written whole or not at all (renamed into place): a reader never sees half a number.
void write_port_file(const std::filesystem::path& file, int port) {
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::trunc);
    out << port << '\n';
    if (!out) throw std::runtime_error("cannot write the port file " + partial.string());
  }
  std::filesystem::rename(partial, file);
}

std::string signal_name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace

int run_server(const ServerConfig& config, const wire::ShutdownSignal& shutdown) {
  config.validate();
  const auto logger = setup_logging(config.log);
  storage::SqliteStore store(config.database);
  EventHub hub;
  EventLog events(store, logger, &hub);
  {
    wire::BusOptions bus_options;
    bus_options.name = config.dds.name;
    wire::DdsBus bus(config.dds, bus_options);
    // The configuration is logged once, with the stored start event.
    events.record(spdlog::level::info, "server", "server.start", "", summary(config));
    Site site(store, SiteOptions{}, &hub);
    sync_schedules(config, store, events);
    Coordinator coordinator(store, bus, site, events, coordinator_options(config), &hub);
    WebhookDispatcher webhooks(hub, config.webhooks);
    HttpApi api(http_options(config.api));
    std::filesystem::path backup_dir = config.database.parent_path();
    if (backup_dir.empty()) backup_dir = std::filesystem::temp_directory_path();
    // Half the request threads at most hold live streams: the rest answer requests.
    const std::size_t max_streams =
        std::max<std::size_t>(1, static_cast<std::size_t>(config.api.threads) / 2);
    add_api_routes(
        api, ApiContext{store, site, coordinator, events, unix_now, backup_dir, &hub, max_streams});
    const int port = api.start();
    if (!config.api.port_file.empty()) write_port_file(config.api.port_file, port);
    logger->info("adit-server ready on DDS domain {}, HTTP API on http://{}:{}/api/v1",
                 config.dds.domain_id, config.api.bind, port);
    while (!shutdown.wait_for(kTick)) coordinator.step(unix_now());
    events.record(spdlog::level::info, "server", "server.stop", "",
                  "on " + signal_name(shutdown.signal_number()));
    hub.close();  // ends every live stream
    api.stop();
    webhooks.stop();
  }  // the bus deletes its participant here
  logger->info("adit-server stopped ({})", signal_name(shutdown.signal_number()));
  return 0;
}

int import_site_into(const ServerConfig& config, const std::filesystem::path& dir,
                     std::ostream& out) {
  config.validate();
  storage::SqliteStore store(config.database);
  Site site(store, SiteOptions{});
  const auto imported = site.import_site(dir, "import-site");
  if (!imported.ok()) {
    out << "import-site: " << imported.reason << '\n';
    return 1;
  }
  for (const auto& m : imported.value.maps) {
    out << "map " << m.map_id << " version " << m.version << " (" << m.size_bytes << " bytes)\n";
  }
  out << imported.value.task_ids.size() << " task(s):";
  for (const std::int64_t id : imported.value.task_ids) out << ' ' << id;
  out << '\n';
  return 0;
}

CoordinatorOptions coordinator_options(const ServerConfig& config) {
  CoordinatorOptions options;
  options.lease_s = config.fleet.lease_s;
  options.refresh_s = config.fleet.refresh_s;
  options.allocation = config.allocation;
  return options;
}

}  // namespace adit::server
