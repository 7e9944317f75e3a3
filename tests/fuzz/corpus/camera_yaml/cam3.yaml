%YAML:1.0
---
# papertrack camera calibration (docs/rig.md). Camera frame: x right, y down, z forward.
# world_T_camera = [world_R_camera | world_t_camera_m] maps camera to world coordinates;
# world: table plane z = 0, z up, metres.
camera_id: cam3
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.3932000000000000e+03, 0., 6.3650000000000000e+02, 0.,
       1.3935000000000000e+03, 483., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -6.4000000000000001e-02, 3.5000000000000003e-02,
       -1.1000000000000000e-04, -1.2999999999999999e-04, 0. ]
frame_rate_hz: 15.
world_R_camera: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ -1., 0., 0., 0., 9.3969262078590843e-01,
       -3.4202014332566871e-01, 0., -3.4202014332566871e-01,
       -9.3969262078590843e-01 ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -2.9999999999999999e-02, 3.8500000000000001e-01,
       8.0000000000000004e-01 ]
