// A bad peer on the domain: a second, raw Fast DDS participant (the generated IDL types and
// a plain DataWriter, bypassing adit's publish checks; the same localhost-only profile and
// per-topic QoS as the bus) writes samples no valid record produces, then the genuine one.
// The receiving side keeps running, its state is unchanged by the bad sample, the rejection
// is counted, and the genuine sample that follows is accepted: for each topic on a DdsBus,
// for the real Dispatcher on a DdsBus, and for the real adit-dispatch and adit-agent
// processes. Two live agents claiming one robot id are detected, a restarted one is not.

#include "adit/server/dispatcher.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/wire/dds_bus.hpp"
#include "adit/wire/dds_qos.hpp"
#include "adit_msg.h"
#include "adit_msgPubSubTypes.h"
#include "test_support.hpp"
#include "wire_test_util.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <gtest/gtest.h>

#include <signal.h>

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adit::wire {
namespace {

namespace fdds = eprosima::fastdds::dds;
using dds::Topic;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using namespace std::chrono_literals;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr auto kWait = 20s;

ParticipantConfig config_for(int domain, const std::string& name) {
  ParticipantConfig c;
  c.domain_id = domain;
  c.name = name;
  return c;
}

// Waits (host time, bounded) until `pred` holds, checking every 10 ms.
bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout = kWait) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

// A raw participant: writers and readers of the generated types on the bus's topics, with
// the bus's QoS, and nothing of adit's conversion or validation in between.
class RawPeer {
 public:
  explicit RawPeer(int domain) : config_(config_for(domain, "bad-peer")) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(domain, dds::participant_qos(config_));
    if (participant_ == nullptr) throw std::runtime_error("create_participant failed");
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw std::runtime_error("create_publisher/create_subscriber failed");
    }
  }
  ~RawPeer() {
    (void)participant_->delete_contained_entities();
    (void)fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  RawPeer(const RawPeer&) = delete;
  RawPeer& operator=(const RawPeer&) = delete;

  template <class PubSubType>
  fdds::DataWriter* writer(Topic t) {
    auto* w = publisher_->create_datawriter(topic<PubSubType>(t), dds::writer_qos(t, config_));
    if (w == nullptr) throw std::runtime_error("create_datawriter failed");
    return w;
  }
  template <class PubSubType>
  fdds::DataReader* reader(Topic t) {
    auto* r = subscriber_->create_datareader(topic<PubSubType>(t), dds::reader_qos(t));
    if (r == nullptr) throw std::runtime_error("create_datareader failed");
    return r;
  }

 private:
  template <class PubSubType>
  fdds::Topic* topic(Topic t) {
    fdds::TypeSupport type(new PubSubType());
    type->auto_fill_type_object(false);  // as the bus (dds_bus.cpp: no XTypes on the wire)
    type->auto_fill_type_information(false);
    if (participant_->find_type(type.get_type_name()).empty() &&
        type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("register_type failed");
    }
    const std::string name(dds::topic_name(t));
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    auto* created = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (created == nullptr) throw std::runtime_error("create_topic failed");
    topics_[name] = created;
    return created;
  }

  ParticipantConfig config_;
  fdds::DomainParticipant* participant_{nullptr};
  fdds::Publisher* publisher_{nullptr};
  fdds::Subscriber* subscriber_{nullptr};
  std::map<std::string, fdds::Topic*> topics_;
};

// Waits until `w` matched at least `n` readers.
bool matched(fdds::DataWriter* w, int n = 1) {
  return eventually([&] {
    fdds::PublicationMatchedStatus st;
    return w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
           st.current_count >= n;
  });
}

// Writes `sample` and, for a reliable writer, waits until every matched reader has it.
template <class Msg>
void write(fdds::DataWriter* w, Msg sample) {
  ASSERT_TRUE(w->write(&sample));
  if (w->get_qos().reliability().kind == fdds::RELIABLE_RELIABILITY_QOS) {
    ASSERT_EQ(w->wait_for_acknowledgments({10, 0}), ReturnCode_t::RETCODE_OK);
  }
}

