%YAML:1.0
---
# papertrack camera calibration (docs/rig.md). Camera frame: x right, y down, z forward.
# world_T_camera = [world_R_camera | world_t_camera_m] maps camera to world coordinates;
# world: table plane z = 0, z up, metres.
camera_id: cam4
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.3974000000000001e+03, 0., 6.4310000000000002e+02, 0.,
       1.3983000000000000e+03, 4.7880000000000001e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -5.8999999999999997e-02, 2.9999999999999999e-02,
       6.9999999999999994e-05, 1.0000000000000000e-04, 0. ]
frame_rate_hz: 15.
world_R_camera: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 8.1923192051904059e-01, 2.6628935108097329e-01,
       -5.0788683966367787e-01, 5.7346234436332810e-01,
       -3.8041335868710491e-01, 7.2555262809096877e-01, 0.,
       -8.8564985069341595e-01, -4.6435368197821991e-01 ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 3.4999999999999998e-01, -5.0000000000000000e-01,
       5.9999999999999998e-01 ]
