// Server and agent in separate processes over Fast DDS on loopback (each test its own
// domain). The child is this executable re-launched with a flag (see main()).

#include "adit/wire/dds_bus.hpp"
#include "adit/wire/presence_monitor.hpp"
#include "adit/wire/shutdown_signal.hpp"
#include "test_support.hpp"
#include "wire_test_util.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/socket.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace adit::wire {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr const char* kAgentFlag = "--adit-child-agent";
constexpr const char* kShmFlag = "--adit-child-shm";
constexpr const char* kNetnsFlag = "--adit-child-netns";

// A child process of this test; SIGKILLed and reaped on destruction if still running.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    const std::string exe = adit::test::self_executable().string();
    args.insert(args.begin(), exe);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      (void)wait();
    }
  }
  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const { ::kill(pid_, sig); }
  // Exit status as waitpid reports it.
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return status;
  }

 private:
  pid_t pid_{-1};
  bool reaped_{false};
};

ParticipantConfig config_for(int domain, const std::string& name,
                             std::chrono::milliseconds lease = 3000ms) {
  ParticipantConfig c;
  c.domain_id = domain;
  c.name = name;
  c.lease_duration = lease;
  return c;
}

bool wait_matched(const DdsBus& bus, std::string_view topic,
                  std::chrono::milliseconds limit = 10s) {
  const auto deadline = Clock::now() + limit;
  while (bus.matched_readers(topic) < 1) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(10ms);  // polling a status
  }
  return true;
}

// The agent child: announces itself, heartbeats at 10 Hz, answers assignments with progress
// and a result, commands and maps with acks, and sends maps under 8 MB back as its observed
// map through injected chunk loss and duplication. Stops cleanly on SIGTERM.
int run_agent(int domain, const std::string& robot, int lease_ms) {
  ShutdownSignal stop;
  BusOptions options;
  options.name = robot;
  options.map_chunk_bytes = 64 * 1024;
  options.map_retry_interval = 200ms;
  options.map_faults.drop_probability = 0.25;
  options.map_faults.duplicate_probability = 0.25;
  options.map_faults.seed = 5;
  DdsBus bus(config_for(domain, robot, std::chrono::milliseconds(lease_ms)), options);
  auto s1 = bus.subscribe_assignment([&](const core::Assignment& a) {
    if (a.robot_id != robot) return;
    (void)wait_matched(bus, "adit/task/progress", 2s);  // no reader: progress is not wanted
    for (std::uint64_t i = 0; i < 3; ++i) {
      auto p = test::sample_progress(robot, i);
      p.assignment_id = a.assignment_id;
      p.epoch = a.epoch;
      bus.publish(p);
    }
    auto r = test::sample_result(robot);
    r.assignment_id = a.assignment_id;
    r.epoch = a.epoch;
    r.task_id = a.task_id;
    bus.publish(r);
  });
  auto s2 = bus.subscribe_command([&](const core::Command& c) {
    if (c.robot_id != robot) return;
    (void)wait_matched(bus, "adit/robot/command_ack", 2s);
    core::CommandAck ack;
    ack.robot_id = robot;
    ack.command_id = c.command_id;
    ack.message = std::string(core::to_string(c.kind));
    bus.publish(ack);
  });
  auto s3 = bus.subscribe_map([&](const core::MapBlob& m) {
    (void)wait_matched(bus, "adit/robot/command_ack", 2s);
    core::CommandAck ack;
    ack.robot_id = robot;
    ack.message = "map " + m.map_id + " v" + std::to_string(m.version) + " " +
                  std::to_string(core::checksum64(m.bytes)) + " " + std::to_string(m.bytes.size());
    bus.publish(ack);
    if (m.bytes.size() < 8u * 1024 * 1024) {
      core::MapBlob back = m;
      back.map_id = core::observed_map_id({m.map_id, robot, "a-4"});
      bus.publish(back);
    }
  });
  bus.publish(test::sample_info(robot));
  double t = 0.0;
  while (!stop.wait_for(100ms)) bus.publish(test::sample_state(robot, t += 0.1));
  return 0;
}

