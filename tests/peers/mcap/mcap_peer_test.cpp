// osprey's MCAP recordings read by an independent implementation, @mcap/core 2.2.2 (read.js):
// a run recorded as CSV and MCAP at once (record.format=both) is read with the indexed reader,
// and every topic, its message count, its schema and its first and last message must be the CSV
// log's; a copy cut in the middle of its last chunk is read by the stream reader up to the chunk
// before; a run killed with SIGKILL leaves a file the stream reader and `osprey log` read up to
// its last chunk. Needs Node.js and `scripts/osprey-dev deps` (npm ci here); skips only without node.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../../dds/child_process.hpp"
#include "../../support/cli.hpp"
#include "../../support/paths.hpp"
#include "osprey/core/recorder.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;
using osprey::test::run_cli;
using osprey::test::source_path;

namespace {

fs::path find_node() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir) / "node";
    if (!dir.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

/// A message's JSON fields in order, as the CSV row has them (null: NaN).
void flatten(const json& j, std::vector<double>& out) {
  if (j.is_object() || j.is_array()) {
    for (const auto& v : j) flatten(v, out);
  } else if (j.is_null()) {
    out.push_back(std::nan(""));
  } else if (j.is_boolean()) {
    out.push_back(j.get<bool>() ? 1.0 : 0.0);
  } else {
    out.push_back(j.get<double>());
  }
}

/// The CSV log's rows per topic (a topic with files of several shapes: all of them, in order).
std::map<std::string, std::vector<std::vector<double>>> csv_rows(const fs::path& log_dir) {
  std::map<std::string, std::vector<std::vector<double>>> rows;
  std::ifstream in(log_dir / "topics.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const std::string topic = line.substr(0, line.find(','));
    const fs::path file = log_dir / line.substr(line.rfind(',') + 1);
    auto& r = rows[topic];
    if (!fs::exists(file)) continue;
    for (auto& row : osprey::read_topic_log(file).rows) r.push_back(std::move(row));
  }
  return rows;
}

void expect_same_values(const std::vector<double>& csv, const json& message, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(message.at("logTime").get<std::string>(), std::to_string(static_cast<std::int64_t>(csv[0])));
  EXPECT_EQ(message.at("publishTime"), message.at("logTime"));
  std::vector<double> values;
  flatten(message.at("data"), values);
  ASSERT_EQ(values.size() + 1, csv.size()) << message.at("data").dump();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isnan(csv[i + 1])) {
      EXPECT_TRUE(std::isnan(values[i])) << "column " << i + 1;
    } else {
      EXPECT_EQ(values[i], csv[i + 1]) << "column " << i + 1;
    }
  }
}

class McapPeer : public ::testing::Test {
 protected:
  void SetUp() override {
    node_ = find_node();
    if (node_.empty()) GTEST_SKIP() << "node (Node.js) is not on PATH: the @mcap/core peer test needs it";
    peer_dir_ = source_path("tests/peers/mcap");
    ASSERT_TRUE(fs::exists(peer_dir_ / "node_modules/@mcap/core/package.json"))
        << "@mcap/core is not installed in " << peer_dir_ << ": run scripts/osprey-dev deps (npm ci there)";
  }

