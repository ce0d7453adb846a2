// adit-agent: one robot's agent (see adit/agent/agent_cli.hpp).
#include "adit/agent/agent_cli.hpp"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return adit::agent::run_agent_cli(args, std::cout, std::cerr);
}
