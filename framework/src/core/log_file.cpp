#include "osprey/core/log_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace osprey {

LogFile::~LogFile() {
  if (fd_ >= 0) ::close(fd_);
}

LogFile::LogFile(LogFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      size_(other.size_),
      path_(std::move(other.path_)),
      error_(std::move(other.error_)) {}

LogFile& LogFile::operator=(LogFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
    path_ = std::move(other.path_);
    error_ = std::move(other.error_);
  }
  return *this;
}

void LogFile::fail(const char* what, int error_number) {
  if (error_.empty()) error_ = std::string(what) + " '" + path_.string() + "': " + std::strerror(error_number);
}

bool LogFile::open(const std::filesystem::path& path) {
  path_ = path;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("cannot create", errno);
  return fd_ >= 0;
}

bool LogFile::append(std::string_view data) {
  if (failed() || fd_ < 0) return false;
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      // A short write (n == 0 cannot happen for a regular file, but a device may) counts as full.
      fail("cannot write", n < 0 ? errno : ENOSPC);
      // Cut the partial append off again, so that the file ends where the last whole line did.
      // (A device such as /dev/full cannot be truncated; it holds no torn line either.)
      if (done > 0 && ::ftruncate(fd_, size_) == 0) ::lseek(fd_, size_, SEEK_SET);
      return false;
    }
  }
  size_ += static_cast<off_t>(done);
  return true;
}

bool LogFile::sync() {
  if (failed() || fd_ < 0) return false;
  // EINVAL: a device or pipe that cannot be synced, which is not a lost write.
  if (::fdatasync(fd_) != 0 && errno != EINVAL) fail("cannot sync", errno);
  return !failed();
}

bool LogFile::close() {
  if (fd_ < 0) return !failed();
  if (!failed() && ::fsync(fd_) != 0 && errno != EINVAL) fail("cannot sync", errno);
  if (::close(std::exchange(fd_, -1)) != 0) fail("cannot close", errno);
  return !failed();
}

std::string write_whole_file(const std::filesystem::path& path, std::string_view text) {
  LogFile f;
  if (f.open(path) && f.append(text)) f.close();
  if (f.failed()) {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);  // no file rather than an empty or partial one
  }
  return f.error();
}

}  // namespace osprey
