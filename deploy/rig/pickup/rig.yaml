%YAML:1.0
---
# papertrack camera rig (docs/rig.md): one <camera_id>.yaml per camera.
world_frame: "table plane z = 0, z up, metres"
workspace_x_m: [ -5.0000000000000000e-01, 5.0000000000000000e-01 ]
workspace_y_m: [ -3.4999999999999998e-01, 3.4999999999999998e-01 ]
