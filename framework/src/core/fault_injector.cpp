#include "fault_injector.hpp"

#include <cmath>
#include <stdexcept>
#include <thread>

#include "fault_messages.hpp"
#include "osprey/format.hpp"

namespace osprey::run {

void fault_acted(FaultRecord& fault, Time t, Logger& log) {
  if (!fault.fired_at_s) {
    fault.fired_at_s = to_seconds(t);
    log.warn("injected fault: " + fault.spec.str() + " (" + fault.spec.where.str() +
             ") acts from t = " + format_fixed(to_seconds(t), 3) + " s");
  }
  ++fault.affected;
}

PortGate::PortGate(OutputBase& port, const ResolvedNode& node, const Shared& shared, Logger& log)
    : port_(port), proxy_(owner_, port.name(), port.type(), port.doc()), node_(node), shared_(shared), log_(log) {
  port_.add_tap(*this);
}

void PortGate::on_message(const OutputBase&, const std::shared_ptr<const void>& message) {
  const Time t = shared_.now();
  if (next_pass_.size() != faults_.size()) next_pass_.assign(faults_.size(), 0);
  std::shared_ptr<const void> m = message;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    FaultRecord& f = *faults_[i];
    if (!f.spec.active_at(t)) continue;
    switch (f.spec.kind) {
      case FaultKind::StopPublishing: fault_acted(f, t, log_); return;
      case FaultKind::NanOutput:
        m = fault::poisoned_copy(port_.type().name, m.get());
        fault_acted(f, t, log_);
        break;
      case FaultKind::WrongRate:
        if (t < next_pass_[i]) {
          fault_acted(f, t, log_);
          return;
        }
        next_pass_[i] = t + static_cast<Time>(std::llround(1e9 / f.spec.rate_hz));
        break;
      case FaultKind::Delay:
        fault_acted(f, t, log_);
        // Due at the node's step N periods later (half a period early: release times are rounded).
        delayed_.push_back({t + static_cast<Time>(f.spec.periods) * node_.period - node_.period / 2, std::move(m)});
        return;
      default: break;
    }
  }
  proxy_.publish_raw(m);
}

void PortGate::after_step(Time t) {
  while (!delayed_.empty() && delayed_.front().due <= t) {
    proxy_.publish_raw(delayed_.front().message);
    delayed_.pop_front();
  }
}

bool NodeFaults::before_step(Time t) {
  for (FaultRecord* f : faults_) {
    if (!f->spec.active_at(t)) continue;
    if (f->spec.kind == FaultKind::ThrowInStep) {
      fault_acted(*f, t, log_);
      throw std::runtime_error("injected fault " + f->spec.str() + " (" + f->spec.where.str() + ")");
    }
    if (f->spec.kind != FaultKind::Stall) continue;
    if (!shared_.real_time) {
      fault_acted(*f, t, log_);
      return false;
    }
    if (f->fired_at_s) continue;  // real time: one block, as long as the stall
    fault_acted(*f, t, log_);
    const auto until = SteadyClock::now() + std::chrono::nanoseconds(from_seconds(*f->spec.duration_s));
    while (SteadyClock::now() < until && !shared_.stop.load())
      std::this_thread::sleep_for(
          std::min<SteadyClock::duration>(std::chrono::milliseconds(5), until - SteadyClock::now()));
  }
  return true;
}

}  // namespace osprey::run
