// The split pick-and-place between two network namespaces that the test creates, each process
// bound to its end by configs/dds/two_host_{air,ground}.yaml (interfaces and explicit peers,
// multicast off): the mission succeeds over a plain veth pair, and over a link that delays every
// packet 50 ms and drops 5 % in each direction. That link is tc netem on the veth where the kernel
// has sch_netem, and osprey_link_emulator (TUN devices, the same delay and loss in user space)
// where it has not. Skipped where namespaces cannot be made (not root, no CAP_NET_ADMIN).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <algorithm>
#include <cstring>
#include <optional>
#include <regex>

#include "../dds/dds_test_support.hpp"
#include "../dds/deployed_mission.hpp"
#include "../dds/netns_pair.hpp"

namespace osprey::test {
namespace {

using namespace std::chrono_literals;

/// Why an emulated link cannot be made here (no namespaces, no TUN devices), or nullopt. Past
/// this probe, a failure to set one up fails the test.
std::optional<std::string> emulated_link_unavailable() {
  if (auto why = NetnsPair::unavailable()) return why;
  return NetnsPair::tun_unavailable();
}

std::string shell_join(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) out += (out.empty() ? "" : " ") + a;
  return out;
}

/// Packets forwarded and dropped per direction, from osprey_link_emulator's report.
struct LinkCounts {
  long forwarded = 0, dropped = 0;
};
std::vector<LinkCounts> parse_emulator_report(const std::string& report) {
  std::vector<LinkCounts> out;
  const std::regex line(R"((\d+) forwarded, (\d+) dropped)");
  for (auto it = std::sregex_iterator(report.begin(), report.end(), line); it != std::sregex_iterator(); ++it)
    out.push_back({std::stol((*it)[1]), std::stol((*it)[2])});
  return out;
}

/// The namespaces for a link with `delay_ms` and `loss` each way (netem or the emulator), or
/// without impairment when both are zero; `how` says which was made. Throws if it cannot be made.
std::unique_ptr<NetnsPair> make_pair(double delay_ms, double loss, std::string& how) {
  if (delay_ms == 0.0 && loss == 0.0) {
    how = "veth";
    return std::make_unique<NetnsPair>();
  }
  if (auto why = NetnsPair::netem_unavailable()) {
    how = "osprey_link_emulator (" + *why + ")";
    if (auto no_tun = NetnsPair::tun_unavailable()) throw std::runtime_error(*why + "; and " + *no_tun);
    return std::make_unique<NetnsPair>(NetnsPair::EmulatedLink{OSPREY_LINK_EMULATOR, delay_ms, loss, 7});
  }
  how = "tc netem";
  char netem[64];
  std::snprintf(netem, sizeof netem, "delay %gms loss %g%%", delay_ms, 100.0 * loss);
  return std::make_unique<NetnsPair>(std::string(netem));
}

/// Runs the split mission between two fresh namespaces joined by a link with `delay_ms` and `loss`.
void run_between_namespaces(double delay_ms, double loss, const std::string& vehicle_id) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  if (auto why = NetnsPair::unavailable()) GTEST_SKIP() << *why;
  if (delay_ms > 0.0 || loss > 0.0)
    if (auto no_netem = NetnsPair::netem_unavailable())
      if (auto no_tun = NetnsPair::tun_unavailable()) GTEST_SKIP() << *no_netem << "; and " << *no_tun;
  std::string how;
  std::unique_ptr<NetnsPair> net = make_pair(delay_ms, loss, how);  // throws (fails) past the probes
  std::printf("link: %s\n", how.c_str());
  const std::string configs = std::string(OSPREY_SOURCE_DIR) + "/configs/dds/";
  // The namespaces isolate the network: the domain id need not differ from other tests, but does.
  const auto env = deploy_env(kDomainMissionNetns, unique_vehicle(vehicle_id));
  std::string addr;
  ASSERT_EQ(shell(ip_tool() + " -n " + net->ground() + " -4 addr show", &addr), 0) << addr;
  ASSERT_NE(addr.find("198.18.0.2"), std::string::npos) << addr;
  {
    DeployedProcess air("air", env, {"--dds-config", configs + "two_host_air.yaml"}, NetnsPair::exec_in(net->air()));
    DeployedProcess ground("ground", env, {"--dds-config", configs + "two_host_ground.yaml"},
                           NetnsPair::exec_in(net->ground()));
    ASSERT_EQ(ground.wait(std::chrono::seconds(60)), 0) << ground.log();
    ASSERT_EQ(air.wait(std::chrono::seconds(20)), 0) << air.log();
    const auto g = ground.summary(), a = air.summary();
    EXPECT_EQ(g["success"], true) << g.dump(2);
    EXPECT_EQ(g["placed"], true);
    EXPECT_EQ(g["link"]["air"]["losses"], 0) << g.dump(2);
    EXPECT_EQ(a["failsafe_holds"], 0) << a.dump(2);
    EXPECT_LT(a["object_distance_to_place"].get<double>(), 0.05);
    std::printf("mission: success %s, grasp at %.2f s, tip error %.1f mm, placement error %.1f mm\n",
                g["success"].dump().c_str(), g.value("time_to_grasp_s", -1.0),
                1e3 * g.value("tip_error_at_grasp_m", -1.0), 1e3 * g.value("placement_error_m", -1.0));
    // DDS went over the link: the processes were bound to 198.18.0.x by the deploy configs.
    EXPECT_NE(ground.log().find("adopted the clock of process 'air'"), std::string::npos) << ground.log();
  }
  if (how.rfind("osprey_link_emulator", 0) == 0) {
    // The mission's traffic went through the emulator both ways, and it dropped some of it.
    const std::string report = net->stop_emulator();
    std::printf("%s", report.c_str());
    const auto counts = parse_emulator_report(report);
    ASSERT_EQ(counts.size(), 2u) << report;
    for (const LinkCounts& c : counts) {
      EXPECT_GT(c.forwarded, 1000) << report;
      EXPECT_GT(c.dropped, 0) << report;
    }
  }
  const std::string air_ns = net->air();
  net.reset();
  std::string list;
  shell(ip_tool() + " netns list", &list);
  EXPECT_EQ(list.find(air_ns), std::string::npos) << list;
}

