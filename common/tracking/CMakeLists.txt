# The tracking loop (docs/models.md, "The tracker"): latest detections per camera, marker poses,
# dot rays, and the paper model's update, behind one small class.
papertrack_library(tracking
  SOURCES src/tracker.cpp
  DEPS papertrack::estimation papertrack::models papertrack::geometry papertrack::markers)
