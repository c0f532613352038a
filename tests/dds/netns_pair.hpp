// Two network namespaces joined by a link in 198.18.0.0/15 (RFC 2544 test range), created by a
// test for itself: air 198.18.0.1, ground 198.18.0.2 (the addresses of configs/dds/two_host_*.yaml),
// multicast off. The link is a veth pair (/30), optionally with tc netem on both ends, or, where
// the kernel has no sch_netem, two TUN devices joined by osprey_link_emulator (tests/tools/), which
// delays and drops in user space what netem would in the kernel. Removed by the destructor
// (RAII), by a SIGINT/SIGTERM/SIGABRT handler (the trap), and namespaces left by a killed earlier
// run (their pid is gone) are removed before new ones are made.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "../integration/test_support.hpp"
#include "child_process.hpp"

namespace osprey::test {

inline std::string ip_tool() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
    if (::access(p, X_OK) == 0) return p;
  return "";
}

/// Runs a shell command; its exit code, stdout+stderr in `output`.
inline int shell(const std::string& command, std::string* output = nullptr) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf{};
  std::string out;
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class NetnsPair {
 public:
  /// Why namespaces cannot be made here (not root, no CAP_NET_ADMIN, no ip, no netem), or nullopt.
  static std::optional<std::string> unavailable() {
    if (ip_tool().empty()) return "no 'ip' tool (iproute2) on this machine";
    std::string out;
    const std::string probe = "osprobe" + std::to_string(::getpid());
    if (shell(ip_tool() + " netns add " + probe, &out) != 0)
      return "cannot create network namespaces (needs root or CAP_NET_ADMIN; uid " + std::to_string(::geteuid()) +
             "): " + out;
    shell(ip_tool() + " netns del " + probe);
    return std::nullopt;
  }

  /// Whether `tc netem` works in a namespace here (the kernel has sch_netem); why not, or nullopt.
  static std::optional<std::string> netem_unavailable() {
    const std::string probe = "osprobe" + std::to_string(::getpid());
    std::string out;
    if (shell(ip_tool() + " netns add " + probe, &out) != 0) return "cannot create a namespace: " + out;
    const int rc = shell("tc -n " + probe + " qdisc add dev lo root netem delay 1ms", &out);
    shell(ip_tool() + " netns del " + probe);
    while (!out.empty() && std::isspace(static_cast<unsigned char>(out.back()))) out.pop_back();
    if (rc != 0) return "tc netem does not work here (kernel module sch_netem): " + out;
    return std::nullopt;
  }

  /// Why TUN devices cannot be made here (no /dev/net/tun), or nullopt: the emulated link needs them.
  static std::optional<std::string> tun_unavailable() {
    const int fd = ::open("/dev/net/tun", O_RDWR | O_CLOEXEC);
    if (fd < 0) return std::string("cannot open /dev/net/tun (TUN devices): ") + std::strerror(errno);
    ::close(fd);
    return std::nullopt;
  }

  /// The user-space link: osprey_link_emulator at `program`, `delay_ms` and `loss` each way.
  struct EmulatedLink {
    std::string program;
    double delay_ms = 0.0;
    double loss = 0.0;
    std::uint64_t seed = 1;
  };

  /// Throws std::runtime_error naming the failing command. `netem` e.g. "delay 50ms loss 5%".
  explicit NetnsPair(const std::string& netem = "") {
    init([&](const std::string& id) { create_veth(netem, id); });
  }
  explicit NetnsPair(const EmulatedLink& link) {
    init([&](const std::string& id) { create_emulated(link, id); });
  }
  ~NetnsPair() {
    trap_emulator_ = 0;
    emulator_.reset();  // SIGTERM: its TUN devices go with it
    remove(air_, ground_);
    if (!emulator_log_.empty()) std::filesystem::remove(emulator_log_);
  }
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  const std::string& air() const { return air_; }
  const std::string& ground() const { return ground_; }
  /// argv prefix that runs a command inside `ns`.
  static std::vector<std::string> exec_in(const std::string& ns) { return {ip_tool(), "netns", "exec", ns}; }

  /// Cuts the emulated link (every packet dropped) or restores it.
  void cut_link(bool cut) {
    if (!emulator_) throw std::logic_error("cut_link needs an emulated link");
    emulator_->signal(cut ? SIGUSR1 : SIGUSR2);
  }

  /// Stops the emulator (if the link is emulated) and returns its report: per direction the
  /// packets forwarded, dropped and over the limit.
  std::string stop_emulator() {
    if (!emulator_) return "";
    trap_emulator_ = 0;
    emulator_->stop();
    emulator_.reset();
    return read_file(emulator_log_);
  }

 private:
  template <typename Create>
  void init(Create create) {
    remove_stale();
    const std::string id = std::to_string(::getpid());
    air_ = "ospa" + id;
    ground_ = "ospg" + id;
    register_trap(air_, ground_);
    try {
      create(id);
    } catch (...) {
      emulator_.reset();
      remove(air_, ground_);  // the destructor does not run for a constructor that throws
      if (!emulator_log_.empty()) std::filesystem::remove(emulator_log_);
      throw;
    }
  }
  void create_emulated(const EmulatedLink& link, const std::string& id) {
    const std::string ip = ip_tool();
    const std::string ta = "ta" + id, tg = "tg" + id;
    run(ip + " netns add " + air_);
    run(ip + " netns add " + ground_);
    emulator_log_ = std::filesystem::temp_directory_path() / ("osprey_link_emulator_" + id + ".txt");
    emulator_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{link.program, "--a", air_ + ":" + ta, "--b", ground_ + ":" + tg, "--delay-ms",
                                 std::to_string(link.delay_ms), "--loss", std::to_string(link.loss), "--seed",
                                 std::to_string(link.seed), "--max-seconds", "600", "--parent",
                                 std::to_string(::getpid())},
        std::vector<std::string>{}, emulator_log_.string());
    const auto ready = emulator_->read_line(std::chrono::milliseconds(5000));
    if (!ready || *ready != "ready") {
      throw std::runtime_error("osprey_link_emulator did not start: " + read_file(emulator_log_));
    }
    trap_emulator_ = emulator_->pid();
    for (const auto& [ns, dev, self, peer] :
         {std::tuple{air_, ta, "198.18.0.1", "198.18.0.2"}, std::tuple{ground_, tg, "198.18.0.2", "198.18.0.1"}}) {
      run(ip + " -n " + ns + " link set dev lo up");
      // No IPv6 link-local address: nothing but the test's own traffic crosses the link.
      run(ip + " -n " + ns + " link set dev " + dev + " addrgenmode none");
      run(ip + " -n " + ns + " addr add " + self + " peer " + peer + " dev " + dev);
      run(ip + " -n " + ns + " link set dev " + dev + " multicast off up");
    }
  }
  void create_veth(const std::string& netem, const std::string& id) {
    const std::string ip = ip_tool();
    const std::string va = "va" + id, vg = "vg" + id;
    run(ip + " netns add " + air_);
    run(ip + " netns add " + ground_);
    run(ip + " link add " + va + " netns " + air_ + " type veth peer name " + vg + " netns " + ground_);
    run(ip + " -n " + air_ + " addr add 198.18.0.1/30 dev " + va);
    run(ip + " -n " + ground_ + " addr add 198.18.0.2/30 dev " + vg);
    for (const auto& [ns, dev] : {std::pair{air_, va}, std::pair{ground_, vg}}) {
      run(ip + " -n " + ns + " link set dev lo up");
      run(ip + " -n " + ns + " link set dev " + dev + " multicast off up");
      if (!netem.empty()) run("tc -n " + ns + " qdisc add dev " + dev + " root netem " + netem);
    }
  }
  static void run(const std::string& command) {
    std::string out;
    if (shell(command, &out) != 0) throw std::runtime_error("'" + command + "' failed: " + out);
  }
  static void remove(const std::string& a, const std::string& g) {
    // Deleting a namespace deletes the veth end inside it, and with it its peer.
    if (!a.empty()) shell(ip_tool() + " netns del " + a);
    if (!g.empty()) shell(ip_tool() + " netns del " + g);
  }
  /// Namespaces ospa<pid> / ospg<pid> of processes that no longer exist.
  static void remove_stale() {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/var/run/netns", ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() < 5 || (name.rfind("ospa", 0) != 0 && name.rfind("ospg", 0) != 0)) continue;
      const std::string pid = name.substr(4);
      if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (!std::filesystem::exists("/proc/" + pid)) shell(ip_tool() + " netns del " + name);
    }
  }
  // The trap: a fatal signal removes the namespaces before the process dies.
  static inline char trap_air_[32] = {}, trap_ground_[32] = {};
  static inline volatile pid_t trap_emulator_ = 0;
  static void register_trap(const std::string& a, const std::string& g) {
    std::snprintf(trap_air_, sizeof trap_air_, "%s", a.c_str());
    std::snprintf(trap_ground_, sizeof trap_ground_, "%s", g.c_str());
    for (int sig : {SIGINT, SIGTERM, SIGABRT, SIGSEGV}) {
      struct sigaction sa {};
      sa.sa_handler = &NetnsPair::on_signal;
      sa.sa_flags = static_cast<int>(SA_RESETHAND);
      sigaction(sig, &sa, nullptr);
    }
  }
  static void on_signal(int sig) {
    if (trap_emulator_ > 0) kill(trap_emulator_, SIGKILL);  // its TUN fds would keep the namespaces alive
    remove(trap_air_, trap_ground_);
    raise(sig);
  }

  std::string air_, ground_;
  std::unique_ptr<ChildProcess> emulator_;
  std::filesystem::path emulator_log_;
};

}  // namespace osprey::test
