# The paper's object (§IV, Fig. 2): a bottle on a stand, with LED markers around it that the
# on-board camera sees. Object frame: the bottle's centre (the body frame sim_mujoco's object_pose
# reports), z up, +x towards the side the vehicle approaches from. The LEDs sit on a U-shaped
# frame on the stand, around the bottle's silhouette seen from +x (the bottle is 5 x 5 x 6 cm, so
# |y| > 0.025 and z < -0.03 stay clear of it), all facing +x. Three of them stand forward on short
# posts (x = 0.09 instead of 0.04): LEDs at different depths make the orientation observable at
# range (a flat pattern's tilt is ill-conditioned far away). The pattern has no symmetry, so every
# view has one pose.
name: paper_bottle
description: bottle on a stand, six LEDs on a U-frame around it facing +x
led_diameter: 0.005          # [m] 5 mm LEDs
view_half_angle_deg: 70      # visible within 70 degrees of their axis
default_normal: [1, 0, 0]
leds:
  - {name: left_top,     position: [0.04, -0.090,  0.060]}
  - {name: right_top,    position: [0.09,  0.075,  0.085]}
  - {name: right_mid,    position: [0.04,  0.100, -0.015]}
  - {name: right_bottom, position: [0.09,  0.060, -0.080]}
  - {name: left_bottom,  position: [0.04, -0.045, -0.095]}
  - {name: left_mid,     position: [0.09, -0.105, -0.020]}
grasp_point:
  position: [0.0, 0.0, 0.0]      # the gripper closes around the bottle's centre
  orientation: [1.0, 0.0, 0.0, 0.0]