// Every test gets a domain of its own, held until the process ends, so that tests run in
// one process (not only under ctest) never meet an earlier test's killed participants.
class MultiProcess : public ::testing::Test {
 protected:
  MultiProcess() : domain_(*held().emplace_back(std::make_unique<adit::test::DdsDomain>())) {}
  static std::vector<std::unique_ptr<adit::test::DdsDomain>>& held() {
    static std::vector<std::unique_ptr<adit::test::DdsDomain>> domains;
    return domains;
  }
  adit::test::DdsDomain& domain_;
};

TEST_F(MultiProcess, EveryTypeCrossesProcessesAndMapsTravelBothWays) {
  DdsBus server(config_for(domain_.id(), "server"));
  test::Inbox<core::RobotInfo> infos;
  test::Inbox<core::RobotState> states;
  test::Inbox<core::ProgressSample> progress;
  test::Inbox<core::TaskResult> results;
  test::Inbox<core::CommandAck> acks;
  test::Inbox<core::MapBlob> maps;
  auto s1 = server.subscribe_robot_info(infos.handler());
  auto s2 = server.subscribe_robot_state(states.handler());
  auto s3 = server.subscribe_progress(progress.handler());
  auto s4 = server.subscribe_task_result(results.handler());
  auto s5 = server.subscribe_command_ack(acks.handler());
  auto s6 = server.subscribe_observed_map(maps.handler());
  Child agent({kAgentFlag, std::to_string(domain_.id()), "r1", "3000"});
  ASSERT_GT(agent.pid(), 0);
  ASSERT_TRUE(infos.wait_count(1, 20s));
  EXPECT_EQ(infos.items()[0].sensors, "lidar:32x512 depth:80x50");

  server.publish(test::sample_assignment("r1", 4));
  ASSERT_TRUE(wait_matched(server, "adit/robot/command"));
  server.publish(test::sample_command("r1"));
  const auto map = test::make_map("mine", 3, 2 * 1024 * 1024 + 5);
  server.publish(map);

  ASSERT_TRUE(progress.wait_count(3, 20s));
  for (std::uint64_t i = 0; i < 3; ++i) {
    EXPECT_EQ(progress.items()[i].seq, i);
    EXPECT_EQ(progress.items()[i].assignment_id, "a-4");
    EXPECT_DOUBLE_EQ(progress.items()[i].utility, 0.71);
  }
  ASSERT_TRUE(results.wait_count(1, 20s));
  EXPECT_EQ(results.items()[0].epoch, 4u);
  EXPECT_EQ(results.items()[0].reason, "rockfall blocks the drift");
  ASSERT_TRUE(acks.wait_count(2, 20s));
  ASSERT_TRUE(states.wait_count(1, 20s));
  EXPECT_EQ(states.items()[0].assignment_id, "a-1");
  const std::string want_map_ack =
      "map mine v3 " + std::to_string(map.checksum) + " " + std::to_string(map.bytes.size());
  bool command_acked = false;
  bool map_acked = false;
  for (const auto& a : acks.items()) {
    command_acked |= a.command_id == 9 && a.message == "return_home";
    map_acked |= a.message == want_map_ack;
  }
  EXPECT_TRUE(command_acked);
  EXPECT_TRUE(map_acked);
  // The observed map came back through 25 % chunk loss and 25 % duplication, intact.
  ASSERT_TRUE(maps.wait_count(1, 30s));
  EXPECT_EQ(maps.items()[0].map_id, "mine/observed/r1/a-4");
  EXPECT_EQ(maps.items()[0].bytes, map.bytes);
  const auto st = server.stats();
  EXPECT_GT(st.map_requests_sent, 0u);
  EXPECT_GT(st.map_chunks_duplicate, 0u);
  agent.signal(SIGTERM);
  const int status = agent.wait();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

TEST_F(MultiProcess, LateJoinerGetsItsAssignmentAndA20MegabyteMapIntact) {
  DdsBus server(config_for(domain_.id(), "server"));
  test::Inbox<core::CommandAck> acks;
  test::Inbox<core::TaskResult> results;
  auto s1 = server.subscribe_command_ack(acks.handler());
  auto s2 = server.subscribe_task_result(results.handler());
  const auto map = test::make_map("mine", 8, 20 * 1024 * 1024);
  server.publish(test::sample_assignment("late", 2));
  server.publish(map);
  Child agent({kAgentFlag, std::to_string(domain_.id()), "late", "3000"});
  ASSERT_TRUE(results.wait_count(1, 30s));
  EXPECT_EQ(results.items()[0].assignment_id, "a-2");
  ASSERT_TRUE(acks.wait_count(1, 30s));
  EXPECT_EQ(acks.items()[0].message,
            "map mine v8 " + std::to_string(map.checksum) + " " + std::to_string(map.bytes.size()));
}

// Presence over real processes: the monitor's times relative to the signal (protocol
// bounds, generous slack; the heartbeat period is 100 ms).
struct PresenceRig {
  static constexpr auto kTimeout = 1500ms;
  DdsBus bus;
  PresenceMonitor monitor{{.timeout = kTimeout}};
  std::vector<Subscription> subs;
  explicit PresenceRig(int domain) : bus(config_for(domain, "server", 1000ms)) {
    subs = monitor.attach(bus);
  }
  // Polls until `robot`'s presence becomes `present` or `limit` passes.
  std::optional<PresenceStatus> wait_for(const std::string& robot, bool present,
                                         std::chrono::milliseconds limit) {
    const auto deadline = Clock::now() + limit;
    while (Clock::now() < deadline) {
      for (const auto& c : monitor.poll()) {
        if (c.robot_id == robot && c.present == present) return c;
      }
      std::this_thread::sleep_for(20ms);  // the poll period of a server loop
    }
    return std::nullopt;
  }
};

TEST_F(MultiProcess, AKilledAgentIsLostAfterTheTimeoutAndNotBefore) {
  PresenceRig rig(domain_.id());
  Child agent({kAgentFlag, std::to_string(domain_.id()), "k1", "1000"});
  ASSERT_TRUE(rig.wait_for("k1", true, 20s).has_value());
  agent.signal(SIGKILL);
  const auto killed = Clock::now();
  (void)agent.wait();
  const auto lost = rig.wait_for("k1", false, 10s);
  ASSERT_TRUE(lost.has_value()) << "never reported lost";
  const auto after = std::chrono::duration_cast<std::chrono::milliseconds>(lost->since - killed);
  EXPECT_GE(after, PresenceRig::kTimeout - 250ms) << "lost before the timeout";
  EXPECT_LE(after, PresenceRig::kTimeout + 1s) << "lost too late";
  EXPECT_GE(lost->since - lost->last_heard, PresenceRig::kTimeout);
  EXPECT_LE(lost->last_heard, killed);
}

TEST_F(MultiProcess, AnAgentPausedForLessThanTheTimeoutIsNotLost) {
  PresenceRig rig(domain_.id());
  Child agent({kAgentFlag, std::to_string(domain_.id()), "p1", "1000"});
  ASSERT_TRUE(rig.wait_for("p1", true, 20s).has_value());
  agent.signal(SIGSTOP);
  // Paused for 1 s < 1.5 s: polled throughout, never lost.
  EXPECT_FALSE(rig.wait_for("p1", false, 1000ms).has_value());
  agent.signal(SIGCONT);
  EXPECT_FALSE(rig.wait_for("p1", false, 2000ms).has_value());
  EXPECT_TRUE(rig.monitor.status("p1")->present);
  agent.signal(SIGTERM);
  const int status = agent.wait();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "clean exit on SIGTERM";
}

// The SHM child: a private /dev/shm (bind mount in its own mount namespace), a bus with the
// SHM transport, stops on SIGTERM.
int run_shm(int domain, const std::string& dir) {
  if (::unshare(CLONE_NEWNS) != 0 ||
      ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
      ::mount(dir.c_str(), "/dev/shm", nullptr, MS_BIND, nullptr) != 0) {
    return 77;
  }
  ShutdownSignal stop;
  auto config = config_for(domain, "shm");
  config.shared_memory = true;
  DdsBus bus(config);
  bus.publish(test::sample_info("shm"));
  stop.wait();
  return 0;
}

bool has_fastdds_files(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find("fastrtps") != std::string::npos) return true;
  }
  return false;
}