  /// `node read.js MODE FILE`: its JSON line.
  json read(const std::string& mode, const fs::path& file) {
    const auto r = osprey::test::run_shell(node_.string() + " " + (peer_dir_ / "read.js").string() + " " + mode + " " +
                                           file.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const auto brace = r.output.find('{');
    if (r.exit_code != 0 || brace == std::string::npos) return json();
    return json::parse(r.output.substr(brace));
  }

  /// demo_mock for `duration` s of sim time, recorded as CSV and MCAP.
  fs::path record_both(const std::string& duration, const std::string& compression) {
    const fs::path out = dir_.path() / ("run_" + compression);
    osprey::test::CommandResult r;
    osprey::test::run_graph_cli(
        "configs/graphs/demo_mock.yaml", out,
        "--duration " + duration + " --set record.format=both --set record.compression=" + compression, &r);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }

  /// The indexed reader sees every topic of the CSV log with its row count, a valid JSON schema
  /// and the same first and last values.
  void expect_like_csv(const json& read, const fs::path& out) {
    const auto rows = csv_rows(out / "log");
    ASSERT_TRUE(read.is_object());
    EXPECT_EQ(read["library"], "osprey");
    std::size_t total = 0;
    for (const auto& [topic, r] : rows) {
      if (r.empty()) continue;  // a topic that never published has no channel
      SCOPED_TRACE(topic);
      ASSERT_TRUE(read["topics"].contains(topic));
      const json& t = read["topics"][topic];
      EXPECT_EQ(t["count"].get<std::size_t>(), r.size());
      EXPECT_EQ(t["schemaEncoding"], "jsonschema");
      EXPECT_EQ(t["messageEncoding"], "json");
      EXPECT_TRUE(t["schemaValid"].get<bool>()) << t.dump();
      EXPECT_EQ(t["schema"].get<std::string>().rfind("osprey.msg.", 0), 0u);
      expect_same_values(r.front(), t["first"], "first message");
      expect_same_values(r.back(), t["last"], "last message");
      total += r.size();
    }
    EXPECT_EQ(read["messages"].get<std::size_t>(), total);
    EXPECT_EQ(read["topics"].size(), static_cast<std::size_t>(std::count_if(
                                         rows.begin(), rows.end(), [](const auto& e) { return !e.second.empty(); })));
  }

  fs::path node_, peer_dir_;
  osprey::test::TempDir dir_;
};

TEST_F(McapPeer, IndexedReaderReadsEveryTopicAsTheCsvLogHasIt) {
  const fs::path out = record_both("40", "zstd");
  const json r = read("indexed", out / "log.mcap");
  expect_like_csv(r, out);
  EXPECT_GE(r["chunks"].get<int>(), 3) << "40 s of demo_mock fill more than three 1 MiB chunks";
  EXPECT_EQ(r["statisticsMessages"].get<std::string>(), std::to_string(r["messages"].get<std::size_t>()));
  for (const json& c : r["chunkIndexes"]) EXPECT_EQ(c["compression"], "zstd");
  // The stream reader (CRCs checked) reads the same file to its end.
  const json s = read("stream", out / "log.mcap");
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_TRUE(s["error"].is_null()) << s["error"];
  EXPECT_EQ(s["messages"], r["messages"]);
}

TEST_F(McapPeer, Lz4AndUncompressedChunksReadTheSame) {
  for (const std::string compression : {"lz4", "none"}) {
    SCOPED_TRACE(compression);
    const fs::path out = record_both("10", compression);
    const json r = read("indexed", out / "log.mcap");
    expect_like_csv(r, out);
    for (const json& c : r["chunkIndexes"]) EXPECT_EQ(c["compression"], compression == "none" ? "" : compression);
  }
}

TEST_F(McapPeer, FileCutInItsLastChunkIsReadUpToTheChunkBefore) {
  const fs::path out = record_both("40", "zstd");
  const fs::path file = out / "log.mcap";
  const json indexed = read("indexed", file);
  const json whole = read("stream", file);
  ASSERT_TRUE(indexed.is_object() && whole.is_object());
  const json& chunks = indexed["chunkIndexes"];
  ASSERT_GE(chunks.size(), 3u);
  const json& per_chunk = whole["chunkMessages"];
  ASSERT_EQ(per_chunk.size(), chunks.size());
  const json& last = chunks.back();
  const std::uintmax_t cut =
      std::stoull(last["offset"].get<std::string>()) + std::stoull(last["length"].get<std::string>()) / 2;
  const fs::path short_file = dir_.path() / "cut.mcap";
  fs::copy_file(file, short_file);
  fs::resize_file(short_file, cut);
  const json s = read("stream", short_file);
  ASSERT_TRUE(s.is_object());
  EXPECT_FALSE(s["complete"].get<bool>());
  EXPECT_TRUE(s["error"].is_null()) << s["error"];
  EXPECT_EQ(s["messages"].get<std::size_t>(),
            whole["messages"].get<std::size_t>() - per_chunk.back().get<std::size_t>());
  EXPECT_EQ(s["topics"].size(), whole["topics"].size());
  // osprey's own reader agrees, and says it scanned.
  const auto info = run_cli("log info " + short_file.string());
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("summary: missing"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("messages: " + std::to_string(s["messages"].get<std::size_t>()) + " in " +
                             std::to_string(chunks.size() - 1) + " chunks"),
            std::string::npos)
      << info.output;
}

TEST_F(McapPeer, SigkilledRunLeavesAFileReadableToItsLastChunk) {
  const fs::path out = dir_.path() / "killed";
  osprey::test::ChildProcess child({OSPREY_CLI, "run", source_path("configs/graphs/demo_mock.yaml").string(), "--out",
                                    out.string(), "--duration", "600", "--real-time", "--set", "record.format=mcap"},
                                   {}, out.string() + ".txt");
  ASSERT_TRUE(child.started());
  // A chunk is written once its first message has waited a second (RecorderOptions::mcap_chunk_period):
  // the file grows past its header and schemas when the first is on disk.
  const fs::path file = out / "log.mcap";
  std::uintmax_t first_size = 0;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  std::error_code ec;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::uintmax_t size = fs::exists(file) ? fs::file_size(file, ec) : 0;
    if (first_size == 0 && size > 0) first_size = size;
    if (first_size > 0 && size > first_size + 2000) break;
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(1500ms);  // another chunk or two
  child.signal(SIGKILL);
  ASSERT_TRUE(child.wait(5000ms).has_value());
  const json s = read("stream", file);
  ASSERT_TRUE(s.is_object());
  EXPECT_FALSE(s["complete"].get<bool>());
  EXPECT_TRUE(s["error"].is_null()) << s["error"];
  EXPECT_GE(s["chunkMessages"].size(), 1u);
  EXPECT_GT(s["messages"].get<std::size_t>(), 100u);
  EXPECT_GE(s["topics"].size(), 5u);
  const auto info = run_cli("log info " + file.string());
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("summary: missing"), std::string::npos) << info.output;
  const auto converted = run_cli("log convert " + file.string() + " " + (dir_.path() / "csv").string());
  EXPECT_EQ(converted.exit_code, 0) << converted.output;
  EXPECT_TRUE(fs::exists(dir_.path() / "csv" / "topics.csv"));
}

}  // namespace
