#include "adit/sim/scenario_cli.hpp"

#include "adit/sim/scenario.hpp"

#include <exception>
#include <stdexcept>

namespace adit::sim {
namespace internal {
namespace {

constexpr const char* kUsage =
    "usage: adit-scenario list\n"
    "       adit-scenario generate <name> <out-dir> [--seed N]\n"
    "       adit-scenario check <dir>\n";

void summarise(const Scenario& s, std::ostream& out) {
  out << s.name << ": " << s.tasks.size() << " task(s), " << s.robots.size() << " robot(s), "
      << s.historical.triangles.size() << " historical / " << s.truth.triangles.size()
      << " true triangles, historical map " << s.historical_map_path.string() << " ("
      << s.map_resolution << " m)\n";
}

}  // namespace
}  // namespace internal

int run_scenario_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  try {
    if (args.size() == 1 && args[0] == "list") {
      for (const auto& name : scenario_names()) out << name << '\n';
      return 0;
    }
    if (args.size() == 2 && args[0] == "check") {
      internal::summarise(load_scenario(args[1]), out);
      return 0;
    }
    if ((args.size() == 3 || (args.size() == 5 && args[3] == "--seed")) && args[0] == "generate") {
      std::uint64_t seed = 1;
      if (args.size() == 5) {
        std::size_t used = 0;
        try {
          seed = std::stoull(args[4], &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != args[4].size() || args[4][0] == '-') {
          err << "--seed '" << args[4] << "': expected a non-negative integer\n";
          return 2;
        }
      }
      Scenario s = generate_scenario(args[1], seed);
      write_scenario(s, args[2]);
      internal::summarise(s, out);
      return 0;
    }
    err << internal::kUsage;
    return 2;
  } catch (const std::exception& e) {
    err << "adit-scenario: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace adit::sim
