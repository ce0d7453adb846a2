#include "test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <system_error>

namespace adit::test {

namespace fs = std::filesystem;

std::optional<fs::path> data_dir() {
  if (const char* env = std::getenv("ADIT_DATA_DIR"); env != nullptr && *env != '\0') {
    if (fs::is_directory(env)) return fs::path(env);
  }
#ifdef ADIT_DATA_DIR
  if (fs::is_directory(ADIT_DATA_DIR)) return fs::path(ADIT_DATA_DIR);
#endif
  return std::nullopt;
}

std::optional<fs::path> data_file(const std::string& relative) {
  const auto dir = data_dir();
  if (!dir) return std::nullopt;
  const fs::path p = *dir / relative;
  if (!fs::exists(p)) return std::nullopt;
  return p;
}

TempDir::TempDir() {
  std::random_device rd;
  const fs::path base = fs::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate =
        base / ("adit-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::error_code ec;
    if (fs::create_directory(candidate, ec)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary directory under " + base.string());
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

DdsDomain::DdsDomain() {
  ::unsetenv("ROS_DISCOVERY_SERVER");
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  const fs::path dir = fs::temp_directory_path() / "adit-dds-domains";
  fs::create_directories(dir);
  // Start at a pid-dependent offset so that concurrent processes rarely contend.
  const int start = static_cast<int>(::getpid() % 200);
  for (int k = 0; k < 200; ++k) {
    const int id = 20 + (start + k) % 200;  // 20..219
    const fs::path lock = dir / (std::to_string(id) + ".lock");
    const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = id;
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id for this test in " + dir.string());
}

DdsDomain::~DdsDomain() {
  if (fd_ >= 0) ::close(fd_);
}

CpuHog::CpuHog(unsigned threads) {
  for (unsigned i = 0; i < threads; ++i) {
    threads_.emplace_back([this] {
      volatile std::uint64_t x = 0;
      while (!stop_.load(std::memory_order_relaxed)) x = x + 1;
    });
  }
}

CpuHog::~CpuHog() {
  stop_ = true;
  for (auto& t : threads_) t.join();
}

fs::path self_executable() { return fs::read_symlink("/proc/self/exe"); }

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

int stop_process(pid_t pid) {
  using namespace std::chrono_literals;
  if (kill(pid, SIGTERM) != 0) return wait_exit(pid, 5s);
  const int status = wait_exit(pid, 20s);
  if (status >= 0) return status;
  kill(pid, SIGKILL);
  (void)wait_exit(pid, 5s);
  return -1;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool wait_for_text(const fs::path& file, const std::string& text,
                   std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (slurp(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace adit::test
