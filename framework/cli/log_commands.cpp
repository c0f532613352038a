// osprey log info / convert: recorded logs (docs/recording.md). `info` shows an MCAP file's topics,
// counts and times from its summary, or from a scan when the summary is missing (a killed run);
// `convert` turns a CSV log folder into an MCAP file and an MCAP file into a CSV log folder with
// topics.csv, keeping every value and stamp. Input that is not a log (not an MCAP file, cut short
// in its header, a directory where a file is expected, a FIFO) is an InputError: exit 2.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "command.hpp"
#include "osprey/core/log_file.hpp"
#include "osprey/format.hpp"
#include "osprey/mcap/json_rows.hpp"
#include "osprey/mcap/mcap.hpp"
#include "osprey/message.hpp"
#include "osprey/value.hpp"

namespace osprey::cli {
namespace {

namespace fs = std::filesystem;

std::string seconds(std::uint64_t ns) { return format_significant(static_cast<double>(ns) * 1e-9, 9) + " s"; }

/// A CSV file of a log folder, read whole (regular files only, as osprey reads every input file).
std::string read_log_text(const fs::path& file) {
  const std::string named = "'" + file.string() + "'";
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) throw InputError("log file " + named + " does not exist");
  if (!fs::is_regular_file(status)) throw InputError(named + " is not a regular file (only regular files are read)");
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError("cannot read " + named + ": " + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw InputError("cannot read " + named + ": " + std::strerror(e));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

/// Whole lines of `text` (a last line without its newline, cut by a kill, is not one).
std::vector<std::string_view> whole_lines(const std::string& text) {
  std::vector<std::string_view> lines;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;
    lines.emplace_back(text.data() + begin, end - begin);
    begin = end + 1;
  }
  return lines;
}

int log_info(const std::string& file) {
  const mcap::Reader reader(file);
  const mcap::FileInfo info = reader.info();
  std::cout << "file: " << file << " (" << fs::file_size(file) << " bytes)\n";
  std::cout << "library: " << (info.library.empty() ? "(none)" : info.library)
            << ", profile: " << (info.profile.empty() ? "(none)" : info.profile) << "\n";
  if (info.from_summary) {
    std::cout << "summary: present (read from it)\n";
  } else {
    std::cout << "summary: missing, the file was scanned (" << info.scan_reason << ")"
              << (info.truncated ? "; it ends at its last complete record" : "") << "\n";
  }
  const std::uint64_t duration = info.end >= info.start ? info.end - info.start : 0;
  std::cout << "start: " << seconds(info.start) << ", end: " << seconds(info.end) << ", duration: " << seconds(duration)
            << "\n";
  std::string compressions;
  for (const std::string& c : info.compressions)
    compressions += (compressions.empty() ? "" : ", ") + (c.empty() ? std::string("none") : c);
  std::cout << "messages: " << info.message_count << " in " << info.chunk_count
            << " chunks, compression: " << (compressions.empty() ? "none" : compressions) << "\n";
  std::cout << "topics: " << info.channels.size() << "\n";
  std::size_t width = 5;
  for (const auto& [id, ch] : info.channels) width = std::max(width, ch.topic.size());
  for (const auto& [id, ch] : info.channels) {
    const auto schema = info.schemas.find(ch.schema_id);
    const auto count = info.message_counts.find(id);
    std::cout << "  " << ch.topic << std::string(width - ch.topic.size() + 2, ' ')
              << (schema == info.schemas.end() ? std::string("(no schema)") : schema->second.name) << "  "
              << (count == info.message_counts.end() ? 0 : count->second) << " messages (" << ch.message_encoding
              << ")\n";
  }
  return 0;
}

int csv_to_mcap(const fs::path& in, const fs::path& out, mcap::Compression compression) {
  const fs::path index = in / "topics.csv";
  if (!fs::exists(index)) throw InputError("'" + in.string() + "' is not a CSV log folder (it has no topics.csv)");
  const std::string index_text = read_log_text(index);
  const std::vector<std::string_view> index_lines = whole_lines(index_text);
  if (index_lines.empty() || index_lines[0] != "topic,type,file")
    throw InputError("'" + index.string() + "' does not begin with the line 'topic,type,file'");
  struct File {
    std::string topic, type;
    fs::path path;
    std::string text;
    std::vector<std::string_view> lines;
  };
  std::vector<File> files;
  for (std::size_t i = 1; i < index_lines.size(); ++i) {
    const std::vector<std::string_view> cells = mcap::split_csv_cells(index_lines[i]);
    if (cells.size() != 3)
      throw InputError("'" + index.string() + "' line " + std::to_string(i + 1) + ": expected topic,type,file");
    const std::string name(cells[2]);
    if (name.find('/') != std::string::npos || name == ".." || name == ".")
      throw InputError("'" + index.string() + "' line " + std::to_string(i + 1) + ": file '" + name +
                       "' must be a file of the log folder");
    File f{std::string(cells[0]), std::string(cells[1]), in / name, {}, {}};
    if (!fs::exists(f.path)) continue;  // a topic that never published before the run ended
    f.text = read_log_text(f.path);
    f.lines = whole_lines(f.text);
    files.push_back(std::move(f));
  }
  mcap::Writer writer;
  mcap::WriterOptions wo;
  wo.compression = compression;
  if (!writer.open(out, wo)) throw std::runtime_error(writer.error());
  std::map<std::string, std::uint16_t> schemas, channels;
  struct Row {
    std::int64_t stamp;
    std::size_t file, line;
  };
  std::vector<Row> rows;
  std::vector<mcap::RowLayout> layouts;
  std::vector<std::uint16_t> channel_of;
  for (std::size_t k = 0; k < files.size(); ++k) {
    File& f = files[k];
    if (f.lines.empty()) {
      layouts.emplace_back("stamp", "", nullptr);
      channel_of.push_back(0);
      continue;
    }
    const std::string_view header = f.lines[0];
    if (!header.starts_with("stamp"))
      throw InputError("'" + f.path.string() + "' line 1: a recorded topic's header begins with 'stamp'");
    layouts.emplace_back(header, f.lines.size() > 1 ? f.lines[1] : std::string_view{}, mcap::field_kinds(f.type));
    auto s = schemas.find(f.type);
    if (s == schemas.end())
      s = schemas.emplace(f.type, writer.add_schema(f.type, "jsonschema", layouts.back().schema(f.type))).first;
    auto c = channels.find(f.topic);
    if (c == channels.end()) c = channels.emplace(f.topic, writer.add_channel(s->second, f.topic, "json")).first;
    channel_of.push_back(c->second);
    const std::size_t columns = mcap::split_csv_cells(header).size();
    for (std::size_t l = 1; l < f.lines.size(); ++l) {
      const std::vector<std::string_view> cells = mcap::split_csv_cells(f.lines[l]);
      std::int64_t stamp = 0;
      const auto [end, ec] = std::from_chars(cells[0].data(), cells[0].data() + cells[0].size(), stamp);
      if (cells.size() != columns || ec != std::errc{} || end != cells[0].data() + cells[0].size())
        throw InputError("'" + f.path.string() + "' line " + std::to_string(l + 1) + ": expected " +
                         std::to_string(columns) + " cells beginning with an integer stamp, as the header says");
      rows.push_back({stamp, k, l});
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.stamp < b.stamp; });
  std::string json;
  for (const Row& r : rows) {
    json.clear();
    std::int64_t stamp = 0;
    layouts[r.file].append_json(files[r.file].lines[r.line], json, stamp);
    const auto t = static_cast<std::uint64_t>(std::max<std::int64_t>(stamp, 0));
    if (!writer.write_message(channel_of[r.file], t, t, json)) break;
  }
  if (!writer.close()) throw std::runtime_error(writer.error());
  std::cout << "wrote " << out.string() << ": " << channels.size() << " topics, " << writer.messages() << " messages, "
            << writer.chunks() << " chunks, " << writer.bytes() << " bytes\n";
  return 0;
}

std::string file_stem_of(const std::string& topic) {
  std::string s = topic;
  while (!s.empty() && s.front() == '/') s.erase(0, 1);
  std::replace(s.begin(), s.end(), '/', '_');
  if (s.empty() || s == "." || s == "..") s = "topic";
  return s;
}

int mcap_to_csv(const fs::path& in, const fs::path& out) {
  const mcap::Reader reader(in);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw InputError("cannot create the log folder '" + out.string() + "': " + (ec ? ec.message() : "not a folder"));
  struct Shape {
    std::string header, file, text;
  };
  struct Topic {
    std::string name, type;
    std::vector<Shape> shapes;
  };
  std::map<std::uint16_t, Topic> topics;
  std::vector<std::uint16_t> order;
  std::string header, row;
  std::map<std::uint16_t, std::string> type_of;
  mcap::FileInfo seen = reader.scan([&](const mcap::ChannelRecord& ch, const mcap::MessageRecord& m) {
    auto it = topics.find(ch.id);
    if (it == topics.end()) {
      it = topics.emplace(ch.id, Topic{ch.topic, {}, {}}).first;
      order.push_back(ch.id);
    }
    if (ch.message_encoding != "json")
      throw InputError("'" + in.string() + "': topic '" + ch.topic + "' has message encoding '" + ch.message_encoding +
                       "'; only json messages convert to CSV");
    mcap::flatten_json(m.data, header, row,
                       "'" + in.string() + "': topic '" + ch.topic + "' message " + std::to_string(m.sequence));
    header.insert(0, header.empty() ? "stamp" : "stamp,");
    Topic& t = it->second;
    auto shape = std::find_if(t.shapes.begin(), t.shapes.end(), [&](const Shape& s) { return s.header == header; });
    if (shape == t.shapes.end()) {
      const std::string stem = file_stem_of(t.name);
      const std::size_t k = t.shapes.size();
      t.shapes.push_back({header, k == 0 ? stem + ".csv" : stem + "." + std::to_string(k) + ".csv", header + '\n'});
      shape = t.shapes.end() - 1;
    }
    append_number(shape->text, static_cast<std::int64_t>(m.log_time));
    if (!row.empty()) shape->text += ',';
    shape->text += row;
    shape->text += '\n';
  });
  std::string index = "topic,type,file\n";
  std::size_t files = 0;
  for (const std::uint16_t id : order) {
    Topic& t = topics[id];
    const auto ch = seen.channels.find(id);
    const auto schema = ch == seen.channels.end() ? seen.schemas.end() : seen.schemas.find(ch->second.schema_id);
    t.type = schema == seen.schemas.end() ? std::string("unknown") : schema->second.name;
    for (const Shape& s : t.shapes) {
      if (std::string e = write_whole_file(out / s.file, s.text); !e.empty()) throw std::runtime_error(e);
      index += t.name + ',' + t.type + ',' + s.file + '\n';
      ++files;
    }
  }
  if (std::string e = write_whole_file(out / "topics.csv", index); !e.empty()) throw std::runtime_error(e);
  std::cout << "wrote " << out.string() << ": " << topics.size() << " topics, " << seen.message_count << " messages in "
            << files << " files"
            << (seen.truncated ? " (the MCAP file ends early: read up to its last complete record)" : "") << "\n";
  return 0;
}

}  // namespace

void add_log_commands(CLI::App& app, Action& selected) {
  CLI::App* log = app.add_subcommand("log", "Recorded logs: MCAP file info, CSV <-> MCAP conversion");
  log->require_subcommand(1);
  static std::string info_file;
  CLI::App* info = add_command(*log, "info", "Topics, message counts, times, chunks and compression of an MCAP file",
                               selected, [] { return log_info(info_file); });
  info->add_option("FILE", info_file, "An MCAP file (e.g. OUT/log.mcap)")->required();
  static std::string in, out, compression = "zstd";
  CLI::App* convert = add_command(
      *log, "convert", "A CSV log folder (with topics.csv) to an MCAP file, or an MCAP file to a CSV log folder",
      selected, [] {
        std::error_code ec;
        const fs::file_status st = fs::status(in, ec);
        if (!fs::exists(st)) throw InputError("log '" + in + "' does not exist");
        if (fs::is_directory(st)) return csv_to_mcap(in, out, mcap::parse_compression(compression, "--compression"));
        if (fs::exists(out) && !fs::is_directory(out))
          throw InputError("'" + out + "' exists and is not a folder: an MCAP file converts to a CSV log folder");
        return mcap_to_csv(in, out);
      });
  convert->add_option("IN", in, "A CSV log folder (OUT/log) or an MCAP file")->required();
  convert->add_option("OUT", out, "The MCAP file to write, or the CSV log folder to write")->required();
  convert->add_option("--compression", compression, "MCAP chunk compression: zstd, lz4 or none (CSV to MCAP)");
}

}  // namespace osprey::cli
