// Parameter types and rules (descriptor.hpp): a list of vectors, "multiple of", and the typed
// defaults `osprey plugins --json` prints.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/params.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

/// validate_params of `yaml` against `schema`: the validated map, and the errors.
struct Validated {
  Value params;
  std::vector<std::string> errors;
};

Validated validate(const std::vector<ParamSpec>& schema, const std::string& yaml) {
  PluginLoader loader({});
  Validated out;
  out.params = validate_params(load_yaml_string(yaml, "p.yaml"), schema, "node 'n' (plugin 'p')",
                               SourceLocation{"p.yaml", 1, 1}, loader, out.errors);
  return out;
}

std::string joined(const std::vector<std::string>& errors) {
  std::string out;
  for (const auto& e : errors) out += e + "\n";
  return out;
}

TEST(ParamTypes, AListOfVectorsIsReadAsVectorsOfItsDimension) {
  const std::vector<ParamSpec> schema = {ParamSpec::vectors("waypoints", 3, {{{0, 0, 1}}}).range(-10, 10)};
  const Validated given = validate(schema, "waypoints: [[1, 2, 3], [4, 5, 6.5]]\n");
  ASSERT_TRUE(given.errors.empty()) << joined(given.errors);
  const Params p(given.params);
  EXPECT_EQ(p.get_vectors("waypoints"), (std::vector<std::vector<double>>{{1, 2, 3}, {4, 5, 6.5}}));
  EXPECT_TRUE(p.at("waypoints").as_list()[0].as_list()[0].kind() == Value::Kind::Double);  // ints as doubles
  const Validated defaulted = validate(schema, "{}\n");
  ASSERT_TRUE(defaulted.errors.empty()) << joined(defaulted.errors);
  EXPECT_EQ(Params(defaulted.params).get_vectors("waypoints"), (std::vector<std::vector<double>>{{0, 0, 1}}));
}

TEST(ParamTypes, AListOfVectorsNamesTheBadVectorAndNumber) {
  const std::vector<ParamSpec> schema = {ParamSpec::vectors("waypoints", 3).range(-10, 10).length(2)};
  const struct {
    std::string yaml, fragment;
  } cases[] = {
      {"waypoints: 3\n",
       "p.yaml:1:12: parameter 'waypoints' of node 'n' (plugin 'p') must be a list of vectors of 3 numbers, e.g. "
       "[[1, 2, 3], [4, 5, 6]], got 3"},
      {"waypoints: [[1, 2, 3], [4, 5]]\n", "vector 1 must be a list of 3 numbers, got [4, 5]"},
      {"waypoints: [[1, 2, 3], [4, x, 6]]\n", "vector 1[1] must be a finite number, got \"x\""},
      {"waypoints: [[1, 2, 3], [4, 50, 6]]\n", "vector 1[1] = 50 is out of range [-10, 10]"},
      {"waypoints: [[1, 2, 3]]\n", "parameter 'waypoints' of node 'n' (plugin 'p') must have 2 vectors, got 1"},
      {"{}\n", "is missing required parameter 'waypoints' (list of vectors)"},
  };
  for (const auto& c : cases) {
    const Validated v = validate(schema, c.yaml);
    EXPECT_NE(joined(v.errors).find(c.fragment), std::string::npos) << c.yaml << joined(v.errors);
  }
}

TEST(ParamTypes, MultipleOfHoldsForIntsDoublesAndListNumbers) {
  const std::vector<ParamSpec> schema = {ParamSpec::integer("block", 4).multiple_of(4),
                                         ParamSpec::real("period", 0.03).multiple_of(0.01),
                                         ParamSpec::reals("steps", std::vector<double>{0.5}).multiple_of(0.25),
                                         ParamSpec::vectors("grid", 2, {{{0.5, 1.0}}}).multiple_of(0.5)};
  const Validated good = validate(schema, "block: 12\nperiod: 0.07\nsteps: [0.25, 1.75]\ngrid: [[1.5, -2]]\n");
  EXPECT_TRUE(good.errors.empty()) << joined(good.errors);
  const Validated bad = validate(schema, "block: 10\nperiod: 0.035\nsteps: [0.25, 0.3]\ngrid: [[1.5, 0.7]]\n");
  const std::string errors = joined(bad.errors);
  EXPECT_EQ(bad.errors.size(), 4u) << errors;
  EXPECT_NE(errors.find("p.yaml:1:8: parameter 'block' of node 'n' (plugin 'p') = 10 is not a multiple of 4"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find("parameter 'period' of node 'n' (plugin 'p') = 0.035 is not a multiple of 0.01"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find("parameter 'steps' of node 'n' (plugin 'p'): element 1 = 0.3 is not a multiple of 0.25"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find("vector 0[1] = 0.7 is not a multiple of 0.5"), std::string::npos) << errors;
}

TEST(ParamTypes, PluginsJsonPrintsTypedDefaults) {
  const auto r = run_cli("plugins --json --family solver");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto plugins = nlohmann::json::parse(r.output);
  const nlohmann::json* mock = nullptr;
  for (const auto& p : plugins)
    if (p["name"] == "mock_solver") mock = &p;
  ASSERT_NE(mock, nullptr) << r.output;
  std::map<std::string, nlohmann::json> defaults;
  for (const auto& p : (*mock)["params"]) defaults[p["name"]] = p["default"];
  EXPECT_TRUE(defaults.at("iterations").is_number_integer()) << defaults.at("iterations");
  EXPECT_EQ(defaults.at("iterations"), 1);
  EXPECT_TRUE(defaults.at("u_constant").is_number_float()) << defaults.at("u_constant");
  EXPECT_EQ(defaults.at("status"), "converged");
  // Lists too: every list-of-double default of every plugin is a JSON array.
  const auto all = nlohmann::json::parse(run_cli("plugins --json").output);
  int lists = 0;
  for (const auto& p : all)
    for (const auto& s : p["params"])
      if (s["type"] == "list of double" && s.contains("default")) {
        EXPECT_TRUE(s["default"].is_array()) << p["name"] << "." << s["name"];
        ++lists;
      }
  EXPECT_GT(lists, 0);
}

}  // namespace
}  // namespace osprey::test
