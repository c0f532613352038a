// MCAP recordings (osprey/mcap/): rows as JSON and back byte for byte, schemas from the field
// lists, the writer and reader round trip for every compression (summary and scan agree), a file
// cut short read up to its last complete chunk, input that is not an MCAP file refused with its
// name, and the recorder writing MCAP beside byte-identical CSV.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/paths.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/mcap/json_rows.hpp"
#include "osprey/mcap/mcap.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/port.hpp"
#include "osprey/value.hpp"

namespace osprey {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

std::string to_json(const mcap::RowLayout& layout, std::string_view row, std::int64_t* stamp = nullptr) {
  std::string out;
  std::int64_t s = 0;
  EXPECT_TRUE(layout.append_json(row, out, s)) << row;
  if (stamp) *stamp = s;
  return out;
}

TEST(McapRows, NestedArraysTextAndNonFiniteNumbers) {
  const std::string header = "stamp,a,v.0,v.1,pose.p.0,pose.p.1,name,m.0";
  const mcap::RowLayout layout(header, "5,1,2,3,4,5,\"x\",6");
  std::int64_t stamp = 0;
  EXPECT_EQ(to_json(layout, "17,0.5,1e-05,-0,nan,inf,\"say \"\"hi\"\"\",-inf", &stamp),
            R"({"a":0.5,"v":[1e-05,-0],"pose":{"p":[null,1e999]},"name":"say \"hi\"","m":[-1e999]})");
  EXPECT_EQ(stamp, 17);
  // Fewer cells (a shape with fewer values of the same fields) and empty cells are null.
  EXPECT_EQ(to_json(layout, "1,2,,3"), R"({"a":2,"v":[null,3],"pose":{"p":[null,null]},"name":null,"m":[null]})");
  std::string bad;
  EXPECT_FALSE(layout.append_json("x,1", bad, stamp));
  // The schema parses and names every field.
  const auto schema = ordered_json::parse(layout.schema("test.T"));
  EXPECT_EQ(schema["title"], "test.T");
  EXPECT_EQ(schema["type"], "object");
  EXPECT_EQ(schema["properties"]["v"]["type"], "array");
  EXPECT_EQ(schema["properties"]["pose"]["properties"]["p"]["type"], "array");
  EXPECT_EQ(schema["properties"]["name"]["type"], "string");
}

TEST(McapRows, JsonBackToTheSameCsvBytes) {
  const std::string header = "stamp,a,v.0,v.1,pose.p.0,name";
  const mcap::RowLayout layout(header, "0,1,2,3,4,\"x\"");
  for (const std::string row : {"3,0.1,2.5e+20,-3,4,\"a,b\"", "4,1,2,3,4,\"\"", "5,-nan,inf,-inf,1,\"q\"\"\""}) {
    SCOPED_TRACE(row);
    std::string h, r;
    mcap::flatten_json(to_json(layout, row), h, r, "test");
    EXPECT_EQ("stamp," + h, header);
    std::string expected = row.substr(row.find(',') + 1);
    if (expected.starts_with("-nan")) expected.replace(0, 4, "nan");  // NaN's sign is not kept
    EXPECT_EQ(r, expected);
  }
  std::string h, r;
  EXPECT_THROW(mcap::flatten_json("{\"a\":", h, r, "message 3"), InputError);
  EXPECT_THROW(mcap::flatten_json("[1]", h, r, "message 3"), InputError);
  mcap::flatten_json(R"({"ok":true,"no":false,"u":"\u00e9"})", h, r, "m");
  EXPECT_EQ(h, "ok,no,u");
  EXPECT_EQ(r, "1,0,\"\xc3\xa9\"");
}

TEST(McapRows, KindsFromTheFieldList) {
  const mcap::FieldKinds* kinds = mcap::field_kinds(msg::MissionStatus::kTypeName);
  ASSERT_NE(kinds, nullptr);
  EXPECT_EQ(mcap::field_kinds("plugin.own.Type"), nullptr);
  std::string header = "stamp";
  const msg::MissionStatus sample{};
  message_type<msg::MissionStatus>().csv_header(&sample, header);
  std::string row = "7";
  message_type<msg::MissionStatus>().csv_row(&sample, row);
  const mcap::RowLayout layout(header, row, kinds);
  const auto schema = ordered_json::parse(layout.schema(msg::MissionStatus::kTypeName));
  EXPECT_EQ(schema["properties"]["phase"]["type"], "integer");
  EXPECT_EQ(schema["properties"]["holding"]["type"], "boolean");
  EXPECT_EQ(schema["properties"]["tip"]["minItems"], 3);
  EXPECT_EQ(schema["properties"]["tip"]["maxItems"], 3);
  const auto message = ordered_json::parse(to_json(layout, row));
  EXPECT_EQ(message["holding"], false);
  // A variable-size vector has no fixed size.
  const mcap::RowLayout vector("stamp,data.0,data.1", "1,2,3", mcap::field_kinds(msg::Vector::kTypeName));
  const auto vs = ordered_json::parse(vector.schema("v"));
  EXPECT_FALSE(vs["properties"]["data"].contains("minItems"));
}

