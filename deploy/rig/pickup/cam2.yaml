%YAML:1.0
---
# papertrack camera calibration (docs/rig.md). Camera frame: x right, y down, z forward.
# world_T_camera = [world_R_camera | world_t_camera_m] maps camera to world coordinates;
# world: table plane z = 0, z up, metres.
camera_id: cam2
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.3969000000000001e+03, 0., 6.4079999999999995e+02, 0.,
       1.3977000000000000e+03, 4.7639999999999998e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -5.8000000000000003e-02, 2.7000000000000000e-02,
       1.3999999999999999e-04, 6.0000000000000002e-05, 0. ]
frame_rate_hz: 15.
world_R_camera: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 8.1923192051904048e-01, -2.6628935108097340e-01,
       5.0788683966367809e-01, -5.7346234436332832e-01,
       -3.8041335868710485e-01, 7.2555262809096865e-01, 0.,
       -8.8564985069341606e-01, -4.6435368197821991e-01 ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -3.4999999999999998e-01, -5.0000000000000000e-01,
       5.9999999999999998e-01 ]