TEST(DdsMissionNetns, PickAndPlaceSucceedsOverADelayedLossyLinkBetweenNamespaces) {
  run_between_namespaces(50.0, 0.05, "lossy");
}

// The same without delay and loss: the namespaces, the veth and the deploy configs alone.
TEST(DdsMissionNetns, PickAndPlaceSucceedsBetweenNamespaces) { run_between_namespaces(0.0, 0.0, "netns"); }

// The link is cut while the vehicle carries the object, and the ground process stays up: the
// vehicle holds on board within the timeout, the ground's mission pauses instead of judging the
// mission on stale data, and when the link is back both wait for an explicit resume command, after
// which the mission completes.
TEST(DdsMissionNetns, ACutLinkHoldsTheVehicleAndPausesTheGroundUntilAResume) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  if (auto why = emulated_link_unavailable()) GTEST_SKIP() << *why;
  NetnsPair net(NetnsPair::EmulatedLink{OSPREY_LINK_EMULATOR, 1.0, 0.0, 3});
  const std::string configs = std::string(OSPREY_SOURCE_DIR) + "/configs/dds/";
  const std::string vehicle = unique_vehicle("cut");
  const auto env = deploy_env(kDomainMissionNetns, vehicle);
  DeployedProcess air("air", env, {"--dds-config", configs + "two_host_air.yaml"}, NetnsPair::exec_in(net.air()));
  DeployedProcess ground("ground", env, {"--dds-config", configs + "two_host_ground.yaml"},
                         NetnsPair::exec_in(net.ground()));
  ASSERT_TRUE(ground.wait_for_log("phase retrieve -> place", 40s)) << ground.log() << air.log();
  // Cut at the start of the 3 s place phase; only what the logs say after the cut counts.
  std::size_t air_from = air.log().size(), ground_from = ground.log().size();
  net.cut_link(true);
  ASSERT_TRUE(air.wait_for_log("link lost", 5s, air_from)) << air.log();
  ASSERT_TRUE(ground.wait_for_log("link to the vehicle lost in place", 5s, ground_from)) << ground.log();
  std::this_thread::sleep_for(1500ms);
  air_from = air.log().size();
  ground_from = ground.log().size();
  net.cut_link(false);
  ASSERT_TRUE(ground.wait_for_log("link to process 'air' up again", 5s, ground_from)) << ground.log();
  ASSERT_TRUE(air.wait_for_log("link to process 'ground' up again", 5s, air_from)) << air.log();
  // The ground station sees the vehicle's hold in its heartbeats.
  ASSERT_TRUE(ground.wait_for_log("process 'air' reports hold (its on-board failsafe holds)", 5s, ground_from))
      << ground.log();
  // The link is back, but neither side goes on without the command.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(air.log().find("resume commanded"), std::string::npos) << air.log();
  EXPECT_EQ(ground.log().find("resume commanded"), std::string::npos) << ground.log();
  std::string out;
  const std::string resume = shell_join(NetnsPair::exec_in(net.ground())) + " " + OSPREY_CLI + " mission resume " +
                             kSplitGraph + " --domain " + std::to_string(kDomainMissionNetns) + " --vehicle " +
                             vehicle + " --dds-config " + configs + "two_host_ground.yaml";
  ASSERT_EQ(shell(resume, &out), 0) << out;
  ASSERT_EQ(ground.wait(60s), 0) << ground.log();
  ASSERT_EQ(air.wait(20s), 0) << air.log();
  const auto g = ground.summary(), a = air.summary();
  EXPECT_EQ(g["success"], true) << g.dump(2) << ground.log();
  EXPECT_EQ(g["placed"], true);
  EXPECT_EQ(g["mission_resumes"], 1);
  EXPECT_EQ(g["link"]["air"]["losses"], 1) << g.dump(2);
  EXPECT_EQ(g["link"]["air"]["mode"], "normal") << g.dump(2);
  EXPECT_NE(ground.log().find("process 'air' reports normal"), std::string::npos) << ground.log();
  EXPECT_NE(ground.log().find("the gripper holds the object: place"), std::string::npos) << ground.log();
  EXPECT_EQ(a["failsafe_holds"], 1) << a.dump(2);
  EXPECT_EQ(a["failsafe_resumes"], 1);
  EXPECT_EQ(a["link"]["ground"]["losses"], 1) << a.dump(2);
  EXPECT_LT(a["object_distance_to_place"].get<double>(), 0.05);
  const auto counts = parse_emulator_report(net.stop_emulator());
  ASSERT_EQ(counts.size(), 2u);
}

