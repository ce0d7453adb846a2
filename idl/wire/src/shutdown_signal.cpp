#include "adit/wire/shutdown_signal.hpp"

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <string>

namespace adit::wire {

namespace {

std::atomic<bool> g_installed{false};
std::atomic<int> g_signal{0};
int g_pipe[2] = {-1, -1};
struct sigaction g_old_int {};
struct sigaction g_old_term {};

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  const char byte = 1;
  const int saved = errno;
  (void)!::write(g_pipe[1], &byte, 1);  // async-signal-safe; a full pipe is fine
  errno = saved;
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
  if (g_installed.exchange(true)) {
    throw std::logic_error("only one ShutdownSignal may exist at a time");
  }
  if (::pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    g_installed = false;
    throw std::runtime_error(std::string("ShutdownSignal: pipe2 failed: ") + std::strerror(errno));
  }
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = &on_signal;
  sigemptyset(&sa.sa_mask);
  if (::sigaction(SIGINT, &sa, &g_old_int) != 0 || ::sigaction(SIGTERM, &sa, &g_old_term) != 0) {
    const std::string why = std::strerror(errno);
    ::close(g_pipe[0]);
    ::close(g_pipe[1]);
    g_installed = false;
    throw std::runtime_error("ShutdownSignal: sigaction failed: " + why);
  }
}

ShutdownSignal::~ShutdownSignal() {
  ::sigaction(SIGINT, &g_old_int, nullptr);
  ::sigaction(SIGTERM, &g_old_term, nullptr);
  ::close(g_pipe[0]);
  ::close(g_pipe[1]);
  g_pipe[0] = g_pipe[1] = -1;
  g_installed = false;
}

bool ShutdownSignal::requested() const { return g_signal.load() != 0; }

int ShutdownSignal::signal_number() const { return g_signal.load(); }

bool ShutdownSignal::wait_for(std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!requested()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{g_pipe[0], POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));  // EINTR: loop re-checks
  }
  return requested();
}

void ShutdownSignal::wait() const {
  while (!wait_for(std::chrono::hours(1))) {
  }
}

}  // namespace adit::wire
