// Reading a recorded topic back (read_topic_log, osprey/core/recorder.hpp).
#include <charconv>
#include <fstream>
#include <limits>

#include "osprey/core/recorder.hpp"
#include "osprey/value.hpp"

namespace osprey {
namespace fs = std::filesystem;

namespace {

/// The cells of one CSV line; quoted cells may hold commas and doubled quotes.
std::vector<std::string> split_cells(const std::string& l) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < l.size(); ++i) {
    const char c = l[i];
    if (quoted) {
      if (c == '"' && i + 1 < l.size() && l[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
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
}

/// The next line that ended in a newline; false at the end or at an unterminated last line.
bool complete_line(std::istream& in, std::string& line) { return std::getline(in, line) && !in.eof(); }

}  // namespace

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
  if (!complete_line(in, line)) return log;
  log.columns = split_cells(line);
  int line_number = 1;
  while (complete_line(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    const auto cells = split_cells(line);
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
