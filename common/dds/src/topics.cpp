#include "papertrack/dds/topics.hpp"

namespace papertrack::dds {

std::vector<TopicDescription> standard_topics() {
  auto type = [](const dds_topic_descriptor_t& d) { return std::string_view(d.m_typename); };
  return {
      {"CameraInfo", type(papertrack_msg_CameraInfo_desc), "memory_state"},
      {"Paper2D", type(papertrack_msg_Paper2D_desc), "stream"},
      {"Paper3D", type(papertrack_msg_Paper3D_desc), "paper3d"},
      {"WorldState", type(papertrack_msg_WorldState_desc), "stream"},
      {"RobotCommand", type(papertrack_msg_RobotCommand_desc), "robot_command"},
      {"RobotState", type(papertrack_msg_RobotState_desc), "robot_state"},
      {"TaskState", type(papertrack_msg_TaskState_desc), "task_state"},
  };
}

}  // namespace papertrack::dds
