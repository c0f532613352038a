// osprey_link_emulator: a point-to-point IP link between two network namespaces with a fixed
// one-way delay and random loss, for the DDS tests on kernels without sch_netem (tc netem).
//
//   osprey_link_emulator --a NS:DEV --b NS:DEV [--delay-ms 50] [--loss 0.05] [--seed 1]
//                        [--limit 1000] [--max-seconds 600] [--parent PID]
//
// It creates a TUN device DEV inside each namespace NS (it exists while the emulator runs), prints
// "ready" on stdout, and from then on moves every IP packet that one side's kernel sends into its
// TUN device to the other side's device, after `delay` and unless dropped (independently, with
// probability `loss`, like netem's "delay D loss P"). The caller addresses the devices
// (ip addr add 198.18.0.1 peer 198.18.0.2 dev DEV) and brings them up. Like netem, at most
// `limit` packets wait per direction; more are dropped. SIGUSR1 cuts the link (every packet is
// dropped, as over a radio out of range) and SIGUSR2 restores it. It stops on SIGTERM/SIGINT, when
// its parent dies (with --parent: also if that parent was already gone when it started), when a
// device fails, or after max-seconds, and prints what it forwarded and dropped on stderr.
//
// Written by hand: the kernel's netem is the packaged way to do this, and this tool exists for
// kernels built without it; no Debian package emulates a lossy link in user space.
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0, g_cut = 0;
void on_signal(int) { g_stop = 1; }
void on_cut(int sig) { g_cut = sig == SIGUSR1 ? 1 : 0; }

struct Options {
  std::string ns[2], dev[2];
  double delay_ms = 50.0;
  double loss = 0.05;
  std::uint64_t seed = 1;
  std::size_t limit = 1000;
  double max_seconds = 600.0;
  long parent = 0;  ///< exit at once unless this is the parent (it died before PR_SET_PDEATHSIG)
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "osprey_link_emulator: %s\n"
               "usage: osprey_link_emulator --a NS:DEV --b NS:DEV [--delay-ms MS] [--loss P] [--seed N] [--limit N] "
               "[--max-seconds S] [--parent PID]\n",
               why.c_str());
  std::exit(2);
}

double number(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !(v >= lo && v <= hi))
    usage(flag + " expects a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + text + "'");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  bool side[2] = {false, false};
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) usage(flag + " expects a value");
    const std::string value = argv[++i];
    if (flag == "--a" || flag == "--b") {
      const int k = flag == "--a" ? 0 : 1;
      const auto colon = value.find(':');
      if (colon == std::string::npos || colon == 0 || colon + 1 == value.size() || value.size() - colon - 1 >= IFNAMSIZ)
        usage(flag + " expects NAMESPACE:DEVICE (a device name of at most 15 characters), got '" + value + "'");
      o.ns[k] = value.substr(0, colon);
      o.dev[k] = value.substr(colon + 1);
      side[k] = true;
    } else if (flag == "--delay-ms") {
      o.delay_ms = number(flag, value, 0.0, 10000.0);
    } else if (flag == "--loss") {
      o.loss = number(flag, value, 0.0, 1.0);
    } else if (flag == "--seed") {
      o.seed = static_cast<std::uint64_t>(number(flag, value, 0.0, 1e15));
    } else if (flag == "--limit") {
      o.limit = static_cast<std::size_t>(number(flag, value, 1.0, 1e6));
    } else if (flag == "--max-seconds") {
      o.max_seconds = number(flag, value, 0.0, 86400.0);
    } else if (flag == "--parent") {
      o.parent = static_cast<long>(number(flag, value, 1.0, 4194304.0));
    } else {
      usage("unknown option '" + flag + "'");
    }
  }
  if (!side[0] || !side[1]) usage("both --a and --b are required");
  return o;
}

