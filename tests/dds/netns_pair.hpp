// Two network namespaces joined by a veth pair in 198.18.0.0/15 (RFC 2544 test range), created
// by a test for itself: air 198.18.0.1/30, ground 198.18.0.2/30 (the addresses of
// configs/dds/two_host_*.yaml), optionally with tc netem on both ends. Removed by the destructor
// (RAII), by a SIGINT/SIGTERM/SIGABRT handler (the trap), and namespaces left by a killed earlier
// run (their pid is gone) are removed before new ones are made.
#pragma once

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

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

  /// Throws std::runtime_error naming the failing command. `netem` e.g. "delay 50ms loss 5%".
  explicit NetnsPair(const std::string& netem = "") {
    remove_stale();
    const std::string id = std::to_string(::getpid());
    air_ = "ospa" + id;
    ground_ = "ospg" + id;
    register_trap(air_, ground_);
    try {
      create(netem, id);
    } catch (...) {
      remove(air_, ground_);  // the destructor does not run for a constructor that throws
      throw;
    }
  }
  ~NetnsPair() { remove(air_, ground_); }
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  const std::string& air() const { return air_; }
  const std::string& ground() const { return ground_; }
  /// argv prefix that runs a command inside `ns`.
  static std::vector<std::string> exec_in(const std::string& ns) { return {ip_tool(), "netns", "exec", ns}; }

 private:
  void create(const std::string& netem, const std::string& id) {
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
    remove(trap_air_, trap_ground_);
    raise(sig);
  }

  std::string air_, ground_;
};

}  // namespace osprey::test
