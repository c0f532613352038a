// One output file of a run, written whole lines at a time with every call checked: a write that
// fails or is cut short is truncated back to the end of the last complete append, so the file
// never ends in a torn line, and the failure is kept as one message naming the file and the
// errno text. The recorder writes its CSV files with it, `osprey run` its run.json and summary.json.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace osprey {

class LogFile {
 public:
  LogFile() = default;
  ~LogFile();
  LogFile(LogFile&& other) noexcept;
  LogFile& operator=(LogFile&& other) noexcept;
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

  /// Creates or truncates `path`; false (with error()) when it cannot.
  bool open(const std::filesystem::path& path);
  /// Appends all of `data` or nothing (see above). False, with error(), on the first failure and
  /// on every call after it: a file that failed once stays failed.
  bool append(std::string_view data);
  /// fdatasync: what was appended survives a power loss. False (with error()) on failure.
  bool sync();
  /// fsync and close; false (with error()) when either fails or the file had failed before.
  bool close();

  bool failed() const { return !error_.empty(); }
  /// "cannot write 'PATH': No space left on device"; empty while nothing failed.
  const std::string& error() const { return error_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void fail(const char* what, int error_number);

  int fd_ = -1;
  off_t size_ = 0;  // bytes of complete appends
  std::filesystem::path path_;
  std::string error_;
};

/// Writes `text` to `path` whole (LogFile: checked, synced, closed); the error message, or empty
/// (a file that failed is removed again: it is there whole or not at all).
std::string write_whole_file(const std::filesystem::path& path, std::string_view text);

}  // namespace osprey
