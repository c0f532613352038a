// osprey model info / eval / simulate, and the quadrotor_arm plugin through the real loader.
#include <gtest/gtest.h>

#include <list>
#include <nlohmann/json.hpp>
#include <random>

#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

using Json = nlohmann::json;
const std::vector<std::string> kModels = {"quadrotor_arm", "quadrotor", "hexarotor_arm"};

std::string model_path(const std::string& name) { return source_path("configs/models/" + name + ".yaml").string(); }

Json run_json(const std::string& args) {
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
  return Json::parse(r.output);
}

std::string join(const Json& numbers) {
  std::string out;
  for (const auto& x : numbers) out += (out.empty() ? "" : " ") + x.dump();  // round-trip precision
  return out;
}

TEST(ModelCli, InfoGivesSizesMassesAndTheControlMatrix) {
  const Json j = run_json("model info --model " + model_path("quadrotor_arm"));
  EXPECT_EQ(j["nv"], 8);
  EXPECT_EQ(j["nu"], 6);
  EXPECT_NEAR(j["mass"].get<double>(), 1.63, 1e-12);
  EXPECT_EQ(j["B"].size(), 8u);
  EXPECT_EQ(j["rotors"].size(), 4u);
  EXPECT_EQ(j["tip_frame"], "gripper_tip");
  EXPECT_EQ(j["thrust_curve"]["thr_mdl_fac"].get<double>(), 0.3);
  EXPECT_NEAR(j["thrust_curve"]["max_thrust"].get<double>(), 4 * 1.4e-5 * 1070.0 * 1070.0, 1e-12);
  for (const auto& name : {"hexarotor_arm", "quadrotor"}) {
    const Json k = run_json(std::string("model info --model ") + model_path(name));
    EXPECT_EQ(k["nu"].get<int>(), k["rotors"].size() + (k["nv"].get<int>() - 6)) << name;
  }
}

TEST(ModelCli, HoverInputGivesZeroAcceleration) {
  for (const auto& name : kModels) {
    const Json info = run_json("model info --model " + model_path(name));
    const int n = info["nv"].get<int>() - 6;
    // The neutral joint angles are the lower limits clamped from zero: take them from the joints.
    std::string q = "0.3 -0.2 1.5 1 0 0 0";
    for (const auto& b : info["bodies"])
      if (b.contains("joint")) {
        const double lo = b["joint"]["lower"].is_null() ? -1e300 : b["joint"]["lower"].get<double>();
        const double hi = b["joint"]["upper"].is_null() ? 1e300 : b["joint"]["upper"].get<double>();
        q += " " + std::to_string(std::clamp(0.0, lo, hi));
      }
    std::string v = "0 0 0 0 0 0";
    for (int i = 0; i < n; ++i) v += " 0";
    const Json e = run_json("model eval --model " + model_path(name) + " --q \"" + q + "\" --v \"" + v + "\" --u \"" +
                            join(info["hover_u"]) + "\"");
    for (const auto& a : e["vdot"]) EXPECT_NEAR(a.get<double>(), 0.0, 1e-5) << name;
    EXPECT_EQ(e["M"].size(), static_cast<std::size_t>(6 + n));
    EXPECT_EQ(e["tip"]["quaternion"].size(), 4u);
  }
}

TEST(ModelCli, SimulateFallsFreelyWithoutThrust) {
  TempDir dir;
  const auto csv = dir.path() / "traj.csv";
  const Json j = run_json("model simulate --model " + model_path("quadrotor") +
                          " --q \"0 0 10 1 0 0 0\" --v \"0 0 0 0 0 0\" --u \"0 0 0 0\" --dt 0.001 --steps 1000 --csv " +
                          csv.string());
  // Semi-implicit Euler: z = 10 - g dt^2 K(K+1)/2.
  EXPECT_NEAR(j["q"][2].get<double>(), 10.0 - 9.81 * 1e-6 * 1000 * 1001 / 2, 1e-9);
  EXPECT_NEAR(j["v"][5].get<double>(), -9.81, 1e-9);
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 1.0);
  const std::string text = read_file(csv);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1002);
}

