// The recorder (osprey/core/recorder.hpp): a header that always matches its rows (the real-time
// race of issue 13: a port's first message arrives after the recorder opened, and empty before
// its inputs), whole lines only, write errors reported once with the file and the errno text, and
// the log reader's handling of a last line the kernel cut.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "../support/paths.hpp"
#include "osprey/core/log_file.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/port.hpp"
#include "osprey/value.hpp"

namespace osprey {
namespace {

namespace fs = std::filesystem;

struct Owner : PortOwner {};

/// Writes only when the test says so: no timer flush in between.
RecorderOptions manual_flush() {
  RecorderOptions o;
  o.flush_period = std::chrono::hours(1);
  o.sync_period = std::chrono::milliseconds(0);
  return o;
}

msg::Vector vector_at(Time stamp, std::vector<double> data) { return msg::Vector{stamp, std::move(data)}; }

TEST(Recorder, HeaderWaitsForTheFirstMessage) {
  test::TempDir dir;
  Owner owner;
  OutputPort<msg::Vector> out(owner, "command");
  Recorder recorder(dir.path(), manual_flush());
  recorder.add(out, "controller.command");
  recorder.flush();  // the writer ran before any message: it must not decide the header
  EXPECT_EQ(test::read_file(dir.path() / "controller.command.csv"), "");
  out.publish(vector_at(10, {1, 2, 3}));
  recorder.flush();
  out.publish(vector_at(20, {4, 5, 6}));
  EXPECT_TRUE(recorder.close().complete());
  EXPECT_EQ(test::read_file(dir.path() / "controller.command.csv"), "stamp,data.0,data.1,data.2\n10,1,2,3\n20,4,5,6\n");
  EXPECT_EQ(test::read_file(dir.path() / "topics.csv"),
            "topic,type,file\ncontroller.command,osprey.msg.Vector,controller.command.csv\n");
}

TEST(Recorder, EmptyFirstMessagesWidenTheHeaderBeforeItIsWritten) {
  // mock_controller publishes an empty command until both inputs arrived; in real time its
  // first steps can come before them. The header was "stamp" and the rows had 3 values.
  test::TempDir dir;
  Owner owner;
  OutputPort<msg::Vector> out(owner, "command");
  Recorder recorder(dir.path(), manual_flush());
  recorder.add(out, "controller.command");
  out.publish(vector_at(0, {}));
  out.publish(vector_at(4, {}));
  out.publish(vector_at(8, {1, 2, 3}));
  recorder.flush();
  out.publish(vector_at(12, {}));  // after the header is on disk: empty cells
  const RecorderStatus s = recorder.close();
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.rows_written, 4u);
  EXPECT_EQ(test::read_file(dir.path() / "controller.command.csv"),
            "stamp,data.0,data.1,data.2\n0,,,\n4,,,\n8,1,2,3\n12,,,\n");
  const TopicLog log = read_topic_log(dir.path() / "controller.command.csv");
  ASSERT_EQ(log.rows.size(), 4u);
  EXPECT_TRUE(std::isnan(log.rows[0][1]));
  EXPECT_EQ(log.rows[2][3], 3.0);
}

TEST(Recorder, EveryShapeGetsAFileOfItsOwnWhateverTheWriterDid) {
  // A plan of another horizon: other columns. Where its rows go depends only on the messages, not
  // on when the writer ran (sim-time logs stay byte-identical), and none is lost.
  for (const bool flush_between : {false, true}) {
    SCOPED_TRACE(flush_between ? "flushed between" : "one flush");
    test::TempDir dir;
    Owner owner;
    OutputPort<msg::Vector> out(owner, "out");
    std::vector<std::string> notices;
    RecorderOptions o = manual_flush();
    o.on_notice = [&](const std::string& m) { notices.push_back(m); };
    Recorder recorder(dir.path(), o);
    recorder.add(out, "a.out");
    out.publish(vector_at(1, {1}));
    if (flush_between) recorder.flush();
    out.publish(vector_at(2, {1, 2}));
    out.publish(vector_at(3, {5}));
    if (flush_between) recorder.flush();
    out.publish(vector_at(4, {3, 4}));
    out.publish(vector_at(5, {}));  // fewer values of the same field: empty cells
    const RecorderStatus s = recorder.close();
    EXPECT_TRUE(s.complete());
    EXPECT_EQ(s.rows_written, 5u);
    EXPECT_EQ(test::read_file(dir.path() / "a.out.csv"), "stamp,data.0\n1,1\n3,5\n");
    EXPECT_EQ(test::read_file(dir.path() / "a.out.1.csv"), "stamp,data.0,data.1\n2,1,2\n4,3,4\n5,,\n");
    EXPECT_EQ(test::read_file(dir.path() / "topics.csv"),
              "topic,type,file\na.out,osprey.msg.Vector,a.out.csv\na.out,osprey.msg.Vector,a.out.1.csv\n");
    ASSERT_EQ(notices.size(), 1u);
    EXPECT_NE(notices[0].find("topic 'a.out': a message at t = 2e-09 s has 3 columns, not 2"), std::string::npos)
        << notices[0];
    EXPECT_NE(notices[0].find("a.out.1.csv"), std::string::npos) << notices[0];
  }
}

TEST(Recorder, StampOnlyRowsWaitForTheHeaderWhateverTheWriterDid) {
  test::TempDir dir;
  Owner owner;
  OutputPort<msg::Vector> out(owner, "out");
  Recorder recorder(dir.path(), manual_flush());
  recorder.add(out, "c.command");
  out.publish(vector_at(1, {}));
  recorder.flush();  // the writer must not fix the header at "stamp"
  out.publish(vector_at(2, {7, 8}));
  EXPECT_TRUE(recorder.close().complete());
  EXPECT_EQ(test::read_file(dir.path() / "c.command.csv"), "stamp,data.0,data.1\n1,,\n2,7,8\n");
  EXPECT_FALSE(fs::exists(dir.path() / "c.command.1.csv"));
}

TEST(Recorder, AFileThatCannotBeWrittenIsReportedOnceAndTheOthersGoOn) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full (every write fails with ENOSPC) here";
  test::TempDir dir;
  fs::create_symlink("/dev/full", dir.path() / "full.out.csv");
  Owner owner;
  OutputPort<msg::Vector> full(owner, "full"), fine(owner, "fine");
  std::vector<std::string> reported;
  RecorderOptions o = manual_flush();
  o.on_write_error = [&](const std::string& m) { reported.push_back(m); };
  Recorder recorder(dir.path(), o);
  recorder.add(full, "full.out");
  recorder.add(fine, "fine.out");
  for (Time t = 0; t < 5; ++t) {
    full.publish(vector_at(t, {1.0}));
    fine.publish(vector_at(t, {2.0}));
    recorder.flush();
  }
  const RecorderStatus s = recorder.close();
  ASSERT_EQ(reported.size(), 1u);
  EXPECT_NE(reported[0].find("full.out.csv"), std::string::npos) << reported[0];
  EXPECT_NE(reported[0].find("No space left on device"), std::string::npos) << reported[0];
  EXPECT_EQ(s.errors, reported);
  EXPECT_EQ(s.rows_write_failed, 5u);
  EXPECT_EQ(s.rows_written, 5u);
  EXPECT_EQ(read_topic_log(dir.path() / "fine.out.csv").rows.size(), 5u);
}

