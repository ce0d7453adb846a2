#include "log.hpp"

#include <cstdio>
#include <mutex>

namespace adit::wire::internal {

namespace {

void write(const char* level, std::string_view message) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  std::fprintf(stderr, "adit-wire: %s: %.*s\n", level, static_cast<int>(message.size()),
               message.data());
}

}  // namespace

void log_error(std::string_view message) { write("error", message); }
void log_warning(std::string_view message) { write("warning", message); }

}  // namespace adit::wire::internal
