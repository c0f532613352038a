%YAML:1.0
---
# The paper's Firefly MV (640x480, 6 um pixels) with a 2.5 mm lens instead of 3.5 mm: f = 2.5 mm /
# 6 um = 420 px, ~75 deg horizontal field of view (~80 deg with the barrel distortion). The camera
# of configs/graphs/sim_pick_and_place_vision.yaml: the sweep's starts put the object up to 32 deg
# to the side of the vehicle's heading at 1.2 m, outside the 3.5 mm lens's 58 deg. Nominal values
# (the distortion of firefly_640x480.yaml), in the format OpenCV's calibration sample writes.
calibration_time: "nominal"
image_width: 640
image_height: 480
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 420.0, 0., 319.5, 0., 420.0, 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -0.28, 0.09, 0.0005, -0.0003, -0.012 ]
avg_reprojection_error: 0.0
