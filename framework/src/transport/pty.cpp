// The pseudo-terminal transport (osprey/transport/pty.hpp).
#include "osprey/transport/pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "osprey/context.hpp"
#include "osprey/value.hpp"
#include "stream_io.hpp"

namespace osprey::transport {

PtyTransport::PtyTransport() {
  char name[256] = {};
  termios raw{};
  ::cfmakeraw(&raw);
  if (::openpty(&master_, &slave_, name, &raw, nullptr) != 0)
    throw InputError(std::string("cannot create a pseudo-terminal: ") + std::strerror(errno));
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
  slave_path_ = name;
  url_ = "pty://" + slave_path_;
}

PtyTransport::~PtyTransport() {
  if (!link_.empty()) {
    std::error_code ec;
    if (std::filesystem::read_symlink(link_, ec) == slave_path_) std::filesystem::remove(link_, ec);
  }
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

void PtyTransport::link_slave(const std::string& link) {
  namespace fs = std::filesystem;
  const auto fail = [&link](const std::string& what) {
    throw InputError("pseudo-terminal link '" + link + "': " + what);
  };
  if (link.empty() || link.size() > 4000) fail("expected a path");
  const fs::path path(link);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  struct stat st {};
  if (::lstat(folder.c_str(), &st) != 0) {
    if (errno != ENOENT) fail("cannot read its folder: " + std::string(std::strerror(errno)));
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) fail("cannot make its folder: " + ec.message());
    ::chmod(folder.c_str(), 0700);
    if (::lstat(folder.c_str(), &st) != 0) fail("cannot read its folder: " + std::string(std::strerror(errno)));
  }
  if (!S_ISDIR(st.st_mode))
    fail("its folder '" + folder.string() + "' is not a directory (a symbolic link is refused)");
  if (st.st_uid != ::geteuid()) fail("its folder '" + folder.string() + "' belongs to another user");
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0)
    fail("its folder '" + folder.string() + "' is writable by others (chmod go-w, or another folder)");
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) fail("exists and is not a symbolic link (not replaced)");
    if (::unlink(path.c_str()) != 0) fail("cannot replace the old link: " + std::string(std::strerror(errno)));
  }
  if (::symlink(slave_path_.c_str(), path.c_str()) != 0) fail("cannot make it: " + std::string(std::strerror(errno)));
  link_ = link;
}

std::size_t PtyTransport::read(std::span<std::uint8_t> buffer) { return read_stream(master_, buffer, stats_); }

bool PtyTransport::write(std::span<const std::uint8_t> bytes) { return write_stream(master_, bytes, stats_); }

void announce_slave(const PtyTransport& pty, Context& context, const std::string& what) {
  context.logger().info(what + " on the serial port " + pty.slave_path());
  const std::string& dir = context.output_dir();
  if (dir.empty()) return;
  const std::filesystem::path file = std::filesystem::path(dir) / (context.name() + ".serial_device");
  std::ofstream out(file);
  out << pty.slave_path() << "\n";
  if (!out) context.logger().warn("could not write " + file.string());
}

}  // namespace osprey::transport
