# The DDS layer (docs/dds.md). Its core, papertrack::dds: RAII over Cyclone DDS's C API, the
# topics' names and QoS profiles, the waitset loop, configurations, discovery, signal shutdown and
# JSON of messages; it depends on Cyclone, the IDL and StopSignal only, so that a program that only
# needs DDS (the monitor) builds against nothing else. The conversions between the generated IDL
# structs and the libraries' types are per-topic pieces in the folders below, one small library
# each, linked by who converts that topic. With services/, the only code that includes Cyclone or
# IDL headers.
find_package(nlohmann_json REQUIRED)

# deploy/dds/*.xml are the one source of the configurations: compiled in as text.
set(dds_configs ${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml
                ${PROJECT_SOURCE_DIR}/deploy/dds/multihost-unicast.xml.in)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${dds_configs})
file(READ ${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml loopback_xml)
file(READ ${PROJECT_SOURCE_DIR}/deploy/dds/multihost-unicast.xml.in unicast_xml)
set(configs_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/dds_configs.inc)
set(configs_text "constexpr const char* kLoopbackXml = R\"xml(${loopback_xml})xml\";\n")
string(APPEND configs_text "constexpr const char* kUnicastTemplate = R\"xml(${unicast_xml})xml\";\n")
# Written verbatim (configure_file would replace the template's @PLACEHOLDERS@), then copied
# only when it changed, so that a re-configure does not rebuild the library.
file(WRITE ${configs_inc}.tmp "${configs_text}")
configure_file(${configs_inc}.tmp ${configs_inc} COPYONLY)

papertrack_library(dds
  SOURCES src/qos.cpp src/domain.cpp src/topics.cpp src/waitset.cpp src/shutdown.cpp
          src/incarnation.cpp src/liveliness.cpp
          src/message_json.cpp src/discovery.cpp src/cdr.cpp
  DEPS papertrack::idl papertrack::process nlohmann_json::nlohmann_json CycloneDDS::ddsc)
target_include_directories(papertrack_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Per-topic conversion pieces (convert_*.hpp): each beside the library whose types it converts.
add_subdirectory(values)       # Pose, QuatPose, Vec3, Face          -> Eigen, markers
add_subdirectory(camera_info)  # CameraInfo <-> PinholeCamera        -> geometry
add_subdirectory(paper2d)      # Paper2D header, Paper2DValidator    -> markers
add_subdirectory(detections)   # Paper2D <-> vision::DetectedMarker  -> vision
add_subdirectory(observations) # Paper2D -> estimation observations  -> estimation
add_subdirectory(paper3d)      # Paper3D <-> models::PaperState      -> models
add_subdirectory(robot)        # RobotCommand, RobotState, TaskState -> robot
add_subdirectory(world_state)  # WorldState <-> sim::WorldState      -> sim, robot
