// The scenario runner (osprey::scenario) without the `osprey scenario` command: the file, the
// planned jobs and their draws, and a sweep of the mock pick-and-place graph run and tabulated.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "osprey/scenario/runner.hpp"
#include "osprey/scenario/scenario.hpp"
#include "osprey/value.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace fs = std::filesystem;

scenario::Scenario mock_sweep() {
  return scenario::load_scenario(source_path("configs/scenarios/mock_pick_sweep.yaml"));
}

/// The numbers of a drawn flow list "[a, b, c]".
std::vector<double> drawn_numbers(const std::string& text) {
  std::vector<double> out;
  std::istringstream in(text.substr(1, text.size() - 2));
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::stod(item));
  return out;
}

TEST(ScenarioRunner, LoadsTheMockSweep) {
  const scenario::Scenario s = mock_sweep();
  EXPECT_EQ(s.name, "mock_pick_sweep");
  EXPECT_EQ(s.runs, 8);
  EXPECT_EQ(s.seed, 100u);
  ASSERT_EQ(s.variants.size(), 1u);
  EXPECT_EQ(s.variants[0].name, "manual");
  EXPECT_EQ(fs::weakly_canonical(s.variants[0].graph),
            fs::weakly_canonical(source_path("configs/graphs/mock_pick_and_place.yaml")));
  ASSERT_EQ(s.draws.size(), 2u);
  EXPECT_EQ(s.draws[0].key, "plant.initial_position");
  EXPECT_TRUE(s.draws[0].list);
  EXPECT_FALSE(s.draws[0].normal);
  EXPECT_EQ(s.draws[0].a, (std::vector<double>{-2.0, -0.5, 0.9}));
  EXPECT_EQ(s.metrics.size(), 4u);  // the default metrics
  EXPECT_EQ(s.success_key, "success");
}

TEST(ScenarioRunner, PlansSeededDrawsWithinTheirRangesTheSameEveryTime) {
  scenario::Scenario s = mock_sweep();
  s.runs = 3;
  TempDir a, b;
  const auto jobs = scenario::plan_jobs(s, a.path(), "/bin/osprey");
  const auto again = scenario::plan_jobs(s, b.path(), "/bin/osprey");
  ASSERT_EQ(jobs.size(), 3u);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_EQ(jobs[i].seed, 100u + i);
    EXPECT_EQ(jobs[i].out, a.path() / "runs" / "manual" / std::to_string(i));
    EXPECT_TRUE(fs::is_directory(jobs[i].out));
    EXPECT_EQ(jobs[i].args[0], "/bin/osprey");
    EXPECT_NE(std::find(jobs[i].args.begin(), jobs[i].args.end(), "seed=" + std::to_string(100 + i)),
              jobs[i].args.end());
    EXPECT_EQ(jobs[i].drawn, again[i].drawn);
    const std::vector<double> p = drawn_numbers(jobs[i].drawn.at("plant.initial_position"));
    ASSERT_EQ(p.size(), 3u);
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_GE(p[c], s.draws[0].a[c]);
      EXPECT_LE(p[c], s.draws[0].b[c]);
    }
    const std::string set = "plant.initial_position=" + jobs[i].drawn.at("plant.initial_position");
    EXPECT_NE(std::find(jobs[i].args.begin(), jobs[i].args.end(), set), jobs[i].args.end());
  }
  EXPECT_NE(jobs[0].drawn, jobs[1].drawn);
}

TEST(ScenarioRunner, RunsAndTabulatesTheMockSweep) {
  scenario::Scenario s = mock_sweep();
  s.runs = 2;
  TempDir dir;
  scenario::RunOptions options;
  options.executable = OSPREY_CLI;
  options.out = dir.path();
  options.parallel = 2;
  std::ostringstream report;
  const scenario::ScenarioResult r = scenario::run_scenario(s, options, report);
  ASSERT_EQ(r.jobs.size(), 2u);
  EXPECT_EQ(r.exit_codes, (std::vector<int>{0, 0})) << read_file(r.jobs[0].out / "stderr.txt");
  ASSERT_EQ(r.variants.size(), 1u);
  EXPECT_EQ(r.variants[0].runs, 2);
  EXPECT_EQ(r.variants[0].success, 2);
  EXPECT_EQ(r.without_summary(), 0);
  EXPECT_EQ(r.variants[0].values.at("time_to_grasp_s").size(), 2u);
  EXPECT_GT(r.variants[0].sim_time_s, 0.0);
  EXPECT_NE(report.str().find("manual: success 2/2"), std::string::npos) << report.str();
  const std::string results = read_file(dir.path() / "results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 3) << results;  // header + 2 runs
  EXPECT_NE(read_file(dir.path() / "table.md").find("| manual | 2 | 100.0% |"), std::string::npos);
}

TEST(ScenarioRunner, ARefusedGraphIsARunWithoutASummary) {
  scenario::Scenario s = mock_sweep();
  s.runs = 1;
  s.sets = {"no_such_node.x=1"};
  TempDir dir;
  scenario::RunOptions options;
  options.executable = OSPREY_CLI;
  options.out = dir.path();
  std::ostringstream report;
  const scenario::ScenarioResult r = scenario::run_scenario(s, options, report);
  EXPECT_EQ(r.exit_codes, (std::vector<int>{2}));
  EXPECT_EQ(r.without_summary(), 1);
  EXPECT_EQ(r.variants[0].success, 0);
  EXPECT_NE(read_file(r.jobs[0].out / "stderr.txt").find("override names unknown node 'no_such_node'"),
            std::string::npos);
  EXPECT_NE(report.str().find("1 runs without a summary"), std::string::npos) << report.str();
}

TEST(ScenarioRunner, QuantilesInterpolate) {
  EXPECT_DOUBLE_EQ(scenario::quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(scenario::quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, 0.9), 10.0);
  EXPECT_TRUE(std::isnan(scenario::quantile({}, 0.5)));
}

}  // namespace
}  // namespace osprey::test
