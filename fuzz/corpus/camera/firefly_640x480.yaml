%YAML:1.0
---
# The on-board camera of the paper's prototype (§IV-A: a PointGrey Firefly MV, 640x480, 1/3"
# sensor, 6 um pixels) with a 3.5 mm lens: f = 3.5 mm / 6 um = 583 px, ~58 deg horizontal field of
# view. Nominal values in the format OpenCV's calibration sample (calibration.cpp) writes; replace
# them with your own calibration (docs/vision.md).
calibration_time: "nominal"
image_width: 640
image_height: 480
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 583.0, 0., 319.5, 0., 583.0, 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -0.28, 0.09, 0.0005, -0.0003, -0.012 ]
avg_reprojection_error: 0.0
