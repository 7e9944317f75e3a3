# The pick-up in one process (docs/pickup.md): the simulated robot and its sheet, the five
# rendered cameras, the detector, the tracker and the task controller, stepped on the world's
# clock and judged against the ground truth. The evaluation's statistics and the closed-loop
# test run on it; the services run the same libraries over DDS.
papertrack_library(trials
  SOURCES src/pickup_trial.cpp
  DEPS papertrack::robot_sim papertrack::task papertrack::tracking papertrack::evaluation
       papertrack::geometry papertrack::markers
  PRIVATE_DEPS papertrack::sim papertrack::vision papertrack::estimation_vision papertrack::stats)
