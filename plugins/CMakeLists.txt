# One folder per plugin family group; one shared library per plugin (libosprey_<name>.so) in
# build/plugins/. Plugins depend on interfaces/ and framework/ only, never on each other.
add_subdirectory(mock)
add_subdirectory(quadrotor_arm)
add_subdirectory(gauss_newton)
add_subdirectory(stagewise_newton)
add_subdirectory(nmpc)
add_subdirectory(mission)
add_subdirectory(sim_mujoco)
add_subdirectory(mocap_ekf)
add_subdirectory(feedback_linearization)
add_subdirectory(joint_pid)
