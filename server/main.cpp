// adit-server: the site server (see adit/server/server_cli.hpp).
#include "adit/server/server_cli.hpp"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return adit::server::run_server_cli(args, std::cout, std::cerr);
}
