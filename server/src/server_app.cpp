#include "adit/server/server_app.hpp"

#include "adit/server/event_log.hpp"
#include "adit/server/logging.hpp"
#include "adit/server/schedule.hpp"
#include "adit/server/site.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "adit/wire/dds_bus.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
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

std::string signal_name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace

int run_server(const ServerConfig& config, const wire::ShutdownSignal& shutdown) {
  config.validate();
  const auto logger = setup_logging(config.log);
  storage::SqliteStore store(config.database);
  EventLog events(store, logger);
  {
    wire::BusOptions bus_options;
    bus_options.name = config.dds.name;
    wire::DdsBus bus(config.dds, bus_options);
    // The configuration is logged once, with the stored start event.
    events.record(spdlog::level::info, "server", "server.start", "", summary(config));
    Site site(store, SiteOptions{});
    sync_schedules(config, store, events);
    Coordinator coordinator(store, bus, site, events, coordinator_options(config));
    logger->info("adit-server ready on DDS domain {}", config.dds.domain_id);
    while (!shutdown.wait_for(kTick)) coordinator.step(unix_now());
    events.record(spdlog::level::info, "server", "server.stop", "",
                  "on " + signal_name(shutdown.signal_number()));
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
