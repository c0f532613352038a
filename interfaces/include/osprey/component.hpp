// The graph node interface: configure(params) -> activate -> step(t)... -> deactivate.
#pragma once

#include <stdexcept>
#include <string>

#include "osprey/check.hpp"
#include "osprey/configurable.hpp"
#include "osprey/context.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/params.hpp"
#include "osprey/port.hpp"
#include "osprey/time.hpp"

namespace osprey {

/// Base of every graph node. Ports are members constructed with `*this`; their names and types
/// must match the plugin descriptor (the host checks this when it creates the node).
///
/// Public methods check the lifecycle once and call the protected Do* hooks, which is all an
/// implementation overrides (non-virtual interface).
class Component : public PortOwner, public Configurable {
 public:
  static constexpr const char* kInterfaceName = "osprey.Component";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Component;
  /// What the loader returns for every node family.
  using FamilyRoot = Component;

  enum class State { Created, Configured, Active, Inactive };

  /// Validated parameters; `context` outlives the component.
  void configure(const Params& params, Context& context) {
    OSPREY_DEMAND(state_ == State::Created, "configure() called in the wrong lifecycle state");
    bind_context(context);
    DoConfigure(params);
    state_ = State::Configured;
  }
  void activate() {
    OSPREY_DEMAND(state_ == State::Configured, "activate() called in the wrong lifecycle state");
    DoActivate();
    state_ = State::Active;
  }
  /// One periodic step at executor time t (seconds since start = to_seconds(t)).
  void step(Time t) {
    OSPREY_DEMAND(state_ == State::Active, "step() on a component that is not active");
    DoStep(t);
  }
  void deactivate() {
    if (state_ != State::Active) return;
    state_ = State::Inactive;
    DoDeactivate();
  }
  State state() const { return state_; }

 protected:
  virtual void DoConfigure(const Params& params) = 0;
  virtual void DoActivate() {}
  virtual void DoStep(Time t) = 0;
  virtual void DoDeactivate() {}

 private:
  State state_ = State::Created;
};

}  // namespace osprey
