// The shared part of every fuzz target (fuzz/README.md): the scratch folder an input is written to,
// splitting one input into several files, and the rule for what a parser may do with bad input.
//
// A target is one file fuzz/targets/NAME.cpp:
//
//   #include "fuzz_target.hpp"
//   OSPREY_FUZZ_TARGET(NAME) {          // `input`: the bytes libFuzzer made (std::string_view)
//     const auto file = osprey::fuzz::write_file("input.yaml", input);
//     osprey::fuzz::expect_clean([&] { load_the_format(file); });
//   }
//
// In the fuzz build (OSPREY_FUZZ_MAIN) the macro defines LLVMFuzzerTestOneInput; in the default
// build it registers the body under NAME, so the regression test (tests/unit/fuzz_regressions_test.cpp)
// replays tests/fuzz_regressions/NAME/* and fuzz/corpus/NAME/* through the Release parser.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace osprey::fuzz {

/// What a parser did that it must not: an exception other than the project's input errors. The
/// fuzz build reports it and aborts (libFuzzer then writes the input); the regression test fails.
class Finding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// A target's body: one input, any bytes.
using Body = void (*)(std::string_view input);

/// The folder of this process that inputs are written to: BASE/input, BASE = $TMPDIR (or /tmp)
/// /osprey-fuzz-PID, created on first use and removed at exit. Beside it, BASE/models,
/// BASE/problems, ... link to the shipped configs/ folders, so that an input names
/// ../models/quadrotor_arm.yaml as a file of configs/graphs/ does. Emptied by clear_scratch()
/// before each input.
const std::filesystem::path& scratch_dir();
void clear_scratch();
/// Writes `bytes` to scratch_dir()/name (name may hold one '/' level, created) and returns the path.
std::filesystem::path write_file(const std::string& name, std::string_view bytes);

/// The separator line between the parts of one input ("\n#%%\n"): a graph and the file it includes,
/// a model YAML and its URDF, a graph and its --set overrides. In the dictionaries too.
inline constexpr std::string_view kSectionSeparator = "\n#%%\n";
/// `input` cut at the first `parts - 1` separators; always exactly `parts` views (missing ones empty).
std::vector<std::string_view> split_sections(std::string_view input, std::size_t parts);
/// The lines of `text` (without '\n'), at most `max_lines`.
std::vector<std::string> split_lines(std::string_view text, std::size_t max_lines);

/// Runs `parse`. Accepting the input, or refusing it with osprey::InputError or
/// osprey::multibody::ModelError, is a clean outcome; any other exception throws Finding naming
/// its type and message. (A crash, a hang, a leak or a sanitizer report is a finding too.)
void expect_clean(const std::function<void()>& parse);

/// Every target registered in this executable (the default build), by name.
std::map<std::string, Body>& registry();
int register_target(const char* name, Body body);
/// Runs one input through a target: clear_scratch(), then `body`.
void run_one(Body body, std::string_view input);
/// The fuzz build's LLVMFuzzerTestOneInput: run_one, and on a Finding print it and abort.
int fuzz_main(Body body, const std::uint8_t* data, std::size_t size);

}  // namespace osprey::fuzz

#ifdef OSPREY_FUZZ_MAIN
#define OSPREY_FUZZ_TARGET(name)                                                      \
  static void osprey_fuzz_body(std::string_view input);                               \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return ::osprey::fuzz::fuzz_main(&osprey_fuzz_body, data, size);                  \
  }                                                                                   \
  static void osprey_fuzz_body(std::string_view input)
#else
#define OSPREY_FUZZ_TARGET(name)                                    \
  static void osprey_fuzz_body(std::string_view input);             \
  [[maybe_unused]] static const int osprey_fuzz_registered_##name = \
      ::osprey::fuzz::register_target(#name, &osprey_fuzz_body);    \
  static void osprey_fuzz_body(std::string_view input)
#endif
