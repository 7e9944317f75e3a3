# The pick-up task controller (docs/task.md): a Boost.Statechart state machine fed with PaperState
# and RobotState samples and timer ticks, emitting RobotCommands; the bulge estimate of the
# paper's strategy as a function of plain samples. No DDS, no clock, no simulator.
find_package(Boost 1.74 REQUIRED)
papertrack_library(task
  SOURCES src/bulge_estimate.cpp src/pickup_controller.cpp
  DEPS papertrack::models papertrack::markers papertrack::robot Eigen3::Eigen
  PRIVATE_DEPS Boost::headers)