/// Opens a TUN device `dev` inside the namespace `ns` (/var/run/netns/NS, as `ip netns` makes).
/// The fd stays bound to that namespace after this thread returns to its own.
int open_tun(const std::string& ns, const std::string& dev) {
  const int self = open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
  const int target = open(("/var/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
  if (self < 0 || target < 0)
    throw std::runtime_error("cannot open network namespace '" + ns + "': " + std::strerror(errno));
  if (setns(target, CLONE_NEWNET) != 0)
    throw std::runtime_error("cannot enter namespace '" + ns + "': " + std::strerror(errno));
  const int fd = open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  const int open_errno = errno;
  ifreq req{};
  req.ifr_flags = IFF_TUN | IFF_NO_PI;
  std::snprintf(req.ifr_name, IFNAMSIZ, "%s", dev.c_str());
  const int made = fd >= 0 ? ioctl(fd, TUNSETIFF, &req) : -1;
  const int made_errno = errno;
  if (setns(self, CLONE_NEWNET) != 0)
    throw std::runtime_error(std::string("cannot return to own namespace: ") + std::strerror(errno));
  close(self);
  close(target);
  if (fd < 0) throw std::runtime_error(std::string("cannot open /dev/net/tun: ") + std::strerror(open_errno));
  if (made != 0)
    throw std::runtime_error("cannot create TUN device '" + dev + "' in '" + ns + "': " + std::strerror(made_errno));
  return fd;
}

struct Packet {
  Clock::time_point due;
  std::vector<std::uint8_t> bytes;
};

struct Direction {
  int from = -1, to = -1;
  std::deque<Packet> queue;  // constant delay: FIFO is delivery order
  std::uint64_t forwarded = 0, dropped = 0, overflow = 0, cut = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (o.parent != 0 && static_cast<long>(getppid()) != o.parent) {
    std::fprintf(stderr, "osprey_link_emulator: parent %ld is gone\n", o.parent);
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = &on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  struct sigaction cut {};
  cut.sa_handler = &on_cut;
  sigaction(SIGUSR1, &cut, nullptr);
  sigaction(SIGUSR2, &cut, nullptr);
  int fd[2];
  try {
    fd[0] = open_tun(o.ns[0], o.dev[0]);
    fd[1] = open_tun(o.ns[1], o.dev[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "osprey_link_emulator: %s\n", e.what());
    return 1;
  }
  std::printf("ready\n");
  std::fflush(stdout);

  std::array<Direction, 2> dir;
  dir[0].from = fd[0];
  dir[0].to = fd[1];
  dir[1].from = fd[1];
  dir[1].to = fd[0];
  std::mt19937_64 rng(o.seed);
  std::bernoulli_distribution drop(o.loss);
  const auto delay = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(o.delay_ms));
  const auto end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.max_seconds));
  std::vector<std::uint8_t> buffer(65536);

  while (!g_stop && Clock::now() < end) {
    // Sleep until a packet arrives or the next queued one is due.
    int timeout_ms = 100;
    const auto now = Clock::now();
    for (const Direction& d : dir)
      if (!d.queue.empty()) {
        const auto wait = std::chrono::duration_cast<std::chrono::microseconds>(d.queue.front().due - now).count();
        timeout_ms = std::min(timeout_ms, static_cast<int>(std::max<long long>(0, (wait + 999) / 1000)));
      }
    std::array<pollfd, 2> p{pollfd{fd[0], POLLIN, 0}, pollfd{fd[1], POLLIN, 0}};
    const int ready = poll(p.data(), p.size(), timeout_ms);
    if (ready < 0 && errno != EINTR) {
      std::perror("osprey_link_emulator: poll");
      return 1;
    }
    for (std::size_t k = 0; k < 2 && ready > 0; ++k) {
      if (p[k].revents & (POLLERR | POLLHUP | POLLNVAL)) {
        std::fprintf(stderr, "osprey_link_emulator: device %s in %s failed (poll events %#x)\n", o.dev[k].c_str(),
                     o.ns[k].c_str(), static_cast<unsigned>(p[k].revents));
        g_stop = 1;
        break;
      }
      if (!(p[k].revents & POLLIN)) continue;
      Direction& d = dir[k];
      while (true) {
        const ssize_t n = read(d.from, buffer.data(), buffer.size());
        if (n <= 0) break;
        if (g_cut) {
          ++d.cut;
        } else if (drop(rng)) {
          ++d.dropped;
        } else if (d.queue.size() >= o.limit) {
          ++d.overflow;
        } else {
          d.queue.push_back(
              Packet{Clock::now() + delay, std::vector<std::uint8_t>(buffer.begin(), buffer.begin() + n)});
        }
      }
    }
    const auto t = Clock::now();
    for (Direction& d : dir)
      while (!d.queue.empty() && d.queue.front().due <= t) {
        const Packet& pk = d.queue.front();
        if (write(d.to, pk.bytes.data(), pk.bytes.size()) == static_cast<ssize_t>(pk.bytes.size())) ++d.forwarded;
        d.queue.pop_front();
      }
  }
  for (std::size_t k = 0; k < 2; ++k)
    std::fprintf(stderr,
                 "osprey_link_emulator: %s -> %s: %llu forwarded, %llu dropped, %llu over the limit, %llu cut\n",
                 o.ns[k].c_str(), o.ns[1 - k].c_str(), static_cast<unsigned long long>(dir[k].forwarded),
                 static_cast<unsigned long long>(dir[k].dropped), static_cast<unsigned long long>(dir[k].overflow),
                 static_cast<unsigned long long>(dir[k].cut));
  close(fd[0]);
  close(fd[1]);
  return 0;
}
