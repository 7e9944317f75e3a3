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
   data: [ 9.8480775301220802e-01, -1.6317591116653490e-01,
       5.9391174613884726e-02, -1.7364817766693041e-01,
       -9.2541657839832336e-01, 3.3682408883346515e-01, 0.,
       -3.4202014332566866e-01, -9.3969262078590843e-01 ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -5.5000000000000000e-02, -4.2499999999999999e-01,
       8.1499999999999995e-01 ]