/// A UDP socket bound to `address`:`port` inside the namespace `ns` (the calling thread enters it
/// for the socket() call only: a socket stays in the namespace it was made in).
int socket_in(const std::string& ns, const char* address, std::uint16_t port) {
  const int self = open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
  const int target = open(("/var/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
  if (self < 0 || target < 0 || setns(target, CLONE_NEWNET) != 0) {
    if (self >= 0) close(self);
    if (target >= 0) close(target);
    throw std::runtime_error("cannot enter " + ns);
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  inet_pton(AF_INET, address, &a.sin_addr);
  const int bound = bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  const bool back = setns(self, CLONE_NEWNET) == 0;
  close(self);
  close(target);
  if (fd >= 0 && (bound != 0 || !back)) close(fd);
  if (fd < 0 || bound != 0 || !back)
    throw std::runtime_error("cannot bind a UDP socket to " + std::string(address) + " in " + ns);
  return fd;
}

// The emulator does what netem would: every datagram from the air namespace arrives in the ground
// namespace no sooner than 50 ms later, and about 5 % never arrive.
TEST(DdsLinkEmulator, DelaysAndDropsDatagramsBetweenNamespacesLikeNetem) {
  if (auto why = emulated_link_unavailable()) GTEST_SKIP() << *why;
  NetnsPair net(NetnsPair::EmulatedLink{OSPREY_LINK_EMULATOR, 50.0, 0.05, 11});
  const int tx = socket_in(net.air(), "198.18.0.1", 0);
  const int rx = socket_in(net.ground(), "198.18.0.2", 9000);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(9000);
  inet_pton(AF_INET, "198.18.0.2", &to.sin_addr);
  constexpr int kSent = 400;
  std::vector<double> delays_ms;
  const auto now_ns = [] { return std::chrono::steady_clock::now().time_since_epoch().count(); };
  const auto drain = [&](int timeout_ms) {
    pollfd p{rx, POLLIN, 0};
    while (poll(&p, 1, timeout_ms) > 0) {
      std::int64_t sent = 0;
      if (recv(rx, &sent, sizeof sent, 0) == sizeof sent)
        delays_ms.push_back(1e-6 * static_cast<double>(now_ns() - sent));
      timeout_ms = 0;
    }
  };
  int send_failures = 0;
  for (int i = 0; i < kSent; ++i) {
    const std::int64_t t = now_ns();
    if (sendto(tx, &t, sizeof t, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) !=
        static_cast<ssize_t>(sizeof t))
      ++send_failures;
    std::this_thread::sleep_for(1ms);
    drain(0);
  }
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  while (std::chrono::steady_clock::now() < deadline) drain(50);
  close(tx);
  close(rx);
  ASSERT_EQ(send_failures, 0);
  const auto counts = parse_emulator_report(net.stop_emulator());
  ASSERT_EQ(counts.size(), 2u);
  // Seeded: the same datagrams are dropped on every run (the link carries nothing else).
  EXPECT_EQ(counts[0].forwarded + counts[0].dropped, kSent);
  EXPECT_EQ(static_cast<long>(delays_ms.size()), counts[0].forwarded);
  EXPECT_GE(counts[0].dropped, kSent * 2 / 100);
  EXPECT_LE(counts[0].dropped, kSent * 9 / 100);
  ASSERT_FALSE(delays_ms.empty());
  std::sort(delays_ms.begin(), delays_ms.end());
  EXPECT_GE(delays_ms.front(), 50.0);
  EXPECT_LT(delays_ms[delays_ms.size() / 2], 70.0);  // about 51 ms here; the margin is for a loaded machine
}

}  // namespace
}  // namespace osprey::test
