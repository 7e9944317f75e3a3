# The robot's interface as value types (docs/robot.md): what a task controller commands of two
# hands and what a robot driver reports back, the hands' kinematics (where the fingertips are for
# a wrist pose and an opening), and the command deadline every driver keeps. No DDS, no simulator:
# the task controller, the simulated robot and a real arm driver all speak these.
papertrack_library(robot
  SOURCES src/hand_geometry.cpp src/command_deadline.cpp src/task_state.cpp src/robot_clock.cpp
  DEPS Eigen3::Eigen)
