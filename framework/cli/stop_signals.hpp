// SIGINT and SIGTERM during `osprey run` (docs/reliability.md, "Signals and exit codes"): the first
// asks the run to stop cleanly (the executor stops after the step in progress, the nodes
// deactivate, the logs flush, run.json and summary.json say "stopped by SIGINT at t = 1.234 s"),
// and the command exits with 128 + the signal's number (130, 143). A second signal ends the
// process at once (_exit(128 + its number)), for a run that does not stop.
#pragma once

#include <csignal>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace osprey {
class Runtime;
}

namespace osprey::cli {

class StopSignals {
 public:
  /// Installs the handlers (one StopSignals at a time) and starts the thread that turns a signal
  /// into a stop request: the handler itself only writes a byte to a pipe (async-signal-safe).
  StopSignals();
  /// Restores the previous handlers.
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The run a signal stops (nullptr: none). A signal that came before is passed on now.
  void attach(Runtime* runtime);
  /// What a signal does (an empty function: nothing), called with its number on the watcher
  /// thread. A signal that came before is passed on now.
  void attach(std::function<void(int)> on_signal);
  /// The first signal received (SIGINT, SIGTERM), 0 if none.
  int received() const;

 private:
  void watch();

  int pipe_[2] = {-1, -1};
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
  std::mutex mutex_;  // guards on_signal_
  std::function<void(int)> on_signal_;
  std::thread watcher_;
};

/// "SIGINT", "SIGTERM", else "signal N".
std::string signal_name(int signal_number);

}  // namespace osprey::cli