struct Written {
  std::uint64_t messages = 0, chunks = 0;
};

Written write_file(const fs::path& file, mcap::Compression c, std::size_t chunk_bytes = 4096) {
  mcap::Writer w;
  mcap::WriterOptions o;
  o.compression = c;
  o.chunk_bytes = chunk_bytes;
  EXPECT_TRUE(w.open(file, o)) << w.error();
  const auto s = w.add_schema("osprey.msg.Vector", "jsonschema", R"({"type":"object"})");
  const auto a = w.add_channel(s, "a.out", "json");
  const auto b = w.add_channel(s, "b.out", "json", {{"k", "v"}});
  for (int i = 0; i < 1000; ++i) {
    const std::string data = "{\"data\":[" + std::to_string(i) + "]}";
    EXPECT_TRUE(w.write_message(i % 3 == 0 ? b : a, 1000u * static_cast<std::uint64_t>(i), 1000u * i, data));
  }
  EXPECT_TRUE(w.close()) << w.error();
  return {w.messages(), w.chunks()};
}

TEST(McapFile, WriteAndReadBackWithEveryCompression) {
  for (const auto c : {mcap::Compression::zstd, mcap::Compression::lz4, mcap::Compression::none}) {
    SCOPED_TRACE(std::string(mcap::compression_name(c)));
    test::TempDir dir;
    const fs::path file = dir.path() / "x.mcap";
    const Written w = write_file(file, c);
    EXPECT_EQ(w.messages, 1000u);
    EXPECT_GT(w.chunks, 3u);
    const mcap::Reader reader(file);
    const mcap::FileInfo summary = reader.info();
    EXPECT_TRUE(summary.from_summary) << summary.scan_reason;
    EXPECT_EQ(summary.message_count, 1000u);
    EXPECT_EQ(summary.chunk_count, w.chunks);
    EXPECT_EQ(summary.start, 0u);
    EXPECT_EQ(summary.end, 999000u);
    ASSERT_EQ(summary.channels.size(), 2u);
    EXPECT_EQ(summary.channels.at(1).metadata.at("k"), "v");
    EXPECT_EQ(summary.message_counts.at(1), 334u);
    EXPECT_EQ(summary.compressions, std::vector<std::string>{std::string(mcap::compression_name(c))});
    std::uint64_t seen = 0;
    const mcap::FileInfo scan = reader.scan([&](const mcap::ChannelRecord& ch, const mcap::MessageRecord& m) {
      EXPECT_EQ(m.data, "{\"data\":[" + std::to_string(seen) + "]}");
      EXPECT_EQ(ch.topic, seen % 3 == 0 ? "b.out" : "a.out");
      EXPECT_EQ(m.log_time, 1000u * seen);
      ++seen;
    });
    EXPECT_EQ(seen, 1000u);
    EXPECT_FALSE(scan.truncated);
    EXPECT_EQ(scan.message_counts, summary.message_counts);
    EXPECT_EQ(scan.chunk_count, summary.chunk_count);
  }
}

TEST(McapFile, CutShortIsReadUpToItsLastCompleteChunk) {
  test::TempDir dir;
  const fs::path file = dir.path() / "x.mcap";
  write_file(file, mcap::Compression::zstd);
  const mcap::FileInfo whole = mcap::Reader(file).info();
  // Cut in the middle of the data section: every message of the chunks before the cut is read.
  const auto size = fs::file_size(file);
  fs::resize_file(file, size / 2);
  const mcap::Reader reader(file);
  const mcap::FileInfo info = reader.info();
  EXPECT_FALSE(info.from_summary);
  EXPECT_NE(info.scan_reason.find("magic"), std::string::npos) << info.scan_reason;
  EXPECT_TRUE(info.truncated);
  EXPECT_GT(info.chunk_count, 0u);
  EXPECT_LT(info.chunk_count, whole.chunk_count);
  EXPECT_GT(info.message_count, 0u);
  std::uint64_t seen = 0;
  reader.scan([&](const mcap::ChannelRecord&, const mcap::MessageRecord& m) {
    EXPECT_EQ(m.data, "{\"data\":[" + std::to_string(seen++) + "]}");
  });
  EXPECT_EQ(seen, info.message_count);
}

TEST(McapFile, DamagedSummaryFallsBackToAScan) {
  test::TempDir dir;
  const fs::path file = dir.path() / "x.mcap";
  write_file(file, mcap::Compression::lz4);
  std::string bytes = test::read_file(file);
  bytes[bytes.size() - 8 - 29 - 3] ^= 0x55;  // inside the summary offsets: the summary CRC fails
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  const mcap::FileInfo info = mcap::Reader(file).info();
  EXPECT_FALSE(info.from_summary);
  EXPECT_NE(info.scan_reason.find("CRC"), std::string::npos) << info.scan_reason;
  EXPECT_EQ(info.message_count, 1000u);
}

