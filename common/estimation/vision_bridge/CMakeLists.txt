# MarkerDetector output -> estimation::MarkerPixels (the only code that sees both).
papertrack_library(estimation_vision
  SOURCES src/from_detections.cpp
  DEPS papertrack::estimation papertrack::vision)