TEST(Recorder, AFullBufferDropsAndCountsRows) {
  test::TempDir dir;
  Owner owner;
  OutputPort<msg::Vector> out(owner, "out");
  RecorderOptions o = manual_flush();
  o.max_buffer_bytes = 64;  // "<stamp>,<value>\n" is 4-5 bytes here: about 14 rows
  o.flush_bytes = 1 << 20;
  Recorder recorder(dir.path(), o);
  recorder.add(out, "a.out");
  for (Time t = 0; t < 100; ++t) out.publish(vector_at(t, {1.0}));
  const RecorderStatus s = recorder.close();
  EXPECT_GT(s.rows_buffer_full, 0u);
  EXPECT_EQ(s.rows_written + s.rows_buffer_full, 100u);
  EXPECT_EQ(read_topic_log(dir.path() / "a.out.csv").rows.size(), s.rows_written);
}

TEST(Recorder, AnUncreatableFolderIsReportedAndNothingIsRecorded) {
  test::TempDir dir;
  std::ofstream(dir.path() / "file") << "x";
  Owner owner;
  OutputPort<msg::Vector> out(owner, "out");
  std::vector<std::string> reported;
  RecorderOptions o = manual_flush();
  o.on_write_error = [&](const std::string& m) { reported.push_back(m); };
  Recorder recorder(dir.path() / "file" / "log", o);  // a folder below a regular file
  recorder.add(out, "a.out");
  out.publish(vector_at(1, {1.0}));
  const RecorderStatus s = recorder.close();
  ASSERT_EQ(reported.size(), 1u);
  EXPECT_NE(reported[0].find("cannot create the log folder"), std::string::npos) << reported[0];
  EXPECT_EQ(s.rows_write_failed, 1u);
}

TEST(LogFile, AFailedAppendLeavesTheFileAtItsLastCompleteAppend) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  LogFile f;
  ASSERT_TRUE(f.open("/dev/full"));
  EXPECT_FALSE(f.append("1,2\n"));
  EXPECT_NE(f.error().find("cannot write '/dev/full': No space left on device"), std::string::npos) << f.error();
  EXPECT_FALSE(f.append("3,4\n"));  // stays failed, same message
  EXPECT_NE(f.error().find("cannot write '/dev/full'"), std::string::npos);
  EXPECT_FALSE(f.close());
}

TEST(TopicLogReader, ALastLineWithoutItsNewlineIsNotARow) {
  test::TempDir dir;
  const fs::path file = dir.write("a.csv", "stamp,x,y\n1,2,3\n4,5");
  const TopicLog log = read_topic_log(file);
  ASSERT_EQ(log.rows.size(), 1u);
  EXPECT_EQ(log.rows[0][2], 3.0);
  // A complete line of the wrong width is still refused, naming the file and line.
  const fs::path bad = dir.write("b.csv", "stamp,x,y\n1,2,3\n4,5\n");
  try {
    read_topic_log(bad);
    FAIL() << "accepted a row of 2 cells under a header of 3";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.csv:3: expected 3 columns, got 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace osprey