TEST(McapFile, InputThatIsNotAnMcapFileIsRefusedWithItsName) {
  test::TempDir dir;
  const auto refused = [](const fs::path& p, const std::string& fragment) {
    try {
      mcap::Reader r(p);
      ADD_FAILURE() << p << " was read";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(p.string()), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  { std::ofstream(dir.path() / "log.csv") << "stamp,a\n1,2\n"; }
  refused(dir.path() / "log.csv", "not an MCAP file");
  { std::ofstream(dir.path() / "short.mcap") << "\x89MCA"; }
  refused(dir.path() / "short.mcap", "not an MCAP file");
  refused(dir.path() / "missing.mcap", "does not exist");
  refused(dir.path(), "is a directory");
  const fs::path fifo = dir.path() / "fifo.mcap";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(fifo, "is a FIFO");
}

struct Owner : PortOwner {};

TEST(McapRecorder, BesideByteIdenticalCsv) {
  test::TempDir dir;
  const auto record = [&](const fs::path& log, bool with_mcap) {
    Owner owner;
    OutputPort<msg::Vector> out(owner, "command");
    OutputPort<msg::MissionStatus> status(owner, "status");
    RecorderOptions o;
    o.flush_period = std::chrono::hours(1);
    o.sync_period = std::chrono::milliseconds(0);
    o.mcap_chunk_bytes = 2000;
    if (with_mcap) o.mcap_file = log.parent_path() / (log.filename().string() + ".mcap");
    Recorder recorder(log, o);
    recorder.add(out, "controller.command");
    recorder.add(status, "mission.status");
    for (int i = 0; i < 300; ++i) {
      out.publish(msg::Vector{i * 1000, {0.1 * i, std::nan(""), i < 150 ? 1.0 : 2.0}});
      msg::MissionStatus s;
      s.stamp = i * 1000 + 1;
      s.holding = i % 2 == 0;
      status.publish(s);
      if (i % 50 == 0) recorder.flush();
    }
    const RecorderStatus st = recorder.close();
    EXPECT_TRUE(st.complete());
    EXPECT_EQ(st.rows_written, 600u);
  };
  record(dir.path() / "csv", false);
  record(dir.path() / "both", true);
  for (const char* f : {"controller.command.csv", "mission.status.csv", "topics.csv"})
    EXPECT_EQ(test::read_file(dir.path() / "both" / f), test::read_file(dir.path() / "csv" / f)) << f;
  const mcap::Reader reader(dir.path() / "both.mcap");
  const mcap::FileInfo info = reader.info();
  EXPECT_TRUE(info.from_summary);
  EXPECT_EQ(info.message_count, 600u);
  EXPECT_GT(info.chunk_count, 2u);
  ASSERT_EQ(info.channels.size(), 2u);
  EXPECT_EQ(info.schemas.size(), 2u);
  const TopicLog csv = read_topic_log(dir.path() / "csv" / "controller.command.csv");
  std::size_t row = 0;
  std::string header, cells;
  reader.scan([&](const mcap::ChannelRecord& ch, const mcap::MessageRecord& m) {
    if (ch.topic != "controller.command") return;
    ASSERT_LT(row, csv.rows.size());
    EXPECT_EQ(static_cast<double>(m.log_time), csv.rows[row][0]);
    mcap::flatten_json(m.data, header, cells, "m");
    EXPECT_EQ(header, "data.0,data.1,data.2");
    EXPECT_EQ(cells.substr(cells.find(',') + 1, 3), "nan");
    ++row;
  });
  EXPECT_EQ(row, csv.rows.size());
}

TEST(McapRecorder, McapOnlyMakesNoCsvFolder) {
  test::TempDir dir;
  Owner owner;
  OutputPort<msg::Vector> out(owner, "command");
  RecorderOptions o;
  o.csv = false;
  o.mcap_file = dir.path() / "log.mcap";
  {
    Recorder recorder(dir.path() / "log", o);
    recorder.add(out, "controller.command");
    for (int i = 0; i < 10; ++i) out.publish(msg::Vector{i, {1.0 * i}});
    const RecorderStatus st = recorder.close();
    EXPECT_TRUE(st.complete()) << (st.errors.empty() ? "" : st.errors[0]);
    EXPECT_EQ(st.rows_written, 10u);
  }
  EXPECT_FALSE(fs::exists(dir.path() / "log"));
  EXPECT_EQ(mcap::Reader(dir.path() / "log.mcap").info().message_count, 10u);
}

TEST(McapRecorder, AnMcapFileThatCannotBeCreatedIsReportedOnce) {
  test::TempDir dir;
  Owner owner;
  OutputPort<msg::Vector> out(owner, "command");
  RecorderOptions o;
  o.csv = false;
  o.mcap_file = dir.path() / "no" / "such" / "folder" / "log.mcap";
  std::vector<std::string> errors;
  o.on_write_error = [&](const std::string& e) { errors.push_back(e); };
  Recorder recorder(dir.path() / "log", o);
  recorder.add(out, "controller.command");
  out.publish(msg::Vector{1, {1.0}});
  const RecorderStatus st = recorder.close();
  EXPECT_FALSE(st.complete());
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("log.mcap"), std::string::npos) << errors[0];
}

}  // namespace
}  // namespace osprey
