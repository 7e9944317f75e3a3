# Summary statistics of measured figures (percentiles, medians) and the thread CPU clock for reports: timings of the
# services, the monitor and the benchmarks, marker sizes of a rig. Standard library only.
papertrack_library(stats SOURCES src/percentile.cpp src/cpu_time.cpp)