msg::Vec3 vec(double x, double y, double z) {
  msg::Vec3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

msg::Progress progress(const std::string& assignment, std::uint64_t epoch, std::uint64_t seq) {
  msg::Progress m;
  m.robot_id("r1");
  m.assignment_id(assignment);
  m.epoch(epoch);
  m.seq(seq);
  m.stamp_s(10.0 + static_cast<double>(seq));
  m.pose().position(vec(1, 2, 3));
  m.pose().yaw(0.5);
  m.phase(msg::PHASE_INSPECTING);
  m.gamma_s(0.25);
  m.viewing_distance(2.0);
  m.viewing_distance_error(0.5);
  m.utility(0.7);
  m.views_planned(50);
  return m;
}

// The bad progress of the tester: NaN stamp and position, infinite yaw.
msg::Progress non_finite(msg::Progress m) {
  m.stamp_s(kNan);
  m.pose().position(vec(kNan, 0, 0));
  m.pose().yaw(kInf);
  return m;
}

// --- every topic on a DdsBus -----------------------------------------------------------

class BadPeer : public ::testing::Test {
 protected:
  adit::test::DdsDomain domain_;
};

// A bad sample then a good one on one topic; the receiver's counter of that topic counts
// the bad one and its handler sees only the good one.
template <class PubSubType, class Core, class Msg>
void bad_then_good(Bus& bus, RawPeer& peer, Topic topic,
                   Subscription (Bus::*subscribe)(Handler<Core>), Msg bad, Msg good,
                   std::uint64_t RejectedSamples::*counter) {
  test::Inbox<Core> inbox;
  Subscription sub = (bus.*subscribe)(inbox.handler());
  const BusStats before = bus.stats();
  fdds::DataWriter* w = peer.writer<PubSubType>(topic);
  ASSERT_TRUE(matched(w)) << dds::topic_name(topic);
  // Best effort (robot state) may lose either sample: repeat the pair until the good one was
  // handled and the bad one counted.
  const auto rejected = [&] { return bus.stats().rejected.*counter > before.rejected.*counter; };
  ASSERT_TRUE(inbox.wait_repeating([&](const auto& items) { return !items.empty() && rejected(); },
                                   [&] {
                                     write(w, bad);
                                     write(w, good);
                                   }))
      << dds::topic_name(topic);
  const BusStats after = bus.stats();
  EXPECT_EQ(after.rejected.total() - before.rejected.total(),
            after.rejected.*counter - before.rejected.*counter)
      << "only this topic's counter moved";
  EXPECT_EQ(after.handler_errors, 0U);
}

TEST_F(BadPeer, EachTopicRejectsABadSampleCountsItAndAcceptsTheGoodOneAfter) {
  DdsBus bus(config_for(domain_.id(), "receiver"));
  RawPeer peer(domain_.id());

  {  // RobotInfo: a NaN speed limit.
    msg::RobotInfo good;
    good.robot_id("r1");
    good.limits().kind(msg::PLATFORM_GROUND);
    good.limits().camera_z_min(0.3);
    good.limits().camera_z_max(1.2);
    good.limits().max_speed(1.0);
    good.limits().max_accel(1.0);
    good.limits().max_yaw_rate(1.0);
    good.limits().radius(0.4);
    good.limits().height(0.7);
    msg::RobotInfo bad = good;
    bad.robot_id("r0");  // latched per robot id: its own instance
    bad.limits().max_speed(kNan);
    bad_then_good<msg::RobotInfoPubSubType, core::RobotInfo>(bus, peer, Topic::kRobotInfo,
                                                             &Bus::subscribe_robot_info, bad, good,
                                                             &RejectedSamples::robot_info);
  }
  {  // RobotState: a battery of 2.
    msg::RobotState good;
    good.robot_id("r1");
    good.stamp_s(1.0);
    good.battery(0.5);
    msg::RobotState bad = good;
    bad.battery(2.0);
    bad_then_good<msg::RobotStatePubSubType, core::RobotState>(bus, peer, Topic::kRobotState,
                                                               &Bus::subscribe_robot_state, bad,
                                                               good, &RejectedSamples::robot_state);
  }
  {  // Assignment: epoch 2^63 (beyond core::kMaxCounter).
    msg::Assignment good;
    good.robot_id("r1");
    good.assignment_id("a-1");
    good.epoch(1);
    good.camera().alpha_deg(60);
    good.camera().beta_deg(40);
    good.camera().d_view(2);
    good.camera().gamma_h(0.5);
    good.camera().gamma_v(0.5);
    msg::Assignment bad = good;
    bad.robot_id("r0");
    bad.epoch(std::uint64_t{1} << 63);
    bad_then_good<msg::AssignmentPubSubType, core::Assignment>(bus, peer, Topic::kAssignment,
                                                               &Bus::subscribe_assignment, bad,
                                                               good, &RejectedSamples::assignment);
  }
  {  // Progress: NaN stamp and position, infinite yaw.
    const msg::Progress good = progress("a-1", 1, 0);
    bad_then_good<msg::ProgressPubSubType, core::ProgressSample>(
        bus, peer, Topic::kProgress, &Bus::subscribe_progress, non_finite(good), good,
        &RejectedSamples::progress);
  }
  {  // TaskResult: an adaptive share of 2.
    msg::TaskResult good;
    good.robot_id("r1");
    good.assignment_id("a-1");
    good.epoch(1);
    msg::TaskResult bad = good;
    bad.assignment_id("a-0");
    bad.adaptive_share(2.0);
    bad_then_good<msg::TaskResultPubSubType, core::TaskResult>(bus, peer, Topic::kTaskResult,
                                                               &Bus::subscribe_task_result, bad,
                                                               good, &RejectedSamples::task_result);
  }
  {  // Command: no robot id.
    msg::Command good;
    good.robot_id("r1");
    good.command_id(1);
    msg::Command bad = good;
    bad.robot_id("");
    bad_then_good<msg::CommandPubSubType, core::Command>(
        bus, peer, Topic::kCommand, &Bus::subscribe_command, bad, good, &RejectedSamples::command);
  }
  {  // CommandAck: a command id beyond core::kMaxCounter.
    msg::CommandAck good;
    good.robot_id("r1");
    good.command_id(1);
    msg::CommandAck bad = good;
    bad.command_id(~std::uint64_t{0});
    bad_then_good<msg::CommandAckPubSubType, core::CommandAck>(bus, peer, Topic::kCommandAck,
                                                               &Bus::subscribe_command_ack, bad,
                                                               good, &RejectedSamples::command_ack);
  }
  const BusStats s = bus.stats();
  EXPECT_EQ(s.rejected.total(), s.rejected.robot_info + s.rejected.robot_state +
                                    s.rejected.assignment + s.rejected.progress +
                                    s.rejected.task_result + s.rejected.command +
                                    s.rejected.command_ack);
  EXPECT_NE(describe_rejections(s).find("progress "), std::string::npos) << describe_rejections(s);
  EXPECT_EQ(s.handler_errors, 0U);
}

// --- the real Dispatcher on a DdsBus ----------------------------------------------------

core::Assignment dispatcher_assignment() {
  core::Assignment a = test::sample_assignment("r1", 1);
  a.assignment_id = "a-1";
  return a;
}

TEST_F(BadPeer, DispatcherDropsAProgressSeqFarAheadAndKeepsTheRealOne) {
  DdsBus bus(config_for(domain_.id(), "dispatch"));
  server::Dispatcher dispatcher(bus);
  dispatcher.assign(dispatcher_assignment());
  RawPeer peer(domain_.id());
  fdds::DataWriter* w = peer.writer<msg::ProgressPubSubType>(Topic::kProgress);
  ASSERT_TRUE(matched(w));

  write(w, progress("a-1", 1, std::uint64_t{1} << 62));  // made adit-dispatch die of bad_alloc
  write(w, progress("a-1", 1, 0));
  ASSERT_TRUE(eventually([&] { return dispatcher.record("a-1").progress.count(0) == 1; }));
  auto r = dispatcher.record("a-1");
  EXPECT_EQ(r.progress.size(), 1U) << "no entry for the seq far ahead";
  EXPECT_EQ(r.seq_jumps, 1U);
  auto check = dispatcher.check("a-1");
  EXPECT_EQ(check.seq_jumps, 1U);
  EXPECT_EQ(check.missing, 0U);
  EXPECT_TRUE(check.missing_ranges.empty());

  // The farthest jump accepted: a million seqs missing, listed as one range.
  write(w, progress("a-1", 1, server::kMaxSeqJump));
  write(w, progress("a-1", 1, 2 * server::kMaxSeqJump + 1));  // too far past the new highest
  write(w, progress("a-1", 1, 1));
  ASSERT_TRUE(eventually([&] { return dispatcher.record("a-1").progress.count(1) == 1; }));
  check = dispatcher.check("a-1");
  EXPECT_EQ(check.received, 3U);
  EXPECT_EQ(check.seq_jumps, 2U);
  EXPECT_EQ(check.missing, server::kMaxSeqJump - 2);
  ASSERT_EQ(check.missing_ranges.size(), 1U);
  EXPECT_EQ(check.missing_ranges[0].first, 2U);
  EXPECT_EQ(check.missing_ranges[0].last, server::kMaxSeqJump - 1);
  EXPECT_EQ(bus.stats().rejected.progress, 0U) << "a far seq is valid on the wire";
}

TEST_F(BadPeer, DispatcherIgnoresANonFiniteProgressAndStoresTheRealOneWithItsSeq) {
  DdsBus bus(config_for(domain_.id(), "dispatch"));
  server::Dispatcher dispatcher(bus);
  dispatcher.assign(dispatcher_assignment());
  RawPeer peer(domain_.id());
  fdds::DataWriter* w = peer.writer<msg::ProgressPubSubType>(Topic::kProgress);
  ASSERT_TRUE(matched(w));

  write(w, non_finite(progress("a-1", 1, 0)));
  EXPECT_TRUE(eventually([&] { return bus.stats().rejected.progress == 1; }));
  EXPECT_TRUE(dispatcher.record("a-1").progress.empty()) << "nothing stored for it";
  write(w, progress("a-1", 1, 0));
  ASSERT_TRUE(eventually([&] { return dispatcher.record("a-1").progress.count(0) == 1; }));
  const auto r = dispatcher.record("a-1");
  EXPECT_EQ(r.duplicates, 0U) << "the real sample is not taken for a duplicate";
  EXPECT_DOUBLE_EQ(r.progress.at(0).stamp_s, 10.0);
  EXPECT_DOUBLE_EQ(r.progress.at(0).pose.yaw, 0.5);
  EXPECT_EQ(bus.stats().rejected.progress, 1U);
}

// --- two live agents claiming one robot id ----------------------------------------------

TEST_F(BadPeer, TwoLiveWritersOfOneRobotIdAreReportedOnceARestartIsNot) {
  DdsBus observer(config_for(domain_.id(), "observer"));
  test::Inbox<LivelinessEvent> events;
  const Subscription sub = observer.subscribe_liveliness(events.handler());
  const auto duplicates = [](const std::vector<LivelinessEvent>& v) {
    std::size_t n = 0;
    for (const auto& e : v) n += e.duplicate ? 1 : 0;
    return n;
  };
  test::Inbox<core::RobotState> states;
  const Subscription state_sub = observer.subscribe_robot_state(states.handler());
  const auto states_of = [&](double stamp) {
    return [stamp](const std::vector<core::RobotState>& v) {
      for (const auto& s : v) {
        if (s.stamp_s == stamp) return true;
      }
      return false;
    };
  };

  {  // An agent that stops, then its restart under the same id: no duplicate.
    auto first = std::make_unique<DdsBus>(config_for(domain_.id(), "first"));
    ASSERT_TRUE(states.wait_repeating(states_of(1.0),
                                      [&] { first->publish(test::sample_state("r1", 1.0)); }));
    first.reset();
    DdsBus restarted(config_for(domain_.id(), "restarted"));
    ASSERT_TRUE(states.wait_repeating(states_of(2.0),
                                      [&] { restarted.publish(test::sample_state("r1", 2.0)); }));
    for (int i = 0; i < 5; ++i) restarted.publish(test::sample_state("r1", 3.0));
    ASSERT_TRUE(states.wait(states_of(3.0)));
    EXPECT_EQ(duplicates(events.items()), 0U);
    EXPECT_EQ(observer.stats().duplicate_robot_ids, 0U);
  }

  // Two live ones, both sending: reported once, with the id.
  DdsBus a(config_for(domain_.id(), "agent-a"));
  DdsBus b(config_for(domain_.id(), "agent-b"));
  ASSERT_TRUE(events.wait_repeating([&](const auto& v) { return duplicates(v) >= 1; },
                                    [&] {
                                      a.publish(test::sample_state("r2", 4.0));
                                      b.publish(test::sample_state("r2", 4.0));
                                    }));
  for (int i = 0; i < 10; ++i) {
    a.publish(test::sample_state("r2", 5.0));
    b.publish(test::sample_state("r2", 5.0));
  }
  ASSERT_TRUE(states.wait(states_of(5.0)));
  const auto items = events.items();
  EXPECT_EQ(duplicates(items), 1U) << "once per pair of writers";
  for (const auto& e : items) {
    if (e.duplicate) {
      EXPECT_EQ(e.robot_id, "r2");
    }
  }
  EXPECT_EQ(observer.stats().duplicate_robot_ids, 1U);
}

// --- the real adit-dispatch and adit-agent processes ------------------------------------

using adit::test::slurp;
using adit::test::spawn;
using adit::test::stop_process;
using adit::test::wait_exit;

// The tester's run: before the server assigns, a bad peer sends the agent an assignment
// with epoch 2^63 (rejected by the wire) and one the agent refuses (no view pose) with epoch
// 1000; neither may raise the agent's epoch, so the real assignment (epoch 1) that follows
// runs to completion. During the run the peer sends adit-dispatch a progress sample with
// seq 2^62 (it died of std::bad_alloc) and a non-finite one: it keeps running, every real
// sample is accounted for, and both processes print what they rejected at exit.
TEST_F(BadPeer, TheRealAgentAndDispatcherSurviveBadSamplesAndCompleteTheRealTask) {
  adit::test::TempDir dir;
  auto scenario = sim::generate_scenario("nominal", 1);
  sim::write_scenario(scenario, dir / "nominal");
  const std::string robot = scenario.robots.front().name;
  const std::string id = scenario.name + "-" + scenario.tasks.front().name + "-" + robot;
  const std::string dom = std::to_string(domain_.id());

  RawPeer peer(domain_.id());
  fdds::DataWriter* assignments = peer.writer<msg::AssignmentPubSubType>(Topic::kAssignment);
  const pid_t agent = spawn(
      {ADIT_AGENT_EXE, "--scenario", (dir / "nominal").string(), "--domain", dom, "--speed", "25"},
      dir / "agent.log");
  ASSERT_GT(agent, 0);
  ASSERT_TRUE(matched(assignments)) << slurp(dir / "agent.log");
  msg::Assignment bad;
  bad.robot_id(robot);
  bad.assignment_id("bogus-epoch");
  bad.epoch(std::uint64_t{1} << 63);
  bad.map_id(scenario.name);
  bad.map_version(1);
  bad.camera().alpha_deg(60);
  bad.camera().beta_deg(40);
  bad.camera().d_view(2);
  bad.camera().gamma_h(0.5);
  bad.camera().gamma_v(0.5);
  bad.deviation_threshold(0.5);
  bad.horizon(8);
  write(assignments, bad);
  msg::Assignment refused = bad;
  refused.assignment_id("bogus-plan");
  refused.epoch(1000);
  write(assignments, refused);

  // The server's assignment reaches the peer too: then its record exists.
  fdds::DataReader* seen = peer.reader<msg::AssignmentPubSubType>(Topic::kAssignment);
  fdds::DataWriter* progress_writer = peer.writer<msg::ProgressPubSubType>(Topic::kProgress);
  const pid_t dispatch =
      spawn({ADIT_DISPATCH_EXE, "run", "--scenario", (dir / "nominal").string(), "--domain", dom,
             "--out", (dir / "out").string(), "--label", "run", "--timeout", "100"},
            dir / "dispatch.log");
  ASSERT_GT(dispatch, 0);
  bool assigned = false;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!assigned && std::chrono::steady_clock::now() < deadline) {
    msg::Assignment a;
    fdds::SampleInfo info;
    if (!seen->wait_for_unread_message({0, 100000000})) continue;
    while (seen->take_next_sample(&a, &info) == ReturnCode_t::RETCODE_OK) {
      assigned = assigned || (info.valid_data && a.assignment_id() == id && a.epoch() == 1);
    }
  }
  ASSERT_TRUE(assigned) << slurp(dir / "dispatch.log");
  ASSERT_TRUE(matched(progress_writer));
  msg::Progress far = progress(id, 1, std::uint64_t{1} << 62);
  far.robot_id(robot);
  write(progress_writer, far);
  msg::Progress nan = non_finite(progress(id, 1, 1));
  nan.robot_id(robot);
  write(progress_writer, nan);

  const int dispatch_status = wait_exit(dispatch, 120s);
  if (dispatch_status < 0) kill(dispatch, SIGKILL), (void)wait_exit(dispatch, 5s);
  const int agent_status = stop_process(agent);
  const std::string log = slurp(dir / "dispatch.log");
  const std::string agent_log = slurp(dir / "agent.log");
  EXPECT_EQ(dispatch_status, 0) << log << agent_log;
  EXPECT_EQ(agent_status, 0) << agent_log;
  EXPECT_NE(log.find("| completed"), std::string::npos) << log;
  EXPECT_NE(log.find("0 missing, 0 duplicates, 1 seq jumps"), std::string::npos) << log;
  EXPECT_NE(log.find("rejected received samples: 1 (progress 1)"), std::string::npos) << log;
  EXPECT_NE(agent_log.find("rejected received samples: 1 (assignment 1)"), std::string::npos)
      << agent_log;
  // The real samples, seq 0.. without gaps, with finite stamps.
  std::ifstream csv(dir / "out" / "run.csv");
  std::string line;
  std::getline(csv, line);
  std::uint64_t expected = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(std::stoull(line.substr(0, line.find(','))), expected) << line;
    const std::string stamp = line.substr(line.find(',') + 1);
    EXPECT_TRUE(std::isfinite(std::stod(stamp))) << line;
    ++expected;
  }
  EXPECT_GT(expected, 100U);
}

