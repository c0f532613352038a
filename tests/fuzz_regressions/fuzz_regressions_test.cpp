// Every fuzz target (fuzz/targets/*.cpp, registered by name in this build) replays its regression
// inputs (tests/fuzz_regressions/TARGET/*: inputs the fuzzer once crashed on) and its seed corpus
// (fuzz/corpus/TARGET/*) through the Release build's parsers: each must be accepted or refused
// with the project's InputError / ModelError, never anything else (fuzz/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "paths.hpp"

namespace {

namespace fs = std::filesystem;
namespace fz = osprey::fuzz;

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

void replay(const std::string& target, const fs::path& dir) {
  for (const fs::path& file : files_in(dir)) {
    SCOPED_TRACE(file.string());
    const std::string input = osprey::test::read_file(file);
    try {
      fz::run_one(fz::registry().at(target), input);
    } catch (const fz::Finding& f) {
      ADD_FAILURE() << file.string() << ": " << f.what();
    }
  }
}

std::vector<std::string> target_names() {
  std::vector<std::string> names;
  for (const auto& [name, body] : fz::registry()) names.push_back(name);
  return names;
}

class FuzzTarget : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzTarget, RegressionInputsGiveACleanOutcome) {
  replay(GetParam(), osprey::test::source_path("tests/fuzz_regressions/" + GetParam()));
}

TEST_P(FuzzTarget, SeedCorpusGivesACleanOutcome) {
  const fs::path dir = osprey::test::source_path("fuzz/corpus/" + GetParam());
  EXPECT_FALSE(files_in(dir).empty()) << "every fuzz target has a seed corpus in " << dir;
  replay(GetParam(), dir);
}

std::string target_name(const ::testing::TestParamInfo<std::string>& target) { return target.param; }

// The generator runs when the tests are registered (after every target's static registration).
INSTANTIATE_TEST_SUITE_P(Targets, FuzzTarget, ::testing::ValuesIn(target_names()), target_name);

TEST(FuzzTargets, EveryTargetFileIsRegistered) {
  std::vector<std::string> files;
  for (const auto& f : files_in(osprey::test::source_path("fuzz/targets"))) files.push_back(f.stem().string());
  EXPECT_EQ(files, target_names());
}

}  // namespace
