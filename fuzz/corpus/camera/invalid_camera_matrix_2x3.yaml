%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 2
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0.1, -0.05, 0., 0., 0. ]
# expect: 'camera_matrix' must be 3x3
