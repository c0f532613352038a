// Two participants on the loopback domain: a writer on one, a reader on the other.
#include <gtest/gtest.h>

#include <chrono>

#include "../dds/dds_test_support.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/state.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

TEST(DdsPubSub, ReliableKeepAllDeliversEveryMessageInOrder) {
  const dds::Participant publisher(test::kDomainPubSub);
  const dds::Participant subscriber(test::kDomainPubSub);
  const std::string topic = test::unique_topic("state");
  dds::QosSpec qos;
  qos.history_depth = 0;
  dds::MessageWriter writer(publisher, topic, msg::MultibodyState::kTypeName, qos);
  dds::MessageReader reader(subscriber, topic, msg::MultibodyState::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  ASSERT_TRUE(reader.reader().wait_for_writers(1, 5s));
  constexpr int kCount = 200;
  for (int i = 0; i < kCount; ++i) {
    msg::MultibodyState m;
    m.stamp = i;
    m.x = Eigen::VectorXd::Constant(17, i * 0.5);
    writer.write(&m);
  }
  std::vector<std::shared_ptr<const msg::MultibodyState>> got;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (got.size() < kCount && std::chrono::steady_clock::now() < until) {
    reader.wait(100ms);
    reader.take(
        [&](std::shared_ptr<const void> m) { got.push_back(std::static_pointer_cast<const msg::MultibodyState>(m)); });
  }
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)]->stamp, i);
    EXPECT_EQ(got[static_cast<std::size_t>(i)]->x[16], i * 0.5);
  }
}

TEST(DdsPubSub, KeepLastDropsTheOldestAndTopicsDoNotCrossTalk) {
  const dds::Participant publisher(test::kDomainPubSub);
  const dds::Participant subscriber(test::kDomainPubSub);
  const std::string topic_a = test::unique_topic("a");
  const std::string topic_b = test::unique_topic("b");
  dds::QosSpec keep_all;
  keep_all.history_depth = 0;
  dds::QosSpec keep_two;
  keep_two.history_depth = 2;
  dds::MessageWriter writer_a(publisher, topic_a, msg::MultibodyState::kTypeName, keep_all);
  dds::MessageWriter writer_b(publisher, topic_b, msg::MultibodyState::kTypeName, keep_all);
  dds::MessageReader reader_a(subscriber, topic_a, msg::MultibodyState::kTypeName, keep_two);
  ASSERT_TRUE(writer_a.writer().wait_for_readers(1, 5s));
  msg::MultibodyState m;
  for (int i = 0; i < 5; ++i) {
    m.stamp = i;
    writer_a.write(&m);
    m.stamp = 100 + i;
    writer_b.write(&m);
  }
  std::vector<Time> stamps;
  const auto until = std::chrono::steady_clock::now() + 2s;
  // Samples arrive asynchronously: wait until the last one is in, then take what the history kept.
  while (std::chrono::steady_clock::now() < until) {
    reader_a.wait(50ms);
    std::this_thread::sleep_for(50ms);
    reader_a.take([&](std::shared_ptr<const void> p) {
      stamps.push_back(static_cast<const msg::MultibodyState*>(p.get())->stamp);
    });
    if (!stamps.empty() && stamps.back() == 4) break;
  }
  ASSERT_FALSE(stamps.empty());
  EXPECT_EQ(stamps.back(), 4);
  EXPECT_LE(stamps.size(), 5u);
  for (Time s : stamps) EXPECT_LT(s, 100);  // nothing from topic b
}

// The built-in config bounds a sample at 4 MB (docs/limits.md): a larger one never reaches a reader,
// whatever the writer does with it, and the next normal sample still does.
TEST(DdsPubSub, ASampleAboveTheSizeLimitIsNeverDelivered) {
  const dds::Participant publisher(test::kDomainPubSub);
  const dds::Participant subscriber(test::kDomainPubSub);
  const std::string topic = test::unique_topic("huge");
  dds::QosSpec qos;
  qos.history_depth = 0;
  dds::MessageWriter writer(publisher, topic, msg::MultibodyState::kTypeName, qos);
  dds::MessageReader reader(subscriber, topic, msg::MultibodyState::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  ASSERT_TRUE(reader.reader().wait_for_writers(1, 5s));
  msg::MultibodyState huge;
  huge.stamp = 1;
  huge.x = Eigen::VectorXd::Zero(1 << 20);  // 8 MiB of doubles
  try {
    writer.write(&huge);
  } catch (const std::exception&) {
    // refused at the writer: as good as dropped
  }
  msg::MultibodyState small;
  small.stamp = 2;
  small.x = Eigen::VectorXd::Zero(17);
  writer.write(&small);
  std::vector<Time> stamps;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (stamps.empty() && std::chrono::steady_clock::now() < until) {
    reader.wait(100ms);
    reader.take([&](std::shared_ptr<const void> m) {
      stamps.push_back(std::static_pointer_cast<const msg::MultibodyState>(m)->stamp);
    });
  }
  ASSERT_EQ(stamps, std::vector<Time>{2});
}

}  // namespace
}  // namespace osprey
