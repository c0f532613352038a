#include "fuzz_target.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>
#include <typeinfo>

#include "osprey/multibody/model_error.hpp"
#include "osprey/value.hpp"

namespace osprey::fuzz {
namespace {

namespace fs = std::filesystem;

// The scratch folder's base, never destroyed: the atexit handler that removes it runs after the
// destructors of function-local statics constructed later than its registration.
const fs::path* scratch_base = nullptr;

void remove_scratch() {
  std::error_code ignored;
  if (scratch_base) fs::remove_all(*scratch_base, ignored);  // the links to configs/ go, not their targets
}

}  // namespace

const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = fs::path(tmp && *tmp ? tmp : "/tmp") / ("osprey-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(base / "input");
    // ../models/x.yaml from an input resolves as it does from a file of configs/<folder>/.
    for (const auto& e : fs::directory_iterator(fs::path(OSPREY_SOURCE_DIR) / "configs"))
      if (e.is_directory()) fs::create_directory_symlink(e.path(), base / e.path().filename());
    scratch_base = new fs::path(base);
    std::atexit(remove_scratch);
    return base / "input";
  }();
  return dir;
}

void clear_scratch() {
  for (const auto& e : fs::directory_iterator(scratch_dir())) fs::remove_all(e.path());
}

fs::path write_file(const std::string& name, std::string_view bytes) {
  const fs::path file = scratch_dir() / name;
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + file.string());
  return file;
}

std::vector<std::string_view> split_sections(std::string_view input, std::size_t parts) {
  std::vector<std::string_view> out;
  while (out.size() + 1 < parts) {
    const std::size_t at = input.find(kSectionSeparator);
    if (at == std::string_view::npos) break;
    out.push_back(input.substr(0, at));
    input.remove_prefix(at + kSectionSeparator.size());
  }
  out.push_back(input);
  out.resize(parts);
  return out;
}

std::vector<std::string> split_lines(std::string_view text, std::size_t max_lines) {
  std::vector<std::string> out;
  while (!text.empty() && out.size() < max_lines) {
    const std::size_t end = text.find('\n');
    out.emplace_back(text.substr(0, end));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return out;
}

void expect_clean(const std::function<void()>& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const multibody::ModelError&) {
  } catch (const std::exception& e) {
    throw Finding(std::string("unexpected exception ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    throw Finding("unexpected exception that is not a std::exception");
  }
}

std::map<std::string, Body>& registry() {
  static std::map<std::string, Body> targets;
  return targets;
}

int register_target(const char* name, Body body) {
  registry().emplace(name, body);
  return 0;
}

void run_one(Body body, std::string_view input) {
  clear_scratch();
  body(input);
}

int fuzz_main(Body body, const std::uint8_t* data, std::size_t size) {
  try {
    run_one(body, std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const Finding& f) {
    std::fprintf(stderr, "==osprey-fuzz== finding: %s\n", f.what());
    std::abort();
  }
  return 0;
}

}  // namespace osprey::fuzz
