%YAML:1.0
---
# peripheral_left: model intrinsics of the simulated head (640x480, square pixels, no distortion).
# Peripheral: 4 mm lens on a 1/3" sensor, horizontal field of view about 62 deg.
# A real head replaces this file with its own calibration (same fields, as OpenCV writes them).
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 533.0, 0., 319.5, 0., 533.0, 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
