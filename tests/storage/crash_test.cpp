// Crash test: a child process writes acknowledged records in a loop and is killed with
// SIGKILL at random moments; every record it reported as committed must survive.

#include "adit/storage/sqlite_store.hpp"
#include "crash_writer.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace adit::storage {
namespace {

constexpr int kRounds = 50;
constexpr std::uint64_t kSamplesPerRecord = 20;
constexpr int kReplyTimeoutMs = 30000;

std::string record_id(int round, std::uint64_t i) {
  std::string id = "r";
  id += std::to_string(round);
  id += '-';
  id += std::to_string(i);
  return id;
}

// Reads newline-separated ids from `fd` into `ids` until `want` ids arrived (or EOF / error
// when want == 0); returns false on a timeout.
bool read_ids(int fd, std::string& buffer, std::vector<std::uint64_t>& ids, std::size_t want) {
  while (want == 0 || ids.size() < want) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, kReplyTimeoutMs) <= 0) return false;
    char chunk[256];
    const ssize_t n = read(fd, chunk, sizeof chunk);
    if (n <= 0) return want == 0;
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (auto nl = buffer.find('\n'); nl != std::string::npos; nl = buffer.find('\n')) {
      ids.push_back(std::stoull(buffer.substr(0, nl)));
      buffer.erase(0, nl + 1);
    }
  }
  return true;
}

TEST(Crash, SigkilledWriterLosesNoAcknowledgedRecord) {
  adit::test::TempDir dir;
  const auto path = dir / "crash.db";
  {
    SqliteStore s(path);
    const auto tasks = test::seed(s, 1);
    test::expect_ok(s.create_mission({"crash", "mine", 1, tasks, "test"}, "test"), "mission");
  }
  std::mt19937 rng(20261214);
  std::uniform_int_distribution<std::size_t> wait_for(1, 8);
  std::uniform_int_distribution<int> kill_delay_us(0, 20000);
  const std::string exe = adit::test::self_executable().string();
  for (int round = 0; round < kRounds; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    ASSERT_EQ(fcntl(fds[0], F_SETFD, FD_CLOEXEC), 0);
    const std::string fd_arg = std::to_string(fds[1]);
    const std::string round_arg = std::to_string(round);
    const std::string path_arg = path.string();
    std::vector<char*> argv{
        const_cast<char*>(exe.c_str()),       const_cast<char*>(kCrashWriterFlag),
        const_cast<char*>(path_arg.c_str()),  const_cast<char*>(fd_arg.c_str()),
        const_cast<char*>(round_arg.c_str()), nullptr};
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);
    close(fds[1]);

    std::string buffer;
    std::vector<std::uint64_t> ids;
    const bool got = read_ids(fds[0], buffer, ids, wait_for(rng));
    // A random moment within the next record's cycle (three fsync'ed transactions), not
    // always just after an acknowledgement.
    std::this_thread::sleep_for(std::chrono::microseconds(kill_delay_us(rng)));
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(got) << "round " << round << ": the writer reported nothing in time";
    ASSERT_TRUE(read_ids(fds[0], buffer, ids, 0));  // what it reported before dying
    close(fds[0]);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "round " << round << ": the writer ended on its own (status " << status << ")";

    SqliteStore s(path);
    ASSERT_EQ(s.integrity_check(), "ok") << "round " << round;
    for (const auto i : ids) {
      const auto id = record_id(round, i);
      const auto a = s.assignment(id);
      ASSERT_TRUE(a) << id;
      EXPECT_EQ(a->status, AssignmentStatus::kCompleted) << id;
      EXPECT_EQ(s.assignment_progress(id, {0, 100}).items.size(), kSamplesPerRecord) << id;
    }
    // The record in flight at the kill is all or nothing: its progress batch is whole.
    const auto next = record_id(round, ids.size());
    if (s.assignment(next)) {
      const auto n = s.assignment_progress(next, {0, 100}).items.size();
      EXPECT_TRUE(n == 0 || n == kSamplesPerRecord) << next << " has " << n << " samples";
    }
  }
}

}  // namespace

int run_crash_writer(const std::string& path, int fd, int round) {
  SqliteStore s(path);
  const auto task = s.tasks({0, 1}).items.at(0).id;
  const auto mission = s.missions({0, 1e18, std::nullopt}, {0, 1}).items.at(0).id;
  for (std::uint64_t i = 0;; ++i) {
    const auto id = record_id(round, i);
    test::expect_ok(s.create_assignment({id, mission, task, "spot-1", 1, 0, 1.0}, "server"), id);
    std::vector<core::ProgressSample> batch;
    for (std::uint64_t k = 0; k < kSamplesPerRecord; ++k) {
      batch.push_back(test::make_sample("spot-1", id, 1, k, 0, 0));
    }
    if (s.append_progress(batch).stored != kSamplesPerRecord) return 3;
    core::TaskResult result;
    result.robot_id = "spot-1";
    result.assignment_id = id;
    result.epoch = 1;
    result.task_id = task;
    result.status = core::ResultStatus::kCompleted;
    test::expect_ok(s.record_result(result), id);
    const std::string line = std::to_string(i) + "\n";
    if (write(fd, line.data(), line.size()) != static_cast<ssize_t>(line.size())) return 4;
  }
}

}  // namespace adit::storage
