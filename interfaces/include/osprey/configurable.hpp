// What every plugin object shares, whatever its family: configure(params, context) once, then
// context() and log() for the rest of its life. Components, solvers and dynamics models all have
// this one shape: an implementation overrides DoConfigure(params) and reaches the host's services
// through context() (clock, seed, nested plugins, report) and log().
#pragma once

#include "osprey/check.hpp"
#include "osprey/context.hpp"
#include "osprey/logger.hpp"

namespace osprey {

class Configurable {
 public:
  virtual ~Configurable() = default;
  /// True once configure() has begun (DoConfigure may already call context()).
  bool configured() const { return context_ != nullptr; }

 protected:
  Configurable() = default;
  Configurable(const Configurable&) = delete;
  Configurable& operator=(const Configurable&) = delete;

  /// The host's services for this object; valid from the start of DoConfigure until destruction.
  Context& context() const {
    OSPREY_DEMAND(context_ != nullptr, "context() before configure()");
    return *context_;
  }
  Logger& log() const { return context().logger(); }

  /// For the family's configure(): binds the context before its DoConfigure runs.
  void bind_context(Context& context) { context_ = &context; }

 private:
  Context* context_ = nullptr;
};

}  // namespace osprey
