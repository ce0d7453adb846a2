// adit-scenario: generates, lists and checks the simulator's scenario worlds.
#include "adit/sim/scenario_cli.hpp"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return adit::sim::run_scenario_cli(args, std::cout, std::cerr);
}
