#include "stop_signals.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <stdexcept>

#include "osprey/core/runtime.hpp"

namespace osprey::cli {
namespace {

// The handler's state: a lock-free atomic and a file descriptor, all it may touch.
std::atomic<int> first_signal{0};
int signal_pipe = -1;
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int signal_number) {
  int none = 0;
  if (!first_signal.compare_exchange_strong(none, signal_number)) _exit(128 + signal_number);
  const int saved = errno;
  const auto byte = static_cast<unsigned char>(signal_number);
  [[maybe_unused]] const ssize_t n = ::write(signal_pipe, &byte, 1);
  errno = saved;
}

}  // namespace

std::string signal_name(int signal_number) {
  if (signal_number == SIGINT) return "SIGINT";
  if (signal_number == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal_number);
}

StopSignals::StopSignals() {
  if (::pipe2(pipe_, O_CLOEXEC) != 0) throw std::runtime_error("cannot create the signal pipe");
  ::fcntl(pipe_[1], F_SETFL, O_NONBLOCK);  // the handler never waits
  first_signal = 0;
  signal_pipe = pipe_[1];
  watcher_ = std::thread([this] { watch(); });
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  const unsigned char quit = 0;
  [[maybe_unused]] const ssize_t n = ::write(pipe_[1], &quit, 1);
  watcher_.join();
  signal_pipe = -1;
  ::close(pipe_[0]);
  ::close(pipe_[1]);
}

void StopSignals::watch() {
  while (true) {
    unsigned char byte = 0;
    const ssize_t n = ::read(pipe_[0], &byte, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || byte == 0) return;
    std::lock_guard lock(mutex_);
    if (on_signal_) on_signal_(byte);
  }
}

void StopSignals::attach(Runtime* runtime) {
  if (!runtime) return attach(std::function<void(int)>());
  attach([runtime](int signal_number) { runtime->request_stop("stopped by " + signal_name(signal_number)); });
}

void StopSignals::attach(std::function<void(int)> on_signal) {
  std::lock_guard lock(mutex_);
  on_signal_ = std::move(on_signal);
  if (on_signal_ && first_signal.load() != 0) on_signal_(first_signal.load());
}

int StopSignals::received() const { return first_signal.load(); }

}  // namespace osprey::cli
