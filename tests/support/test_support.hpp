#pragma once

// Helpers shared by every test executable: real data, temporary directories, DDS domains,
// error-message checks.

#include <gtest/gtest.h>

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adit::test {

/// Expects `f` to throw std::invalid_argument whose message contains `needle`.
template <typename F>
void expect_invalid(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

/// Folder of the real test data (`../shared/data` beside the checkout, or ADIT_DATA_DIR at
/// configure time, or the ADIT_DATA_DIR environment variable); nullopt when absent.
[[nodiscard]] std::optional<std::filesystem::path> data_dir();

/// Path of `relative` under the data folder, or nullopt when the folder or file is absent.
[[nodiscard]] std::optional<std::filesystem::path> data_file(const std::string& relative);

/// A fresh directory for one test, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const {
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
};

/// A DDS domain id held exclusively by this process for its lifetime (an flock'ed file per
/// id in the temp folder), so that concurrent test processes (`ctest -j`) never share a
/// domain (PLATFORM.md trap 3). Also clears ROS_DISCOVERY_SERVER (trap 9).
class DdsDomain {
 public:
  DdsDomain();
  ~DdsDomain();
  DdsDomain(const DdsDomain&) = delete;
  DdsDomain& operator=(const DdsDomain&) = delete;
  [[nodiscard]] int id() const { return id_; }

 private:
  int id_{-1};
  int fd_{-1};
};

/// Busy threads (one per core by default) spinning until destruction: a CPU hog for tests that
/// show an outcome does not depend on the machine's load. Stopped and joined by the destructor.
class CpuHog {
 public:
  explicit CpuHog(unsigned threads = std::max(2U, std::thread::hardware_concurrency()));
  ~CpuHog();
  CpuHog(const CpuHog&) = delete;
  CpuHog& operator=(const CpuHog&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

/// Path of the running test executable (to re-launch it as a child process).
[[nodiscard]] std::filesystem::path self_executable();

/// Starts the executable `args[0]` with `args`, stdout and stderr into `log`; its pid, or -1
/// when it could not be started. Stop it by this pid (wait_exit, stop_process).
[[nodiscard]] pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log);

/// Waits (host time, bounded) for `pid` to exit: its exit status (128 when a signal ended it),
/// or -1 when it still runs after `timeout`.
[[nodiscard]] int wait_exit(pid_t pid, std::chrono::milliseconds timeout);

/// Stops `pid` with SIGTERM (SIGKILL when it has not exited after 20 s): its exit status, or
/// -1 when it had to be killed.
int stop_process(pid_t pid);

/// The whole file as text ("" when it cannot be read).
[[nodiscard]] std::string slurp(const std::filesystem::path& file);

/// Waits (host time, bounded) until `file` holds `text`; whether it does.
[[nodiscard]] bool wait_for_text(const std::filesystem::path& file, const std::string& text,
                                 std::chrono::milliseconds timeout);

}  // namespace adit::test

/// Skips the current test with a message when the real data file is absent.
#define ADIT_REQUIRE_DATA(var, relative)                                                 \
  const auto var##_opt = ::adit::test::data_file(relative);                              \
  if (!var##_opt) {                                                                      \
    GTEST_SKIP() << "real data '" << (relative)                                          \
                 << "' not found (set ADIT_DATA_DIR or place ../shared/data beside the " \
                    "checkout)";                                                         \
  }                                                                                      \
  const std::filesystem::path var = *var##_opt
