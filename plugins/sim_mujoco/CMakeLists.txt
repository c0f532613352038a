# sim_mujoco: the simulated vehicle (MuJoCo physics, sensors, gripper); actuator_command_source:
# constant actuator commands that drive it open loop. MuJoCo stays inside sim_mujoco's sources.
find_package(mujoco 2.2 REQUIRED)
osprey_add_plugin(sim_mujoco SOURCES sim_mujoco.cpp sim_params.cpp sensors.cpp commands.cpp plant_messages.cpp plant.cpp
                  mjcf.cpp LIBRARIES mujoco::mujoco)
osprey_add_plugin(actuator_command_source SOURCES actuator_command_source.cpp)
