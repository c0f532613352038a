# The simulated plant alone (issue 5): sim_mujoco, built from the same URDF + rotor YAML as the
# dynamics models, driven open loop by constant commands at the model's hover controls (rotor
# speeds squared and the joints' holding torques, from the framework's multibody model), with the
# plant starting at its own hover (solved on the MuJoCo model). The two implementations agree, so
# the vehicle holds its pose; every output is recorded.
#   osprey run configs/graphs/sim_plant_hover.yaml --out out/sim_hover
osprey: 1
name: sim_plant_hover
seed: 5
duration: 5.0
nodes:
  - name: commands
    plugin: actuator_command_source
    rate: 100
    params:
      model: ../models/quadrotor_arm.yaml
      rotors: hover          # the model's minimum-norm hover rotor inputs at the neutral joints
      joint_mode: position   # hold the neutral joints, holding torques as feedforward
  - name: plant
    plugin: sim_mujoco
    rate: 500
    params:
      model: ../models/quadrotor_arm.yaml
      timestep: 0.001        # 2 physics steps per node step
      initial_position: [-1.5, 0.0, 1.0]
      start_in_hover: true
connections:
  - {from: commands.rotor_command, to: plant.rotor_command}
  - {from: commands.joint_command, to: plant.joint_command}
  - {from: commands.gripper_command, to: plant.gripper_command}
record: all
