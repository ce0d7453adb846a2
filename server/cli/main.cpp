// adit: the operator command over adit-server's REST API (see adit/cli_client/run_cli.hpp).
#include "adit/cli_client/run_cli.hpp"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return adit::cli_client::run_cli(args, std::cout, std::cerr);
}
