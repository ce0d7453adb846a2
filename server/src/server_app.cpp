#include "adit/server/server_app.hpp"

#include "adit/server/event_log.hpp"
#include "adit/server/logging.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "adit/wire/dds_bus.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <string>

namespace adit::server {

namespace {

// How often the loop wakes to look at the signal (and, with the Coordinator, to step it).
constexpr std::chrono::milliseconds kTick{100};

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
    logger->info("adit-server ready on DDS domain {}", config.dds.domain_id);
    while (!shutdown.wait_for(kTick)) {
    }
    events.record(spdlog::level::info, "server", "server.stop", "",
                  "on " + signal_name(shutdown.signal_number()));
  }  // the bus deletes its participant here
  logger->info("adit-server stopped ({})", signal_name(shutdown.signal_number()));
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
