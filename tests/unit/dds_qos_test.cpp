// Connection QoS: YAML -> QosSpec -> dds_qos_t and back, and a writer/reader QoS mismatch is
// reported through Cyclone's offered/requested incompatible QoS status, on both sides.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "../dds/dds_test_support.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/dds/entities.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/dds/qos_spec.hpp"
#include "osprey/messages/state.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;
using dds::QosSpec;

Value yaml(const std::string& text) { return parse_yaml_scalar(text, "test.yaml"); }

std::string error_of(const std::string& text) {
  try {
    dds::parse_qos(yaml(text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DdsQos, DefaultsAreReliableKeepLastOneVolatileInfinite) {
  const QosSpec q = dds::parse_qos(Value());
  EXPECT_EQ(q.reliability, QosSpec::Reliability::kReliable);
  EXPECT_EQ(q.history_depth, 1);
  EXPECT_EQ(q.durability, QosSpec::Durability::kVolatile);
  EXPECT_FALSE(q.deadline_s);
  EXPECT_FALSE(q.lifespan_s);
  EXPECT_EQ(dds::to_string(q), "reliable, keep_last 1, volatile, deadline inf, lifespan inf");
}

TEST(DdsQos, ParsesEveryPolicy) {
  const QosSpec q = dds::parse_qos(
      yaml("{reliability: best_effort, history: 5, deadline: 0.05, lifespan: 2, durability: transient_local}"));
  EXPECT_EQ(q.reliability, QosSpec::Reliability::kBestEffort);
  EXPECT_EQ(q.history_depth, 5);
  EXPECT_EQ(q.durability, QosSpec::Durability::kTransientLocal);
  EXPECT_DOUBLE_EQ(*q.deadline_s, 0.05);
  EXPECT_DOUBLE_EQ(*q.lifespan_s, 2.0);
  EXPECT_EQ(dds::parse_qos(yaml("{history: all}")).history_depth, 0);
  QosSpec defaults;
  defaults.history_depth = 10;
  EXPECT_EQ(dds::parse_qos(yaml("{reliability: reliable}"), defaults).history_depth, 10);
}

TEST(DdsQos, RejectsBadInputWithLocationAndSuggestion) {
  EXPECT_NE(error_of("{reliabilty: reliable}").find("unknown key 'reliabilty' in 'qos' (did you mean 'reliability'?)"),
            std::string::npos);
  EXPECT_NE(error_of("{reliability: relaible}").find("(did you mean 'reliable'?)"), std::string::npos);
  EXPECT_NE(error_of("{history: 0}").find("'history' must be a depth in [1, 100000] or 'all'"), std::string::npos);
  EXPECT_NE(error_of("{deadline: -1}").find("'deadline' must be a positive number of seconds"), std::string::npos);
  EXPECT_NE(error_of("{lifespan: .inf}").find("'lifespan' must be a positive number"), std::string::npos);
  EXPECT_NE(error_of("{durability: persistent}").find("expected one of 'volatile', 'transient_local'"),
            std::string::npos);
  EXPECT_NE(error_of("[reliable]").find("'qos' must be a map"), std::string::npos);
  EXPECT_NE(error_of("{history: all}x").find("test.yaml"), std::string::npos);
}

TEST(DdsQos, SpecSurvivesDdsQosAndBack) {
  QosSpec q;
  q.reliability = QosSpec::Reliability::kBestEffort;
  q.history_depth = 7;
  q.deadline_s = 0.25;
  q.lifespan_s = 3.0;
  q.durability = QosSpec::Durability::kTransientLocal;
  const dds::Qos qos(q);
  EXPECT_EQ(dds::to_qos_spec(qos.get()), q);
  const dds::Qos copy = qos;
  EXPECT_EQ(dds::to_qos_spec(copy.get()), q);
  EXPECT_EQ(dds::to_qos_spec(dds::Qos(QosSpec{}).get()), QosSpec{});
}

/// Collects incompatible-QoS reports from Cyclone's listener thread.
struct Reports {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::string> messages;
  dds::IncompatibleQosHandler handler() {
    return [this](const std::string& m) {
      std::lock_guard lock(mutex);
      messages.push_back(m);
      changed.notify_all();
    };
  }
  bool wait_for(std::size_t n) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, 5s, [&] { return messages.size() >= n; });
  }
  std::string first() {
    std::lock_guard lock(mutex);
    return messages.empty() ? "" : messages.front();
  }
};

void expect_mismatch(const QosSpec& offered, const QosSpec& requested, const std::string& policy) {
  SCOPED_TRACE(policy);
  const dds::Participant writer_side(test::kDomainQos);
  const dds::Participant reader_side(test::kDomainQos);
  const std::string topic = test::unique_topic("mismatch_" + policy);
  Reports writer_reports, reader_reports;
  dds::MessageWriter writer(writer_side, topic, msg::MultibodyState::kTypeName, offered, writer_reports.handler());
  dds::MessageReader reader(reader_side, topic, msg::MultibodyState::kTypeName, requested, reader_reports.handler());
  ASSERT_TRUE(reader_reports.wait_for(1));
  ASSERT_TRUE(writer_reports.wait_for(1));
  EXPECT_NE(reader_reports.first().find("QoS mismatch on topic '" + topic + "'"), std::string::npos)
      << reader_reports.first();
  EXPECT_NE(reader_reports.first().find("(" + policy + ";"), std::string::npos) << reader_reports.first();
  EXPECT_NE(writer_reports.first().find("(" + policy + ";"), std::string::npos) << writer_reports.first();
  EXPECT_EQ(reader.reader().incompatible_qos_count(), 1u);
  EXPECT_EQ(writer.writer().incompatible_qos_count(), 1u);
  EXPECT_EQ(writer.writer().matched_readers(), 0u);
  EXPECT_EQ(reader.reader().matched_writers(), 0u);
}

TEST(DdsQos, ReliabilityMismatchIsReportedOnBothSides) {
  QosSpec best_effort;
  best_effort.reliability = QosSpec::Reliability::kBestEffort;
  expect_mismatch(best_effort, QosSpec{}, "reliability");
}

TEST(DdsQos, DeadlineMismatchIsReported) {
  QosSpec offered, requested;
  offered.deadline_s = 1.0;
  requested.deadline_s = 0.1;  // the writer promises less often than the reader needs
  expect_mismatch(offered, requested, "deadline");
}

TEST(DdsQos, DurabilityMismatchIsReported) {
  QosSpec requested;
  requested.durability = QosSpec::Durability::kTransientLocal;
  expect_mismatch(QosSpec{}, requested, "durability");
}

TEST(DdsQos, CompatibleQosMatchesWithoutReports) {
  const dds::Participant participant(test::kDomainQos);
  const std::string topic = test::unique_topic("compatible");
  Reports reports;
  QosSpec offered, requested;
  offered.deadline_s = 0.1;
  requested.deadline_s = 1.0;
  requested.reliability = QosSpec::Reliability::kBestEffort;  // a reliable writer serves best-effort readers
  dds::MessageWriter writer(participant, topic, msg::MultibodyState::kTypeName, offered, reports.handler());
  dds::MessageReader reader(participant, topic, msg::MultibodyState::kTypeName, requested, reports.handler());
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  EXPECT_EQ(writer.writer().incompatible_qos_count(), 0u);
  EXPECT_EQ(reader.reader().incompatible_qos_count(), 0u);
  EXPECT_TRUE(reports.messages.empty());
}

}  // namespace
}  // namespace osprey
