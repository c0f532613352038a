// Text helpers, YAML to Value with locations, ${ENV} substitution, Params access.
#include <gtest/gtest.h>

#include <cstdlib>

#include "osprey/core/text.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/params.hpp"

namespace osprey {
namespace {

const Value& get(const Value& map, const std::string& key) {
  const Value* v = map.find(key);
  if (!v) throw std::runtime_error("no key " + key);
  return *v;
}

TEST(Text, EditDistanceAndSuggestions) {
  EXPECT_EQ(text::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(text::edit_distance("", "abc"), 3u);
  EXPECT_EQ(text::nearest("contoller", {"controller", "estimator"}), "controller");
  EXPECT_EQ(text::nearest("xyz", {"controller", "estimator"}), "");
  EXPECT_EQ(text::did_you_mean("kpp", {"kp", "limit"}), " (did you mean 'kp'?)");
}

TEST(Yaml, ScalarsAreTypedAndLocated) {
  const Value v = load_yaml_string("a: 1\nb: 2.5\nc: true\nd: hello\ne: '3'\nf: ~\ng: [1, x]\n", "t.yaml");
  ASSERT_TRUE(v.is_map());
  EXPECT_TRUE(get(v, "a").is_int());
  EXPECT_EQ(get(v, "b").as_double(), 2.5);
  EXPECT_TRUE(get(v, "c").as_bool());
  EXPECT_EQ(get(v, "d").as_string(), "hello");
  EXPECT_TRUE(get(v, "e").is_string());
  EXPECT_TRUE(get(v, "f").is_null());
  EXPECT_TRUE(get(v, "g").as_list()[1].is_string());
  EXPECT_EQ(get(v, "d").where().str(), "t.yaml:4:4");
  EXPECT_EQ(get(v, "f").where().line, 6);  // null values carry their key's location
}

TEST(Yaml, SyntaxErrorsAndDuplicateKeysNameTheLocation) {
  try {
    load_yaml_string("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
  try {
    load_yaml_string("a: 1\na: 2\n", "dup.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.yaml:2:1: duplicate key 'a'"), std::string::npos) << e.what();
  }
}

TEST(Yaml, EnvironmentSubstitution) {
  ::setenv("OSPREY_UT_X", "42", 1);
  ::unsetenv("OSPREY_UT_UNSET");
  const Value v = load_yaml_string(
      "a: ${OSPREY_UT_X}\nb: pre_${OSPREY_UT_X}\nc: ${OSPREY_UT_UNSET:-7.5}\nd: \"${OSPREY_UT_X}\"\n", "e.yaml");
  EXPECT_EQ(get(v, "a").as_int(), 42);
  EXPECT_EQ(get(v, "b").as_string(), "pre_42");
  EXPECT_EQ(get(v, "c").as_double(), 7.5);
  EXPECT_EQ(get(v, "d").as_int(), 42);
  try {
    load_yaml_string("x:\n  y: ${OSPREY_UT_UNSET}\n", "e.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e.yaml:2:6: environment variable 'OSPREY_UT_UNSET' is not set"),
              std::string::npos)
        << e.what();
  }
}

TEST(Params, TypedAccessAndSchemaBugs) {
  const Value v = load_yaml_string("kp: 2\nname: x\nw: [1, 2.5]\n", "p.yaml");
  const Params p(v);
  EXPECT_EQ(p.get_int("kp"), 2);
  EXPECT_EQ(p.get_double("kp"), 2.0);
  EXPECT_EQ(p.get_doubles("w"), (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(p.where("name").line, 2);
  EXPECT_THROW(p.at("nope"), std::logic_error);
  EXPECT_THROW(p.get_bool("kp"), InputError);
}

}  // namespace
}  // namespace osprey
