# camera_synthetic: renders the LEDs of the simulated scene from the vehicle-mounted camera, with
# the forward model in osprey::vision (framework/vision).
osprey_add_plugin(camera_synthetic SOURCES camera_synthetic.cpp LIBRARIES osprey_vision)
