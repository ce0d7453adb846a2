// test_storage's main: the gtest runner, or the crash test's writer when given its flag.

#include "crash_writer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <exception>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  if (argc == 5 && std::strcmp(argv[1], adit::storage::kCrashWriterFlag) == 0) {
    try {
      return adit::storage::run_crash_writer(argv[2], std::stoi(argv[3]), std::stoi(argv[4]));
    } catch (const std::exception& e) {
      std::cerr << "crash writer: " << e.what() << '\n';
      return 2;
    }
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
