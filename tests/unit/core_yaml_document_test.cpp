// The YAML document layer (yaml_document.hpp): safe reading of user-input files, bounded alias
// expansion, includes (depth and cycles), --set overrides and typed field access.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "osprey/check.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"

namespace osprey {
namespace {

namespace fs = std::filesystem;

const yaml::Format kFormat{"graph", "with keys 'nodes', ..."};

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("osprey_yaml_test_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(YamlDocument, OnlyRegularFilesAreRead) {
  TempDir dir;
  const fs::path fifo = dir.path() / "pipe.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A FIFO without a writer would block a plain read forever: refused by name instead.
  EXPECT_EQ(error_of([&] { yaml::read_input_file(fifo, kFormat); }),
            "'" + fifo.string() + "' is a FIFO, not a graph file (only regular files are read)");
  EXPECT_EQ(error_of([&] { yaml::read_input_file("/dev/zero", kFormat); }),
            "'/dev/zero' is a character device, not a graph file (only regular files are read)");
  EXPECT_EQ(error_of([&] { yaml::read_input_file(dir.path(), kFormat); }),
            "'" + dir.path().string() + "' is a directory, not a graph file");
  EXPECT_EQ(error_of([&] { yaml::read_input_file(dir.path() / "none.yaml", kFormat); }),
            "graph file '" + (dir.path() / "none.yaml").string() + "' does not exist");
  // Named at the include when one names it.
  const SourceLocation at{"top.yaml", 3, 5};
  EXPECT_EQ(error_of([&] { yaml::read_input_file("/dev/zero", kFormat, at); }),
            "top.yaml:3:5: '/dev/zero' is a character device, not a graph file (only regular files are read)");
  EXPECT_EQ(yaml::read_input_file(dir.write("ok.yaml", "a: 1\n"), kFormat), "a: 1\n");
}

TEST(YamlDocument, AFileOverTheSizeLimitIsRefusedUnread) {
  TempDir dir;
  const fs::path big = dir.write("big.yaml", "a: 1\n");
  fs::resize_file(big, yaml::kMaxFileBytes + 1);  // sparse: nothing is written
  EXPECT_EQ(error_of([&] { yaml::read_input_file(big, kFormat); }),
            "'" + big.string() + "' is larger than 16 MiB, too large for a graph file");
}

TEST(YamlDocument, AliasExpansionIsBounded) {
  // Nine levels of ten aliases each stand for 10^9 values.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  EXPECT_NE(error_of([&] { load_yaml_string(bomb, "bomb.yaml"); }).find("expands to more than 1000000 values"),
            std::string::npos);
  // An alias inside its own anchor.
  const std::string loop = error_of([&] { load_yaml_string("a: &a [*a]\n", "loop.yaml"); });
  EXPECT_TRUE(loop.find("nests deeper than 200 levels") != std::string::npos ||
              loop.find("YAML syntax error") != std::string::npos)
      << loop;
  EXPECT_EQ(load_yaml_string("a: &a [1, 2]\nb: *a\n", "ok.yaml").find("b")->as_list().size(), 2u);
}

TEST(YamlDocument, DocumentsAreNonEmptyMaps) {
  TempDir dir;
  EXPECT_EQ(error_of([&] { yaml::load_document(dir.write("e.yaml", "# nothing\n"), kFormat); }),
            (dir.path() / "e.yaml").string() + ":1:1: the graph file is empty");
  EXPECT_EQ(error_of([&] { yaml::load_document(dir.write("l.yaml", "[1, 2]\n"), kFormat); }),
            (dir.path() / "l.yaml").string() + ":1:1: a graph file must be a map with keys 'nodes', ...");
}

TEST(YamlDocument, IncludesNestAtMost16DeepAndNeverInACycle) {
  TempDir dir;
  for (int i = 0; i <= 17; ++i) dir.write("f" + std::to_string(i) + ".yaml", "k: " + std::to_string(i) + "\n");
  yaml::IncludeStack deep(kFormat);
  for (int i = 0; i <= 16; ++i)
    deep.enter(dir.path() / ("f" + std::to_string(i) + ".yaml"), i ? SourceLocation{"f.yaml", i, 1} : SourceLocation{});
  EXPECT_EQ(error_of([&] {
              deep.enter(dir.path() / "f17.yaml", SourceLocation{"f16.yaml", 1, 1});
            }),
            "f16.yaml:1:1: includes nest deeper than 16 levels");
  yaml::IncludeStack cycle(kFormat);
  cycle.enter(dir.path() / "f0.yaml");
  cycle.enter(dir.path() / "f1.yaml", SourceLocation{"f0.yaml", 2, 3});
  EXPECT_EQ(cycle.directory(), fs::weakly_canonical(dir.path()));
  EXPECT_EQ(error_of([&] {
              cycle.enter(dir.path() / "f0.yaml", SourceLocation{"f1.yaml", 4, 5});
            }),
            "f1.yaml:4:5: include cycle: f0.yaml -> f1.yaml -> f0.yaml");
  const Value relative = load_yaml_string("file: f2.yaml\n", "f1.yaml");
  EXPECT_EQ(cycle.resolve(*relative.find("file"), "include 'file'"), fs::weakly_canonical(dir.path()) / "f2.yaml");
  cycle.leave();
  cycle.leave();
  EXPECT_THROW(cycle.leave(), InvariantError);
}

TEST(YamlDocument, OverridesAreParsedAndLocated) {
  const auto overrides = yaml::parse_overrides({"a.b=3", "c=[1, 2]"}, "x.y=1");
  ASSERT_EQ(overrides.size(), 2u);
  EXPECT_EQ(overrides[0].path, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(overrides[0].value.as_int(), 3);
  EXPECT_EQ(overrides[0].where.str(), "--set #1 'a.b=3'");
  EXPECT_EQ(overrides[1].value.as_list().size(), 2u);
  EXPECT_EQ(error_of([] {
              yaml::parse_overrides({"ok=1", "novalue"}, "x.y=1");
            }),
            "--set #2 'novalue': override 'novalue' must be KEY=VALUE, e.g. x.y=1");
  EXPECT_EQ(error_of([] { yaml::parse_overrides({"a..b=1"}, "x.y=1"); }),
            "--set #1 'a..b=1': override key 'a..b' has an empty component");
}

TEST(YamlDocument, SetAtPathWalksMapsListsAndPluginSpecs) {
  Value root = load_yaml_string("costs: [{name: grasp, w: 1}, {name: tilt, w: 2}]\nsolver: {plugin: s}\nlist: [1, 2]\n",
                                "t.yaml");
  const SourceLocation where{"--set #1", 0, 0};
  yaml::set_at_path(root, {"costs", "tilt", "w"}, Value::from_int(5), where);
  yaml::set_at_path(root, {"costs", "0", "w"}, Value::from_int(7), where);
  yaml::set_at_path(root, {"solver", "max_iterations"}, Value::from_int(9), where);
  yaml::set_at_path(root, {"new", "deep", "key"}, Value::from_bool(true), where);
  EXPECT_EQ(root.find("costs")->as_list()[1].find("w")->as_int(), 5);
  EXPECT_EQ(root.find("costs")->as_list()[0].find("w")->as_int(), 7);
  EXPECT_EQ(root.find("solver")->find("params")->find("max_iterations")->as_int(), 9);
  EXPECT_TRUE(root.find("new")->find("deep")->find("key")->as_bool());
  EXPECT_EQ(root.find("new")->find("deep")->find("key")->where().str(), "--set #1");
  EXPECT_EQ(error_of([&] {
              yaml::set_at_path(root, {"costs", "grsp", "w"}, Value::from_int(1), where);
            }),
            "--set #1: override names no list entry 'grsp' (did you mean 'grasp'?); use an index or the entry's name");
  EXPECT_EQ(error_of([&] {
              yaml::set_at_path(root, {"list", "5"}, Value::from_int(1), where);
            }),
            "--set #1: override index 5 is out of range: the list has 2 entries");
  EXPECT_EQ(error_of([&] {
              yaml::set_at_path(root, {"list", "0", "x"}, Value::from_int(1), where);
            }),
            "--set #1: override path component 'x' does not name a map or list entry");
}

TEST(YamlDocument, FieldAccessNamesTheValueAndWhatWasExpected) {
  const Value m = load_yaml_string("s: 3\nn: .inf\nneg: -1\ni: 2.5\nb: 1\nnull_key: ~\n", "f.yaml");
  EXPECT_EQ(yaml::find_given(m, "null_key"), nullptr);
  EXPECT_EQ(error_of([&] { yaml::require_key(m, "null_key", "the thing"); }),
            "f.yaml:1:1: the thing is missing required key 'null_key'");
  EXPECT_EQ(error_of([&] { yaml::require_string(*m.find("s"), "'s'"); }),
            "f.yaml:1:4: 's' must be a string, got an integer");
  EXPECT_EQ(error_of([&] { yaml::require_number(*m.find("n"), "'n'"); }),
            "f.yaml:2:4: 'n' must be a finite number, got inf");
  EXPECT_EQ(error_of([&] { yaml::require_nonnegative(*m.find("neg"), "'neg'"); }),
            "f.yaml:3:6: 'neg' must be >= 0, got -1");
  EXPECT_EQ(error_of([&] { yaml::require_positive(*m.find("neg"), "'neg'"); }),
            "f.yaml:3:6: 'neg' must be a positive finite number, got -1");
  EXPECT_EQ(error_of([&] { yaml::require_integer(*m.find("i"), "'i'", 0, 9); }),
            "f.yaml:4:4: 'i' must be an integer in [0, 9], got 2.5");
  EXPECT_EQ(error_of([&] { yaml::require_bool(*m.find("b"), "'b'"); }), "f.yaml:5:4: 'b' must be true or false, got 1");
  EXPECT_EQ(error_of([&] { yaml::require_map(*m.find("s"), "'s'", "{a, b}"); }),
            "f.yaml:1:4: 's' must be a map {a, b}, got an integer");
  EXPECT_EQ(yaml::require_integer(*m.find("s"), "'s'", 0, 9), 3);
}

}  // namespace
}  // namespace osprey
