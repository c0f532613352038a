// A scripted PX4 on a thread of its own, on UDP 127.0.0.1 (an ephemeral port): the far end of the
// px4 driver's and `osprey px4`'s integration tests. It runs ScriptedAutopilot on the steady clock
// and streams telemetry (HIGHRES_IMU and ATTITUDE_QUATERNION at 100 Hz, SYS_STATUS and
// EXTENDED_SYS_STATE at 2 Hz). Everything of the autopilot is touched on the thread only: set it
// up in the callback given to start(), read it after stop().
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "osprey/mavlink/messages.hpp"
#include "osprey/transport/udp.hpp"
#include "scripted_autopilot.hpp"

namespace osprey::testing {

class AutopilotPeer {
 public:
  AutopilotPeer() : transport_("udp://127.0.0.1:0"), autopilot_(transport_) {}
  ~AutopilotPeer() { stop(); }
  AutopilotPeer(const AutopilotPeer&) = delete;
  AutopilotPeer& operator=(const AutopilotPeer&) = delete;

  std::uint16_t port() const { return transport_.local_port(); }
  /// A driver URL that binds an ephemeral port and sends to this peer.
  std::string driver_url() const { return "udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(port()); }

  void start(const std::function<void(ScriptedAutopilot&)>& setup = {}) {
    if (setup) setup(autopilot_);
    thread_ = std::thread([this] { run(); });
  }
  /// Stops answering (and sending) at once; the thread ends.
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  /// After stop().
  const ScriptedAutopilot& autopilot() const { return autopilot_; }

 private:
  void run() {
    const auto start = std::chrono::steady_clock::now();
    Time next_fast = 0, next_slow = 0;
    while (running_) {
      const Time now =
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count();
      autopilot_.serve(now);
      // Telemetry only once someone has spoken to us (UDP: we need its address).
      if (transport_.has_remote() && now >= next_fast) {
        mavlink::HighresImu imu;
        imu.time_usec = static_cast<std::uint64_t>(now / 1000);
        imu.zacc = -9.81f;
        autopilot_.send_now(imu);
        mavlink::AttitudeQuaternion att;
        att.time_boot_ms = static_cast<std::uint32_t>(now / 1'000'000);
        autopilot_.send_now(att);
        next_fast = now + 10'000'000;
      }
      if (transport_.has_remote() && now >= next_slow) {
        mavlink::SysStatus sys;
        sys.voltage_battery = 16200;
        sys.current_battery = 310;
        sys.battery_remaining = 87;
        autopilot_.send_now(sys);
        mavlink::ExtendedSysState ext;
        ext.landed_state = 1;
        autopilot_.send_now(ext);
        next_slow = now + 500'000'000;
      }
      transport_.wait_readable(std::chrono::milliseconds(1));
    }
  }

  transport::UdpTransport transport_;
  ScriptedAutopilot autopilot_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

}  // namespace osprey::testing
