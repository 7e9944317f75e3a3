# Paper3D <-> models::PaperState.
papertrack_library(dds_paper3d
  SOURCES src/convert_paper3d.cpp
  DEPS papertrack::dds_values papertrack::models)
