%YAML:1.0
---
# papertrack camera calibration (docs/rig.md). Camera frame: x right, y down, z forward.
# world_T_camera = [world_R_camera | world_t_camera_m] maps camera to world coordinates;
# world: table plane z = 0, z up, metres.
camera_id: cam0
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.1318000000000000e+03, 0., 6.4229999999999995e+02, 0.,
       1.1324000000000001e+03, 4.7789999999999998e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -8.6999999999999994e-02, 4.5999999999999999e-02,
       1.2000000000000000e-04, -8.0000000000000007e-05,
       -1.0999999999999999e-02 ]
frame_rate_hz: 15.
world_R_camera: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., -1., 0., 0., 0., -1. ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 0., 8.8500000000000001e-01 ]