TEST_F(MultiProcess, SigtermDeletesTheParticipantAndItsSharedMemoryFiles) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for a private /dev/shm mount";
  adit::test::TempDir shm;
  Child child({kShmFlag, std::to_string(domain_.id()), shm.path().string()});
  const auto deadline = Clock::now() + 10s;
  while (!has_fastdds_files(shm.path()) && Clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);  // polling the folder for the files to appear
  }
  ASSERT_TRUE(has_fastdds_files(shm.path())) << "the SHM transport made no file";
  child.signal(SIGTERM);
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << status;
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "mount namespaces not available";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(shm.path())) {
    left.push_back(e.path().filename().string());
  }
  EXPECT_TRUE(left.empty()) << "left in /dev/shm: " << ::testing::PrintToString(left);
}

// The netns child: a private network namespace with lo and a veth pair; a DDS exchange on
// the local profile must leave the veth's tx counter unchanged (a default route points at
// the veth), while one datagram to the veth's subnet makes it grow (the probe sees traffic). Exit
// code: 0 ok, 77 not possible here, 1 traffic left loopback, 2 exchange failed, 3 probe blind. From
// /proc/net/dev, which follows this process's network namespace (/sys/class/net shows the namespace
// sysfs was mounted in).
std::uint64_t tx_packets(const char* dev) {
  std::ifstream in("/proc/net/dev");
  std::string line;
  const std::string prefix = std::string(dev) + ":";
  while (std::getline(in, line)) {
    const auto at = line.find(prefix);
    if (at == std::string::npos) continue;
    std::istringstream fields(line.substr(at + prefix.size()));
    std::uint64_t v = 0;
    for (int i = 0; i < 10; ++i) fields >> v;  // rx: 8 fields, then tx bytes, tx packets
    return v;
  }
  return 0;
}

