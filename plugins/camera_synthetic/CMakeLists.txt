# camera_synthetic: renders the LEDs of the simulated scene from the vehicle-mounted camera, with
# the forward model in osprey_led_model (plugins/led_markers/model).
osprey_add_plugin(camera_synthetic SOURCES camera_synthetic.cpp LIBRARIES osprey_led_model)
