#pragma once
// The papertrack topics (docs/topics.md): each generated type with its topic name and QoS. The
// core of the DDS layer knows the types, never the libraries' equivalents: those conversions are
// per-topic pieces (convert_*.hpp in common/dds/<topic>/, one library each).

#include <string_view>
#include <vector>

#include "papertrack/dds/qos.hpp"
#include "papertrack/dds/sample.hpp"
#include "papertrack_camera.h"
#include "papertrack_paper2d.h"
#include "papertrack_paper3d.h"
#include "papertrack_robot.h"
#include "papertrack_world.h"

namespace papertrack::dds {

// Bounds of the IDL (idl/papertrack_common.idl), for resize().
inline constexpr std::size_t kMaxMarkers = papertrack_msg_kMaxMarkers;
inline constexpr std::size_t kMaxDotsPerMarker = papertrack_msg_kMaxDotsPerMarker;
inline constexpr std::size_t kMaxNodes = papertrack_msg_kMaxNodes;
inline constexpr std::size_t kMaxNodeCoords = papertrack_msg_kMaxNodeCoords;  // 3 per node
inline constexpr std::size_t kMaxNodePaperCoords =
    papertrack_msg_kMaxNodePaperCoords;  // 2 per node
inline constexpr std::size_t kMaxCapsules = papertrack_msg_kMaxCapsules;
inline constexpr std::size_t kMaxHands = papertrack_msg_kMaxHands;
inline constexpr std::size_t kMaxCameras = papertrack_msg_kMaxCameras;

using CameraInfoMsg = papertrack_msg_CameraInfo;
using Paper2DMsg = papertrack_msg_Paper2D;
using Paper3DMsg = papertrack_msg_Paper3D;
using WorldStateMsg = papertrack_msg_WorldState;
using RobotCommandMsg = papertrack_msg_RobotCommand;
using RobotStateMsg = papertrack_msg_RobotState;
using TaskStateMsg = papertrack_msg_TaskState;

#define PAPERTRACK_DDS_TOPIC(TYPE, NAME, PROFILE)                             \
  template <>                                                                 \
  struct TopicTraits<TYPE> {                                                  \
    static const dds_topic_descriptor_t& descriptor() { return TYPE##_desc; } \
    static constexpr const char* kTopicName = NAME;                           \
    static Qos qos() { return PROFILE(); }                                    \
  };

PAPERTRACK_DDS_TOPIC(papertrack_msg_CameraInfo, "CameraInfo", qos::memory_state)
PAPERTRACK_DDS_TOPIC(papertrack_msg_Paper2D, "Paper2D", qos::stream)
PAPERTRACK_DDS_TOPIC(papertrack_msg_Paper3D, "Paper3D", qos::paper3d)
PAPERTRACK_DDS_TOPIC(papertrack_msg_WorldState, "WorldState", qos::stream)
PAPERTRACK_DDS_TOPIC(papertrack_msg_RobotCommand, "RobotCommand", qos::robot_command)
PAPERTRACK_DDS_TOPIC(papertrack_msg_RobotState, "RobotState", qos::robot_state)
PAPERTRACK_DDS_TOPIC(papertrack_msg_TaskState, "TaskState", qos::task_state)
#undef PAPERTRACK_DDS_TOPIC

/// The standard topics: name, type name (as on the wire) and profile name.
struct TopicDescription {
  std::string_view name;
  std::string_view type_name;
  std::string_view profile;  // "memory_state", "stream", "command", "robot_state", ...
};
std::vector<TopicDescription> standard_topics();

}  // namespace papertrack::dds