TEST(ModelCli, BadInputIsAClearErrorWithExitTwo) {
  const std::string m = model_path("quadrotor_arm");
  const struct {
    std::string args, fragment;
  } cases[] = {
      {"model info --model /no/such/model.yaml", "/no/such/model.yaml"},
      {"model eval --model " + m + " --q \"0 0 1 1 0 0 0 1.5\" --v \"0 0 0 0 0 0 0 0\"",
       "--q: expected 9 numbers (px py pz qw qx qy qz r1 .. r2), got 8"},
      {"model eval --model " + m + " --q \"0 0 nan 1 0 0 0 1.5 0\" --v \"0 0 0 0 0 0 0 0\"",
       "--q: element 3 'nan' is not a finite number"},
      {"model eval --model " + m + " --q \"0 0 1 0 0 0 0 1.5 0\" --v \"0 0 0 0 0 0 0 0\"",
       "quaternion (qw qx qy qz) is zero"},
      {"model eval --model " + m + " --q \"0 0 1 1 0 0 0 1.5 0\" --v \"0 0 0 0 0 0 0 x\"", "--v: element 8 'x'"},
      {"model eval --model " + m + " --q \"0 0 1 1 0 0 0 1.5 0\" --v \"0 0 0 0 0 0 0 0\" --u \"1 2\"",
       "--u: expected 6 numbers"},
      {"model simulate --model " + m +
           " --q \"0 0 1 1 0 0 0 1.5 0\" --v \"0 0 0 0 0 0 0 0\" --u \"0 0 0 0 0 0\" --dt -1 --steps 3",
       "--dt"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << "\n" << r.output;
  }
}

// ---- the plugin ------------------------------------------------------------------------------

TEST(QuadrotorArmPlugin, LoadsEveryShippedModelAndItsJacobiansMatchFiniteDifferences) {
  PluginLoader loader({::osprey::test::built_plugins()});
  StandaloneContext context(loader);
  for (const auto& name : kModels) {
    Value spec = load_yaml_string("plugin: quadrotor_arm\nparams: {model: " + model_path(name) + "}\n", "spec");
    PluginPtr<DynamicsModel> model = context.plugins().create<DynamicsModel>(spec, context);
    ASSERT_TRUE(model->floating_base());
    const int n = model->nv() - 6;
    EXPECT_EQ(model->nx(), 13 + 2 * n);
    EXPECT_EQ(model->ndx(), 12 + 2 * n);
    EXPECT_GE(model->frame_index("gripper_tip") + (name == "quadrotor" ? 1 : 0), 0) << name;
    auto data = model->create_data();
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x(model->nx()), dx(model->ndx()), u(model->nu());
      model->neutral(x);
      for (int i = 0; i < model->ndx(); ++i) dx[i] = 0.3 * uni(rng);
      model->integrate(x, dx, x);
      for (int i = 0; i < model->nu(); ++i)
        u[i] = model->u_min()[i] + (0.5 + 0.4 * uni(rng)) * (model->u_max()[i] - model->u_min()[i]);
      // integrate and difference are inverse to each other on the flat state.
      Eigen::VectorXd back(model->ndx()), x2(model->nx());
      model->integrate(x, dx, x2);
      model->difference(x, x2, back);
      EXPECT_LT((back - dx).norm(), 1e-9 * (1 + dx.norm())) << name;
      Eigen::MatrixXd A(model->ndx(), model->ndx()), B(model->ndx(), model->nu());
      Eigen::MatrixXd Af(model->ndx(), model->ndx()), Bf(model->ndx(), model->nu());
      model->linearize(x, u, 0.01, A, B, *data);
      model->linearize_finite_difference(x, u, 0.01, Af, Bf, *data);
      EXPECT_LT((A - Af).norm(), 1e-6 * (1 + A.norm())) << name << " A";
      EXPECT_LT((B - Bf).norm(), 1e-6 * (1 + B.norm())) << name << " B";
      EXPECT_TRUE(A.allFinite() && B.allFinite());
    }
  }
}

TEST(QuadrotorArmPlugin, BadModelPathIsAnInputErrorNamingTheParameter) {
  PluginLoader loader({::osprey::test::built_plugins()});
  StandaloneContext context(loader);
  Value spec = load_yaml_string(
      "plugin: quadrotor_arm\nparams: {model: " + source_path("tests/invalid/models/malformed.yaml").string() + "}\n",
      "spec.yaml");
  try {
    context.plugins().create<DynamicsModel>(spec, context);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.yaml:2:17: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed.yaml:4:9: YAML syntax error"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace osprey::test