// Two agents started with one robot id: the one that sees the other's states while sending its
// own stops with a clear error (exit 1). Once it is gone the other may already hold the id
// alone (it saw both writers live only if the first one sent again after its own first
// state), so it either stops the same way or keeps running, the id's only holder.
TEST_F(BadPeer, TwoAgentsWithOneRobotIdAreDetectedAndOneStopsWithAClearError) {
  adit::test::TempDir dir;
  auto scenario = sim::generate_scenario("nominal", 1);
  sim::write_scenario(scenario, dir / "nominal");
  const std::string dom = std::to_string(domain_.id());
  const std::vector<std::string> args{ADIT_AGENT_EXE, "--scenario", (dir / "nominal").string(),
                                      "--domain",     dom,          "--robot-id",
                                      "twin"};
  const std::array<pid_t, 2> pids{spawn(args, dir / "one.log"), spawn(args, dir / "two.log")};
  ASSERT_GT(pids[0], 0);
  ASSERT_GT(pids[1], 0);
  std::array<int, 2> status{-1, -1};
  // Until one stops (bounded), then a while for the other to notice too.
  for (int waited = 0; waited < 120 && status[0] < 0 && status[1] < 0; ++waited) {
    for (std::size_t i = 0; i < 2; ++i) status[i] = wait_exit(pids[i], 250ms);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (status[i] < 0) status[i] = wait_exit(pids[i], 10s);
    if (status[i] < 0) status[i] = stop_process(pids[i]);
  }
  const std::array<std::string, 2> logs{slurp(dir / "one.log"), slurp(dir / "two.log")};
  const std::string error = "another live agent announces robot id 'twin'";
  int stopped = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    if (status[i] == 1) {
      ++stopped;
      EXPECT_NE(logs[i].find(error), std::string::npos) << logs[i];
    } else {
      EXPECT_EQ(status[i], 0) << logs[i];  // the one left: stopped by the test's SIGTERM
    }
  }
  EXPECT_GE(stopped, 1) << logs[0] << logs[1];
}

}  // namespace
}  // namespace adit::wire
