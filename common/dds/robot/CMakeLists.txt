# RobotCommand, RobotState, TaskState <-> the robot interface's value types (common/robot), with
# the checks a received sample passes.
papertrack_library(dds_robot
  SOURCES src/convert_robot.cpp
  DEPS papertrack::dds_values papertrack::robot)
