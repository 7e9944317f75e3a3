# Paper2D <-> vision::DetectedMarker: what a capture process publishes of its detector's output.
papertrack_library(dds_detections
  SOURCES src/convert_detections.cpp
  DEPS papertrack::dds_paper2d papertrack::dds_values papertrack::vision)
