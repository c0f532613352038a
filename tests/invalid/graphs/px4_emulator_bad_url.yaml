# expect: px4_emulator_bad_url.yaml:15:12:
# expect: parameter 'url': UDP URL 'udp://127.0.0.1:99999': bind address port '99999' is not a number from 0 to 65535
osprey: 1
duration: 1
nodes:
  - name: plant
    plugin: sim_mujoco
    rate: 500
    params: {model: ../../../configs/models/quadrotor_arm.yaml}
  - name: autopilot
    plugin: px4_emulator
    rate: 500
    params:
      model: ../../../configs/models/quadrotor_arm.yaml
      url: udp://127.0.0.1:99999
connections:
  - {from: plant.truth_state, to: autopilot.truth_state}
