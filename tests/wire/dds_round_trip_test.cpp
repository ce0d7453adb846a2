// Two processes over Fast DDS on loopback with the generated types: the child publishes a
// RobotInfo, the parent receives it intact. Proves the codegen, the localhost-only profile
// and the per-test domain together.

#include "adit/wire/dds_qos.hpp"
#include "adit_msg.h"
#include "adit_msgPubSubTypes.h"
#include "test_support.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <gtest/gtest.h>

#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr const char* kChildFlag = "--adit-child-publish";

// Owns a participant with one topic; deletes everything on destruction.
struct Endpoint {
  fdds::DomainParticipant* participant{nullptr};
  fdds::Topic* topic{nullptr};
  fdds::TypeSupport type{new adit::msg::RobotInfoPubSubType()};

  explicit Endpoint(int domain) {
    adit::wire::ParticipantConfig cfg;
    cfg.domain_id = domain;
    cfg.name = "round-trip";
    participant = fdds::DomainParticipantFactory::get_instance()->create_participant(
        domain, adit::wire::dds::participant_qos(cfg));
    if (participant == nullptr) throw std::runtime_error("create_participant failed");
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("register_type failed");
    }
    topic =
        participant->create_topic("adit/robot/info", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw std::runtime_error("create_topic failed");
  }
  ~Endpoint() {
    if (participant != nullptr) {
      participant->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    }
  }
};

int run_child(int domain) {
  Endpoint ep(domain);
  auto* pub = ep.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  auto* writer = pub == nullptr ? nullptr : pub->create_datawriter(ep.topic, wq);
  if (writer == nullptr) return 2;
  adit::msg::RobotInfo info;
  info.robot_id("spot-7 \"quoted\" ünicode");
  info.limits().kind(adit::msg::PLATFORM_AERIAL);
  info.limits().max_speed(1.25);
  info.sensors("lidar:32x512 depth:80x50");
  info.software_version("0.1.0");
  if (!writer->write(&info)) return 3;
  // Stay until the reader has acknowledged the sample (bounded).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    fdds::PublicationMatchedStatus st;
    if (writer->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
        st.current_count > 0 &&
        writer->wait_for_acknowledgments({1, 0}) == ReturnCode_t::RETCODE_OK) {
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 4;
}

TEST(DdsRoundTrip, RobotInfoCrossesProcessesOnLoopback) {
  adit::test::DdsDomain domain;
  Endpoint ep(domain.id());
  auto* sub = ep.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(sub, nullptr);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  auto* reader = sub->create_datareader(ep.topic, rq);
  ASSERT_NE(reader, nullptr);

  const std::string exe = adit::test::self_executable().string();
  const std::string dom = std::to_string(domain.id());
  char* argv[] = {const_cast<char*>(exe.c_str()), const_cast<char*>(kChildFlag),
                  const_cast<char*>(dom.c_str()), nullptr};
  pid_t child = -1;
  ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv, environ), 0);

  fdds::WaitSet ws;
  ws.attach_condition(reader->get_statuscondition());
  reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  adit::msg::RobotInfo got;
  fdds::SampleInfo si;
  bool received = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!received && std::chrono::steady_clock::now() < deadline) {
    fdds::ConditionSeq active;
    ws.wait(active, eprosima::fastrtps::Duration_t(0, 200000000));
    while (reader->take_next_sample(&got, &si) == ReturnCode_t::RETCODE_OK) {
      if (si.valid_data) received = true;
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(received) << "no RobotInfo within 20 s";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  EXPECT_EQ(got.robot_id(), "spot-7 \"quoted\" ünicode");
  EXPECT_EQ(got.limits().kind(), adit::msg::PLATFORM_AERIAL);
  EXPECT_DOUBLE_EQ(got.limits().max_speed(), 1.25);
  EXPECT_EQ(got.sensors(), "lidar:32x512 depth:80x50");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], kChildFlag) == 0) {
    try {
      return run_child(std::stoi(argv[2]));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      return 1;
    }
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
