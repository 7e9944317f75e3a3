# Paper2D as received: its header and the checks a sample passes before use (markers only, so
# that the monitor counts drops without linking the detector or the estimation).
papertrack_library(dds_paper2d
  SOURCES src/paper2d.cpp
  DEPS papertrack::dds papertrack::markers)
