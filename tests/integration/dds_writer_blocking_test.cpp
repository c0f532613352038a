// Writers never block (docs/dds.md, "Writers never block"): a reliable writer of
// 18.5 kB references keeps writing at once, every time, while its reader (an `osprey dds-echo`
// process) is stopped (SIGSTOP: it neither reads nor acknowledges) and after it is killed (its
// participant lingers until its lease expires). Before, a keep-all writer's unacknowledged data
// passed Cyclone's 30 kB initial watermark within two references and each write then blocked
// 100 ms and failed with a timeout.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "../dds/child_process.hpp"
#include "../dds/dds_test_support.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/state.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

msg::ReferenceTrajectory reference() {
  msg::ReferenceTrajectory r;
  r.nx = 17;
  r.nu = 6;
  r.dt = 0.02;
  r.states = Eigen::VectorXd::LinSpaced(17 * 101, 0.0, 1.0);
  r.controls = Eigen::VectorXd::Constant(6 * 100, 4e4);
  return r;
}

/// Each write's duration [ms], sorted, and how many failed (a write that fails is counted by the
/// bridge and the next one replaces it; what must not happen is a write that waits).
struct Writes {
  std::vector<double> ms;
  int failures = 0;
  double p99() const { return ms[ms.size() * 99 / 100]; }
  double slowest() const { return ms.back(); }
};

Writes write_many(const dds::MessageWriter& writer, int n) {
  msg::ReferenceTrajectory r = reference();
  Writes w;
  for (int i = 0; i < n; ++i) {
    ++r.sequence;
    const auto t0 = Clock::now();
    try {
      writer.write(&r);
    } catch (const std::exception&) {
      ++w.failures;
    }
    w.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    std::this_thread::sleep_for(1ms);
  }
  std::sort(w.ms.begin(), w.ms.end());
  return w;
}

/// A writer of `history` (0: keep all) and an `osprey dds-echo` reading it; the echo is stopped
/// (SIGSTOP), then killed, while the writer goes on. Every write returns at once.
void expect_writes_never_wait(std::int32_t history, const std::string& name) {
  const std::string ping = test::unique_topic(name + "_ping"), pong = test::unique_topic(name + "_pong");
  test::ChildProcess echo({OSPREY_CLI, "dds-echo", "--domain", std::to_string(test::kDomainIntegration), "--in", ping,
                           "--out", pong, "--type", std::string(msg::ReferenceTrajectory::kTypeName), "--history",
                           std::to_string(history), "--idle-timeout", "30"});
  ASSERT_EQ(echo.read_line(10s).value_or(""), "ready");
  const dds::Participant participant(test::kDomainIntegration);
  dds::QosSpec qos;  // reliable
  qos.history_depth = history;
  const dds::MessageWriter writer(participant, ping, msg::ReferenceTrajectory::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 10s));
  EXPECT_EQ(write_many(writer, 20).failures, 0);  // a reader that reads

  echo.signal(SIGSTOP);  // reads nothing, acknowledges nothing
  const Writes stopped = write_many(writer, 150);
  EXPECT_LT(stopped.p99(), 5.0) << "p99 of a write to a stopped reader [ms]";
  EXPECT_LT(stopped.slowest(), 50.0) << "slowest write to a stopped reader [ms]";
  EXPECT_EQ(writer.writer().matched_readers(), 1u);  // still matched: the writer kept its unacked samples

  echo.signal(SIGKILL);  // gone; its participant stays until its lease expires
  echo.signal(SIGCONT);
  echo.wait(5s);
  const Writes vanished = write_many(writer, 150);
  EXPECT_LT(vanished.p99(), 5.0) << "p99 of a write to a vanished reader [ms]";
  EXPECT_LT(vanished.slowest(), 50.0) << "slowest write to a vanished reader [ms]";
  if (history > 0) {
    EXPECT_EQ(stopped.failures + vanished.failures, 0) << "a keep-last writer never fails";
  }
  testing::Test::RecordProperty(name + "_failures", std::to_string(stopped.failures + vanished.failures));
}

// The control path's QoS (connections default to reliable keep-last).
TEST(DdsWriterBlocking, AKeepLastWriterNeverWaitsForAStoppedOrVanishedReader) { expect_writes_never_wait(8, "last"); }

// `history: all`, and the throughput benchmark's writers: before, every write here blocked 100 ms
// and failed once two references were unacknowledged (BM_DdsThroughput's `dds_write: Timeout`).
TEST(DdsWriterBlocking, AKeepAllWriterNeverWaitsForAStoppedOrVanishedReader) { expect_writes_never_wait(0, "all"); }

}  // namespace
}  // namespace osprey
