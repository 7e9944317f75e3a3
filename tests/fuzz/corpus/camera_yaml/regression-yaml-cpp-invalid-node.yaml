%YAML:1.0
---
# papertrack camera calibration (docs/rig.md). Camera frame: x right, y down, z fomera = [world_R_camera | world_t_cam metres.
camera_id: cam0
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix:
   rows%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%: 3
   cols: 3
   dt: d
   data: [ 3.1415926535897931e+00, 0., 0. ]
world_t_camera_m: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 0., 8.8500000000000001e-01 ]
