// Two processes on the loopback config: this test and `osprey dds-echo` (round trips), `osprey
// topics` and `osprey echo` against a writer in this process.
#include <gtest/gtest.h>

#include <chrono>

#include "../dds/child_process.hpp"
#include "../dds/dds_test_support.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

TEST(DdsLoopback, StateRoundTripsThroughAnotherProcess) {
  const std::string ping = test::unique_topic("ping");
  const std::string pong = test::unique_topic("pong");
  test::ChildProcess echo({OSPREY_CLI, "dds-echo", "--domain", std::to_string(test::kDomainIntegration), "--in", ping,
                           "--out", pong, "--type", "osprey.msg.MultibodyState", "--idle-timeout", "20"},
                          {"CYCLONEDDS_URI=<CycloneDDS><Domain><Bogus/></Domain></CycloneDDS>"});
  ASSERT_TRUE(echo.started());
  ASSERT_EQ(echo.read_line(10s).value_or(""), "ready");
  const dds::Participant participant(test::kDomainIntegration);
  dds::MessageWriter writer(participant, ping, msg::MultibodyState::kTypeName, dds::QosSpec{});
  dds::MessageReader reader(participant, pong, msg::MultibodyState::kTypeName, dds::QosSpec{});
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 10s));
  ASSERT_TRUE(reader.reader().wait_for_writers(1, 10s));
  for (int i = 0; i < 50; ++i) {
    msg::MultibodyState m;
    m.stamp = 1000 + i;
    m.x = Eigen::VectorXd::LinSpaced(17, 0.0, i);
    writer.write(&m);
    std::shared_ptr<const msg::MultibodyState> back;
    const auto until = std::chrono::steady_clock::now() + 5s;
    while (!back && std::chrono::steady_clock::now() < until) {
      reader.wait(100ms);
      reader.take(
          [&](std::shared_ptr<const void> p) { back = std::static_pointer_cast<const msg::MultibodyState>(p); });
    }
    ASSERT_NE(back, nullptr) << "round trip " << i;
    EXPECT_EQ(test::fields_text(*back), test::fields_text(m));
  }
  EXPECT_EQ(echo.stop(), 0);
}

TEST(DdsLoopback, TopicsAndEchoSeeAnotherProcessesWriter) {
  const dds::Participant participant(test::kDomainIntegration);
  const std::string topic = test::unique_topic("pose");
  dds::QosSpec qos;
  qos.deadline_s = 0.5;
  dds::MessageWriter writer(participant, topic, msg::Pose::kTypeName, qos);

  const std::string domain = std::to_string(test::kDomainIntegration);
  const std::string prefix = topic.substr(0, topic.rfind('/'));
  test::ChildProcess topics({OSPREY_CLI, "topics", "--domain", domain, "--wait", "1.5", "--prefix", prefix});
  const std::string listing = topics.read_all(20s);
  EXPECT_EQ(topics.wait(5s).value_or(-1), 0);
  EXPECT_NE(listing.find(topic + "\n  type: osprey.msg.Pose\n  writers: 1 (reliable, keep_last 1, volatile, deadline "
                                 "0.5 s, lifespan inf)\n  readers: 0"),
            std::string::npos)
      << listing;

  test::ChildProcess echo({OSPREY_CLI, "echo", topic, "--domain", domain, "--count", "2"});
  // Publish until the echo process has printed two samples.
  std::vector<std::string> lines;
  msg::Pose p;
  for (int i = 0; i < 200 && lines.size() < 2; ++i) {
    p.stamp = 7;
    p.position = {1.0, 2.0, 3.0};
    writer.write(&p);
    if (auto line = echo.read_line(50ms)) lines.push_back(*line);
  }
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], R"({"stamp":7,"position":[1,2,3],"orientation":[1,0,0,0]})");
  EXPECT_EQ(echo.wait(10s).value_or(-1), 0);
}

TEST(DdsLoopback, EchoOfAnUnknownTopicFailsWithAMessage) {
  test::ChildProcess echo({OSPREY_CLI, "echo", test::unique_topic("nobody"), "--domain",
                           std::to_string(test::kDomainIntegration), "--wait", "0.5"},
                          {}, testing::TempDir() + "/osprey_dds_echo_err.txt");
  EXPECT_EQ(echo.wait(20s).value_or(-1), 2);
}

}  // namespace
}  // namespace osprey
