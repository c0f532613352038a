# Plugins that exist only to test the loader's refusals. Built into build/tests/plugins/.
set(OSPREY_PLUGIN_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set(OSPREY_INSTALL_PLUGINDIR_SAVED ${OSPREY_INSTALL_PLUGINDIR})
unset(OSPREY_INSTALL_PLUGINDIR)
set(OSPREY_TEST_PLUGINS test_bad_abi test_bad_interface test_descriptor_ports test_port_mismatch test_port_twice
                        test_undeclared_report test_wrong_name)
set(OSPREY_TEST_PLUGIN_TARGETS)
foreach(plugin ${OSPREY_TEST_PLUGINS})
  osprey_add_plugin(${plugin} SOURCES ${plugin}.cpp)
  list(APPEND OSPREY_TEST_PLUGIN_TARGETS osprey_plugin_${plugin})
endforeach()
set(OSPREY_INSTALL_PLUGINDIR ${OSPREY_INSTALL_PLUGINDIR_SAVED})
add_custom_target(osprey_test_plugins DEPENDS ${OSPREY_TEST_PLUGIN_TARGETS})
