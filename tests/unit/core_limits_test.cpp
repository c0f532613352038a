// The name rule and the escaping of rejected names (osprey/core/limits.hpp, docs/limits.md).
#include <gtest/gtest.h>

#include <string>

#include "osprey/core/limits.hpp"
#include "osprey/core/yaml_document.hpp"

namespace osprey::limits {
namespace {

TEST(Limits, NamesAreLettersDigitsUnderscoreAndDash) {
  for (const char* good : {"a", "plant", "joint_2", "uav-1", "_hidden", "X9"})
    EXPECT_EQ(name_problem(good), "") << good;
  EXPECT_EQ(name_problem(std::string(kMaxNameLength, 'n')), "");
  EXPECT_EQ(name_problem(""), "it is empty");
  EXPECT_EQ(name_problem("-x"), "it starts with '-'");
  EXPECT_EQ(name_problem(std::string(kMaxNameLength + 1, 'n')), "it has 65 characters, more than 64");
  EXPECT_EQ(name_problem("a\tb"), "character 2 is a tab");
  EXPECT_EQ(name_problem("a\nb"), "character 2 is a newline");
  EXPECT_EQ(name_problem(std::string("a\0b", 3)), "character 2 is a NUL byte");
  EXPECT_EQ(name_problem("a,b"), "character 2 is ','");
  EXPECT_EQ(name_problem("../x"), "character 1 is '.'");
  EXPECT_EQ(name_problem("a/b"), "character 2 is '/'");
  EXPECT_EQ(name_problem("a b"), "character 2 is a space");
  EXPECT_EQ(name_problem("caf\xc3\xa9"), "character 4 is byte 0xc3");
}

TEST(Limits, PrintableEscapesWhatATerminalWouldHide) {
  EXPECT_EQ(printable("plain"), "plain");
  EXPECT_EQ(printable(std::string("a\tb\nc\0d", 7)), "a\\tb\\nc\\0d");
  EXPECT_EQ(printable("it's"), "it\\'s");
  EXPECT_EQ(printable("\x7f"), "\\x7f");
}

TEST(Limits, RequireNameLocatesTheValue) {
  Value v = Value::from_string("a,b");
  v.set_where(SourceLocation{"g.yaml", 3, 9});
  try {
    yaml::require_name(v, "node name");
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "g.yaml:3:9: node name 'a,b' is not a valid name: character 2 is ','; a name is 1 to 64 letters, "
              "digits, '_' or '-' (not starting with '-')");
  }
  EXPECT_EQ(yaml::require_name(Value::from_string("plant"), "node name"), "plant");
}

TEST(Limits, DurationsAreBoundedByOneYear) {
  EXPECT_DOUBLE_EQ(yaml::require_duration(Value::from_double(kMaxRunSeconds), "d"), kMaxRunSeconds);
  EXPECT_THROW(yaml::require_duration(Value::from_double(kMaxRunSeconds * 1.001), "d"), InputError);
  EXPECT_THROW(yaml::require_duration(Value::from_double(1e300), "d"), InputError);
  EXPECT_THROW(yaml::require_duration(Value::from_double(0.0), "d"), InputError);
}

}  // namespace
}  // namespace osprey::limits
