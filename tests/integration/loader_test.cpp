// The plugin loader: search path, descriptor checks before creation, library-holding deleter.
#include <gtest/gtest.h>

#include "osprey/component.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/version.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

PluginLoader test_loader() { return PluginLoader({OSPREY_TEST_PLUGIN_DIR, ::osprey::test::built_plugins()}); }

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
  EXPECT_NE(e.find("this host has ABI version " + std::to_string(kFrameworkAbiVersion)), std::string::npos) << e;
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
  const auto lib = ::osprey::test::built_plugins() / "libosprey_mock_sink.so";
  std::filesystem::copy_file(lib, a.path() / "libosprey_mock_sink.so");
  std::filesystem::copy_file(lib, b.path() / "libosprey_mock_sink.so");
  PluginLoader loader({b.path(), a.path()});
  EXPECT_EQ(loader.load("mock_sink").path.parent_path(), std::filesystem::weakly_canonical(b.path()));
}

TEST(Loader, CreatedObjectsKeepTheirLibraryLoaded) {
  std::weak_ptr<const void> library;
  auto solver = std::make_unique<PluginPtr<Solver>>();
  {
    PluginLoader loader({::osprey::test::built_plugins()});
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
  PluginLoader loader({::osprey::test::built_plugins()});
  try {
    loader.create("mock_sink", Solver::kInterfaceName, Solver::kInterfaceVersion);
    FAIL() << "created a component as a solver";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a component"), std::string::npos) << e.what();
  }
}

TEST(Loader, TheDescriptorsPortsAreTheComponentsMemberPorts) {
  PluginLoader loader({::osprey::test::built_plugins()});
  const PluginDescriptor& d = *loader.load("mock_controller").descriptor;
  ASSERT_EQ(d.ports.size(), 3u);
  EXPECT_EQ(d.ports[0].name, "reference");
  EXPECT_EQ(d.ports[0].direction, PortDirection::Input);
  EXPECT_EQ(d.ports[0].type, "osprey.msg.Vector");
  EXPECT_TRUE(d.ports[0].required);
  EXPECT_EQ(d.ports[0].doc, "desired state");
  EXPECT_EQ(d.ports[2].name, "command");
  EXPECT_EQ(d.ports[2].direction, PortDirection::Output);
  EXPECT_FALSE(d.ports[2].required);
  EXPECT_EQ(d.ports[2].doc, "actuator command");
  // Algorithm plugins have no ports, and no instance is made to find out.
  EXPECT_TRUE(loader.load("mock_solver").descriptor->ports.empty());
}

TEST(Loader, RefusesTwoPortsOfOneName) {
  auto loader = test_loader();
  const std::string e = load_error(loader, "test_port_twice");
  EXPECT_NE(e.find("plugin 'test_port_twice' ("), std::string::npos) << e;
  EXPECT_NE(e.find("has two ports named 'out'"), std::string::npos) << e;
}

TEST(Loader, RefusesPortsListedInTheDescriptor) {
  auto loader = test_loader();
  const std::string e = load_error(loader, "test_descriptor_ports");
  EXPECT_NE(e.find("lists ports in its descriptor ('out', ...); a component declares its ports once, as members"),
            std::string::npos)
      << e;
}

std::string creation_error(const char* what) {
  TempDir dir;
  const auto g = dir.write("g.yaml", "duration: 1\nnodes:\n  - {name: m, plugin: test_port_mismatch}\n");
  auto loader = test_loader();
  ValidatedGraph graph = validate_graph(parse_graph(g), loader);
  RunOptions options;
  options.log_to_stderr = false;
  try {
    if (std::string(what) == "run") {
      Runtime runtime(std::move(graph), loader, options);
    } else {
      configure_dry_run(graph, loader, options);
    }
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Loader, PortsAddedWhileConfiguringAreRefusedAtCreationByRunAndCheck) {
  for (const char* what : {"run", "check"}) {
    const std::string e = creation_error(what);
    EXPECT_EQ(e, "node 'm' (plugin 'test_port_mismatch') has port 'late' that its descriptor does not declare") << what;
  }
}

}  // namespace
}  // namespace osprey::test
