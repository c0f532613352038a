# Mocks of every family: scriptable outputs and call recording, for graph-level tests and the demo.
foreach(name mock_source mock_sink mock_controller mock_estimator mock_vision mock_hardware_driver
             mock_dynamics mock_solver mock_planner mock_manipulator faulty_solver)
  osprey_add_plugin(${name} SOURCES ${name}.cpp)
endforeach()
