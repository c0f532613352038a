# The simulated object of configs/graphs/sim_pick_and_place*.yaml: sim_mujoco's box (object_size
# 5 x 5 x 16 cm) carrying the paper's LED frame (paper_bottle.yaml) turned to face the vehicle.
# Object frame: the box's centre, axes as sim_mujoco's object body (its object_pose: z up, the box
# axis-aligned, so -x faces the vehicle, which starts at x < -1.2 m and carries the object
# towards +x). The paper's U-frame turned 180 degrees about z (x, y -> -x, -y: a rotation, so the
# pattern keeps its handedness and stays free of symmetry): all six LEDs face -x, three on 5 cm
# posts (x = -0.09) for depth, all at |y| >= 0.045 (clear of the box's 2.5 cm half-width and of
# the arm, which reaches the box's centre along y = 0), z within the box's height +-1.5 cm.
# camera_synthetic draws exactly these LEDs; the box itself is not drawn (it does not glow).
# Grasp point: the origin, where sim_mujoco's gripper closes (grasp_offset 0).
name: sim_bottle
description: sim_mujoco's 5 x 5 x 16 cm box with the paper's six-LED U-frame facing -x
led_diameter: 0.005          # [m] 5 mm LEDs
view_half_angle_deg: 70      # visible within 70 degrees of their axis
default_normal: [-1, 0, 0]
leds:
  - {name: left_top,     position: [-0.04,  0.090,  0.060]}
  - {name: right_top,    position: [-0.09, -0.075,  0.085]}
  - {name: right_mid,    position: [-0.04, -0.100, -0.015]}
  - {name: right_bottom, position: [-0.09, -0.060, -0.080]}
  - {name: left_bottom,  position: [-0.04,  0.045, -0.095]}
  - {name: left_mid,     position: [-0.09,  0.105, -0.020]}
grasp_point:
  position: [0.0, 0.0, 0.0]      # the box's centre: sim_mujoco's grasp_offset 0
  orientation: [1.0, 0.0, 0.0, 0.0]
