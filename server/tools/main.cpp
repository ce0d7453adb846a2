// adit-dispatch: the stand-in for adit-server (see adit/server/dispatch_cli.hpp).
#include "adit/server/dispatch_cli.hpp"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return adit::server::run_dispatch_cli(args, std::cout, std::cerr);
}
