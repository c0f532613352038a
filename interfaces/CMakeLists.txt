# osprey::interfaces — the header-only public SDK: messages, component and port API, the plugin
# families' abstract interfaces, the export macro. Depends on the standard library, Eigen (only the
# headers that need it) and, for the export macro alone, Boost.DLL's header-only alias.hpp.
add_library(osprey_interfaces INTERFACE)
add_library(osprey::interfaces ALIAS osprey_interfaces)
set_target_properties(osprey_interfaces PROPERTIES EXPORT_NAME interfaces)
target_include_directories(osprey_interfaces INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(osprey_interfaces INTERFACE Eigen3::Eigen Boost::headers)
target_compile_features(osprey_interfaces INTERFACE cxx_std_20)
install(TARGETS osprey_interfaces EXPORT ospreyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
