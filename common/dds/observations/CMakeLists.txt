# Paper2D -> estimation::MarkerPixels: what the modeller takes in, converted once.
papertrack_library(dds_observations
  SOURCES src/convert_observations.cpp
  DEPS papertrack::dds_paper2d papertrack::estimation)
