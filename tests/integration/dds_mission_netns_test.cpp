// The split pick-and-place between two network namespaces that the test creates (a veth pair in
// 198.18.0.0/15, tc netem 50 ms delay and 5 % loss on both ends), each process bound to its veth
// by configs/dds/two_host_{air,ground}.yaml (interfaces and explicit peers, multicast off): the
// mission still succeeds. Skipped where namespaces cannot be made (not root, no CAP_NET_ADMIN).
#include <gtest/gtest.h>
#include <unistd.h>

#include "../dds/dds_test_support.hpp"
#include "../dds/deployed_mission.hpp"
#include "../dds/netns_pair.hpp"

namespace osprey::test {
namespace {

using namespace std::chrono_literals;

/// Runs the split mission between two fresh namespaces (with `netem` on both veth ends).
void run_between_namespaces(const std::string& netem, const std::string& vehicle_id) {
  if (auto why = NetnsPair::unavailable()) GTEST_SKIP() << *why;
  std::unique_ptr<NetnsPair> net;
  try {
    net = std::make_unique<NetnsPair>(netem);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "cannot set up the namespaces" << (netem.empty() ? "" : " with tc netem (kernel module sch_netem)")
                 << " here: " << e.what();
  }
  const std::string configs = std::string(OSPREY_SOURCE_DIR) + "/configs/dds/";
  // The namespaces isolate the network: the domain id need not differ from other tests, but does.
  const auto env = deploy_env(kDomainMissionNetns, vehicle_id + "_" + std::to_string(::getpid()));
  std::string addr;
  ASSERT_EQ(shell(ip_tool() + " -n " + net->ground() + " -4 addr show", &addr), 0) << addr;
  ASSERT_NE(addr.find("198.18.0.2/30"), std::string::npos) << addr;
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
    // DDS went over the veth: the processes were bound to 198.18.0.x by the deploy configs.
    EXPECT_NE(ground.log().find("adopted the clock of process 'air'"), std::string::npos) << ground.log();
  }
  const std::string air_ns = net->air();
  net.reset();
  std::string list;
  shell(ip_tool() + " netns list", &list);
  EXPECT_EQ(list.find(air_ns), std::string::npos) << list;
}

TEST(DdsMissionNetns, PickAndPlaceSucceedsOverADelayedLossyLinkBetweenNamespaces) {
  run_between_namespaces("delay 50ms loss 5%", "netem");
}

// The same without netem: the namespaces, the veth and the deploy configs alone (runs where the
// kernel has no sch_netem).
TEST(DdsMissionNetns, PickAndPlaceSucceedsBetweenNamespaces) { run_between_namespaces("", "netns"); }

}  // namespace
}  // namespace osprey::test
