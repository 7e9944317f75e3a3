# The tracking loop (docs/models.md, "The tracker"): latest detections per camera, marker poses,
# dot rays, and the paper model's update, behind one small class (PaperTracker); and the
# modeller service's core over it (Modeller: cameras as calibrations arrive, tracker rebuilds,
# frames batched into updates), without DDS.
papertrack_library(tracking
  SOURCES src/tracker.cpp src/modeller.cpp
  DEPS papertrack::estimation papertrack::models papertrack::geometry papertrack::markers
  PRIVATE_DEPS papertrack::text)
