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
   data: [ -8.1923192051904048e-01, -2.6628935108097340e-01,
       5.0788683966367809e-01, -5.7346234436332832e-01,
       3.8041335868710485e-01, -7.2555262809096865e-01, 0.,
       -8.8564985069341606e-01, -4.6435368197821991e-01 ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -3.4999999999999998e-01, 5.0000000000000000e-01,
       5.9999999999999998e-01 ]
