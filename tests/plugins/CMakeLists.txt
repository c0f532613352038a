# Plugins that exist only to test the loader's refusals. Built into build/tests/plugins/.
set(OSPREY_PLUGIN_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set(OSPREY_INSTALL_PLUGINDIR_SAVED ${OSPREY_INSTALL_PLUGINDIR})
unset(OSPREY_INSTALL_PLUGINDIR)
osprey_add_plugin(test_bad_abi SOURCES test_bad_abi.cpp)
osprey_add_plugin(test_bad_interface SOURCES test_bad_interface.cpp)
osprey_add_plugin(test_port_mismatch SOURCES test_port_mismatch.cpp)
osprey_add_plugin(test_wrong_name SOURCES test_wrong_name.cpp)
set(OSPREY_INSTALL_PLUGINDIR ${OSPREY_INSTALL_PLUGINDIR_SAVED})
add_custom_target(osprey_test_plugins DEPENDS osprey_plugin_test_bad_abi osprey_plugin_test_bad_interface
                  osprey_plugin_test_port_mismatch osprey_plugin_test_wrong_name)