int run_netns(int domain) {
  if (::unshare(CLONE_NEWNET) != 0) return 77;
  // IPv6 off so the kernel sends no neighbour/router solicitations of its own on the veth.
  if (std::system(
          "sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1 && "
          "ip link set lo up && ip link add adit-veth0 type veth peer name adit-veth1 && "
          "ip addr add 10.213.0.1/24 dev adit-veth0 && ip link set adit-veth0 up && "
          "ip link set adit-veth1 up && ip route add default dev adit-veth0") != 0) {
    return 77;
  }
  const auto before = tx_packets("adit-veth0");
  {
    DdsBus a(config_for(domain, "a"));
    DdsBus b(config_for(domain, "b"));
    test::Inbox<core::Assignment> got;
    auto sub = b.subscribe_assignment(got.handler());
    a.publish(test::sample_assignment("n1", 1));
    a.publish(test::make_map("m", 1, 3 * 1024 * 1024));
    test::Inbox<core::MapBlob> maps;
    auto sub2 = b.subscribe_map(maps.handler());
    if (!got.wait_count(1, 20s) || !maps.wait_count(1, 20s)) return 2;
  }
  const auto after = tx_packets("adit-veth0");
  std::printf("veth tx packets: before %llu after %llu\n", static_cast<unsigned long long>(before),
              static_cast<unsigned long long>(after));
  if (after != before) return 1;
  // The probe is not blind: one UDP datagram to a neighbour on the veth's subnet (inside
  // this private namespace, so nothing leaves the machine) makes the counter grow.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(9);
  ::inet_pton(AF_INET, "10.213.0.2", &to.sin_addr);
  const char byte = 0;
  (void)::sendto(fd, &byte, 1, 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  const auto deadline = Clock::now() + 5s;
  while (tx_packets("adit-veth0") == after && Clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);  // polling a counter
  }
  ::close(fd);
  return tx_packets("adit-veth0") > after ? 0 : 3;
}

TEST_F(MultiProcess, NothingLeavesLoopbackInAPrivateNetworkNamespaceWithAVeth) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for a network namespace";
  Child child({kNetnsFlag, std::to_string(domain_.id())});
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << status;
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "cannot create a network namespace or veth here";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: packets left loopback, 2: exchange failed, 3: blind";
}

}  // namespace
}  // namespace adit::wire

int main(int argc, char** argv) {
  try {
    if (argc == 5 && std::strcmp(argv[1], adit::wire::kAgentFlag) == 0) {
      return adit::wire::run_agent(std::stoi(argv[2]), argv[3], std::stoi(argv[4]));
    }
    if (argc == 4 && std::strcmp(argv[1], adit::wire::kShmFlag) == 0) {
      return adit::wire::run_shm(std::stoi(argv[2]), argv[3]);
    }
    if (argc == 3 && std::strcmp(argv[1], adit::wire::kNetnsFlag) == 0) {
      return adit::wire::run_netns(std::stoi(argv[2]));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child: %s\n", e.what());
    return 10;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
