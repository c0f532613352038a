// The plugin loader: search path, descriptor checks before creation, library-holding deleter.
#include <gtest/gtest.h>

#include "osprey/component.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/framework/graph.hpp"
#include "osprey/framework/plugin_loader.hpp"
#include "osprey/framework/runtime.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

PluginLoader test_loader() {
  return PluginLoader({OSPREY_TEST_PLUGIN_DIR, std::filesystem::path(OSPREY_BINARY_DIR) / "plugins"});
}

std::string load_error(PluginLoader& loader, const std::string& name) {
  try {
    loader.load(name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Loader, RefusesAnotherAbiNamingBothVersions) {
  auto loader = test_loader();
  const std::string e = load_error(loader, "test_bad_abi");
  EXPECT_NE(e.find("built for framework ABI version 42"), std::string::npos) << e;
  EXPECT_NE(e.find("this host has ABI version 2"), std::string::npos) << e;
}

TEST(Loader, RefusesAnotherInterfaceVersionNamingBoth) {
  auto loader = test_loader();
  const std::string e = load_error(loader, "test_bad_interface");
  EXPECT_NE(e.find("osprey.Controller version 7"), std::string::npos) << e;
  EXPECT_NE(e.find("expects version 1"), std::string::npos) << e;
}

TEST(Loader, RefusesADescriptorWhoseNameDiffersFromTheFile) {
  auto loader = test_loader();
  const std::string e = load_error(loader, "test_wrong_name");
  EXPECT_NE(e.find("calls itself 'something_else'"), std::string::npos) << e;
}

TEST(Loader, UnknownPluginSuggestsTheNearestAndListsTheSearchPath) {
  auto loader = test_loader();
  const std::string e = load_error(loader, "mock_sorce");
  EXPECT_NE(e.find("did you mean 'mock_source'"), std::string::npos) << e;
  EXPECT_NE(e.find(OSPREY_TEST_PLUGIN_DIR), std::string::npos) << e;
}

TEST(Loader, SearchPathOrderPrefersEarlierDirectories) {
  // The same plugin name in two directories: the first one on the path wins.
  TempDir a, b;
  const auto lib = std::filesystem::path(OSPREY_BINARY_DIR) / "plugins" / "libosprey_mock_sink.so";
  std::filesystem::copy_file(lib, a.path() / "libosprey_mock_sink.so");
  std::filesystem::copy_file(lib, b.path() / "libosprey_mock_sink.so");
  PluginLoader loader({b.path(), a.path()});
  EXPECT_EQ(loader.load("mock_sink").path.parent_path(), std::filesystem::weakly_canonical(b.path()));
}

TEST(Loader, CreatedObjectsKeepTheirLibraryLoaded) {
  std::weak_ptr<const void> library;
  auto solver = std::make_unique<PluginPtr<Solver>>();
  {
    PluginLoader loader({std::filesystem::path(OSPREY_BINARY_DIR) / "plugins"});
    RawPluginObject raw = loader.create("mock_solver", Solver::kInterfaceName, Solver::kInterfaceVersion);
    library = raw.library;
    *solver = PluginPtr<Solver>(static_cast<Solver*>(raw.object), PluginDeleter<Solver>{raw.library});
  }
  // The loader (and its cache) is gone; the object still holds the library.
  EXPECT_FALSE(library.expired());
  EXPECT_NE(solver->get(), nullptr);
  solver.reset();  // destroys the object, then its deleter and with it the library handle
  EXPECT_TRUE(library.expired());
}

TEST(Loader, CreateRefusesTheWrongFamily) {
  PluginLoader loader({std::filesystem::path(OSPREY_BINARY_DIR) / "plugins"});
  try {
    loader.create("mock_sink", Solver::kInterfaceName, Solver::kInterfaceVersion);
    FAIL() << "created a component as a solver";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a component"), std::string::npos) << e.what();
  }
}

TEST(Loader, PortsThatDisagreeWithTheDescriptorAreReportedAtCreation) {
  TempDir dir;
  const auto g = dir.write("g.yaml", "duration: 1\nnodes:\n  - {name: m, plugin: test_port_mismatch}\n");
  auto loader = test_loader();
  ValidatedGraph graph = validate_graph(parse_graph(g), loader);
  RunOptions options;
  options.log_to_stderr = false;
  try {
    Runtime runtime(std::move(graph), loader, options);
    FAIL() << "created a component whose ports disagree with its descriptor";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistent with its descriptor: port 'out'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace osprey::test
