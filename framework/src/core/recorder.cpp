#include "osprey/core/recorder.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "osprey/value.hpp"

namespace osprey {
namespace fs = std::filesystem;

struct Recorder::Impl {
  struct Topic {
    std::string name;
    const MessageTypeInfo* type = nullptr;
    std::FILE* file = nullptr;
    bool header_written = false;
    std::size_t columns = 0;
    std::string line;
  };
  std::mutex mutex;
  std::vector<Topic> topics;  // in the order they were added
  std::map<const OutputBase*, std::size_t> index;
  std::condition_variable wake;
  bool stopping = false;
  std::thread flusher;
  std::string error;  // first write error, reported at the end
};

Recorder::Recorder(fs::path log_dir) : impl_(std::make_unique<Impl>()), dir_(std::move(log_dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create log directory '" + dir_.string() + "': " + ec.message());
  // A crash loses at most what was written since the last flush: 50 ms of wall time.
  impl_->flusher = std::thread([impl = impl_.get()] {
    std::unique_lock lock(impl->mutex);
    while (!impl->stopping) {
      impl->wake.wait_for(lock, std::chrono::milliseconds(50));
      for (auto& t : impl->topics) std::fflush(t.file);
    }
  });
}

Recorder::~Recorder() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  impl_->flusher.join();
  for (auto& t : impl_->topics) std::fclose(t.file);
}

void Recorder::add(OutputBase& port, const std::string& topic) {
  const fs::path file = dir_ / (topic + ".csv");
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write '" + file.string() + "'");
  std::setvbuf(f, nullptr, _IOFBF, 1 << 16);
  {
    std::lock_guard lock(impl_->mutex);
    Impl::Topic t;
    t.name = topic;
    t.type = &port.type();
    t.file = f;
    impl_->index.emplace(&port, impl_->topics.size());
    impl_->topics.push_back(std::move(t));
    // Rewritten on every add so the index is complete however the run ends.
    std::ofstream index(dir_ / "topics.csv", std::ios::trunc);
    index << "topic,type,file\n";
    for (const auto& tt : impl_->topics) index << tt.name << ',' << tt.type->name << ',' << tt.name << ".csv\n";
  }
  port.add_tap(*this);
}

void Recorder::on_message(const OutputBase& port, const std::shared_ptr<const void>& message) {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->index.find(&port);
  if (it == impl_->index.end()) return;
  Impl::Topic& t = impl_->topics[it->second];
  if (!t.header_written) {
    t.line = "stamp";
    t.type->csv_header(message.get(), t.line);
    t.columns = static_cast<std::size_t>(std::count(t.line.begin(), t.line.end(), ','));
    t.line += '\n';
    std::fwrite(t.line.data(), 1, t.line.size(), t.file);
    t.header_written = true;
  }
  t.line.clear();
  append_number(t.line, static_cast<std::int64_t>(t.type->stamp(message.get())));
  t.type->csv_row(message.get(), t.line);
  t.line += '\n';
  std::fwrite(t.line.data(), 1, t.line.size(), t.file);
}

void Recorder::flush() {
  std::lock_guard lock(impl_->mutex);
  for (auto& t : impl_->topics) std::fflush(t.file);
}

std::size_t TopicLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw InputError(file.string() + ": no column '" + name + "'");
}

TopicLog read_topic_log(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot read log '" + file.string() + "'");
  TopicLog log;
  log.file = file;
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (std::size_t i = 0; i < l.size(); ++i) {
      const char c = l[i];
      if (quoted) {
        if (c == '"' && i + 1 < l.size() && l[i + 1] == '"') {
          cell += '"';
          ++i;
        } else if (c == '"')
          quoted = false;
        else
          cell += c;
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    cells.push_back(cell);
    return cells;
  };
  if (!std::getline(in, line)) return log;
  log.columns = split(line);
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != log.columns.size())
      throw InputError(file.string() + ":" + std::to_string(line_number) + ": expected " +
                       std::to_string(log.columns.size()) + " columns, got " + std::to_string(cells.size()));
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double d = std::numeric_limits<double>::quiet_NaN();
      std::from_chars(cells[i].data(), cells[i].data() + cells[i].size(), d);
      row[i] = d;
    }
    log.rows.push_back(std::move(row));
  }
  return log;
}

}  // namespace osprey
