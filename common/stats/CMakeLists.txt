# Summary statistics of measured figures (percentiles, medians) for reports: timings of the
# services, the monitor and the benchmarks, marker sizes of a rig. Standard library only.
papertrack_library(stats SOURCES src/percentile.cpp)
