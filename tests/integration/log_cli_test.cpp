// `osprey log info` and `osprey log convert` (docs/recording.md): a run's MCAP file converts to the
// run's own CSV log byte for byte, a CSV log folder to MCAP and back the same, and input that is not
// a log (not an MCAP file, cut in its header, a directory, a FIFO, a folder without topics.csv)
// exits 2 naming it.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "../support/cli.hpp"
#include "osprey/core/recorder.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace fs = std::filesystem;

/// Every file topics.csv lists, and topics.csv itself, are the same in both folders.
void expect_same_csv_logs(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(read_file(a / "topics.csv"), read_file(b / "topics.csv"));
  std::ifstream in(a / "topics.csv");
  std::string line;
  std::getline(in, line);
  int files = 0;
  while (std::getline(in, line)) {
    const std::string file = line.substr(line.rfind(',') + 1);
    if (!fs::exists(a / file)) continue;
    EXPECT_EQ(read_file(a / file), read_file(b / file)) << file;
    ++files;
  }
  EXPECT_GE(files, 5);
}

TEST(LogCli, ConvertKeepsEveryValueAndStampBothWays) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  CommandResult r;
  run_graph_cli("configs/graphs/demo_mock.yaml", out, "--set record.format=both --set record.compression=lz4", &r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The run's MCAP file is its CSV log.
  auto c = run_cli("log convert " + (out / "log.mcap").string() + " " + (dir.path() / "from_mcap").string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  expect_same_csv_logs(out / "log", dir.path() / "from_mcap");
  // CSV -> MCAP -> CSV.
  c = run_cli("log convert " + (out / "log").string() + " " + (dir.path() / "again.mcap").string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  c = run_cli("log convert " + (dir.path() / "again.mcap").string() + " " + (dir.path() / "back").string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  expect_same_csv_logs(out / "log", dir.path() / "back");
  // info: the topics with their counts, schema names, times and chunks, from the summary.
  const auto info = run_cli("log info " + (out / "log.mcap").string());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("summary: present"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("compression: lz4"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("duration: 4.99"), std::string::npos) << info.output;
  const std::size_t rows = read_topic_log(out / "log" / "plant.sensor.csv").rows.size();
  EXPECT_NE(info.output.find("plant.sensor"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("osprey.msg.Vector  " + std::to_string(rows) + " messages"), std::string::npos)
      << info.output;
}

TEST(LogCli, InputThatIsNotALogExitsTwoNamingIt) {
  TempDir dir;
  const fs::path text = dir.path() / "notes.mcap";
  { std::ofstream(text) << "stamp,a\n1,2\n"; }
  const fs::path cut = dir.path() / "cut.mcap";
  { std::ofstream(cut, std::ios::binary) << std::string("\x89MCAP0\r\n\x01\x10", 10); }
  const fs::path fifo = dir.path() / "fifo.mcap";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_directories(dir.path() / "empty");
  const struct {
    std::string args, fragment;
  } cases[] = {
      {"log info " + text.string(), "is not an MCAP file"},
      {"log info " + cut.string(), "is not an MCAP file"},
      {"log info " + dir.path().string(), "is a directory, not an MCAP file"},
      {"log info " + fifo.string(), "is a FIFO, not an MCAP file"},
      {"log info " + (dir.path() / "missing.mcap").string(), "does not exist"},
      {"log convert " + fifo.string() + " " + (dir.path() / "x").string(), "is a FIFO"},
      {"log convert " + text.string() + " " + (dir.path() / "y").string(), "is not an MCAP file"},
      {"log convert " + (dir.path() / "empty").string() + " " + (dir.path() / "z.mcap").string(),
       "is not a CSV log folder (it has no topics.csv)"},
      {"log convert " + (dir.path() / "empty").string() + " " + (dir.path() / "z.mcap").string() +
           " --compression gzip",
       "--compression must be zstd, lz4 or none"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const CommandResult r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace osprey::test
