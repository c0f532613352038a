// The logging interface plugins see; the host implements it with spdlog (one logger per node).
#pragma once

#include <string_view>

namespace osprey {

enum class LogLevel { Trace = 0, Debug = 1, Info = 2, Warn = 3, Error = 4, Off = 5 };

class Logger {
 public:
  virtual ~Logger() = default;
  virtual void log(LogLevel level, std::string_view message) = 0;
  virtual bool enabled(LogLevel level) const = 0;

  void trace(std::string_view m) {
    if (enabled(LogLevel::Trace)) log(LogLevel::Trace, m);
  }
  void debug(std::string_view m) {
    if (enabled(LogLevel::Debug)) log(LogLevel::Debug, m);
  }
  void info(std::string_view m) { log(LogLevel::Info, m); }
  void warn(std::string_view m) { log(LogLevel::Warn, m); }
  void error(std::string_view m) { log(LogLevel::Error, m); }
};

}  // namespace osprey
