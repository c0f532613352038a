%YAML:1.0
---
# A key that begins with ':' after a space is valid YAML, but OpenCV 4.6's reader builds it as a
# string of negative length (std::length_error): the input layer refuses it first.
# expect: key_begins_with_colon.yaml:10:4: field 'camera_matrix.:cols': a key may not begin with ':'
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   :cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0.1, -0.05, 0., 0., 0. ]
