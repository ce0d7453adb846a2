#include "adit/sim/scenario_cli.hpp"

#include "adit/cli/options.hpp"
#include "adit/sim/scenario.hpp"

#include <octomap/OcTree.h>

#include <cstdint>
#include <exception>
#include <limits>
#include <stdexcept>

namespace adit::sim {
namespace internal {
namespace {

void summarise(const Scenario& s, std::ostream& out) {
  out << s.name << ": " << s.tasks.size() << " task(s), " << s.robots.size() << " robot(s), "
      << s.historical.triangles.size() << " historical / " << s.truth.triangles.size()
      << " true triangles, historical map " << s.historical_map_path.string() << " ("
      << s.map_resolution << " m)\n";
}

}  // namespace
}  // namespace internal

int run_scenario_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string name;
  std::string dir;
  std::uint64_t seed = 1;
  std::string data = "../shared/data";
  try {
    const auto app = cli::make_app("Generates, lists and checks the simulator's scenario worlds.",
                                   "adit-scenario");
    app->require_subcommand(1);
    CLI::App* list = app->add_subcommand("list", "Print the names generate accepts.");
    CLI::App* generate =
        app->add_subcommand("generate", "Generate a scenario deterministically into a folder.");
    std::vector<std::string> names = scenario_names();
    for (const auto& n : data_scenario_names()) names.push_back(n);
    generate->add_option("name", name, "scenario name")
        ->required()
        ->check(cli::one_of(names))
        ->type_name("NAME");
    generate->add_option("out-dir", dir, "folder to write (created if needed)")
        ->required()
        ->type_name("DIR");
    generate->add_option("--seed", seed, "seeds the wall roughness and rock shapes")
        ->check(cli::integer_in(0, std::numeric_limits<std::uint32_t>::max()))
        ->type_name("N");
    generate
        ->add_option("--data", data,
                     "folder holding maps/ for the real-geometry scenarios (default "
                     "../shared/data)")
        ->type_name("DIR");
    CLI::App* check = app->add_subcommand(
        "check", "Load a scenario folder and read its historical map whole; print its summary.");
    check->add_option("dir", dir, "scenario folder")->required()->type_name("DIR");
    if (const auto rc = cli::parse(*app, args, out, err)) return *rc;

    if (list->parsed()) {
      for (const auto& n : scenario_names()) out << n << '\n';
      for (const auto& n : data_scenario_names()) out << n << '\n';
    } else if (generate->parsed()) {
      Scenario s = generate_scenario(name, seed, data);
      write_scenario(s, dir);
      internal::summarise(s, out);
    } else {
      const Scenario s = load_scenario(dir);
      const mapping::OccupancyMap map = read_historical_map(s.historical_map_path);
      internal::summarise(s, out);
      out << "historical map: " << map.tree().size() << " nodes, read whole\n";
    }
    return 0;
  } catch (const std::exception& e) {
    err << "adit-scenario: " << e.what() << '\n';
    return cli::kRunError;
  }
}

}  // namespace adit::sim
