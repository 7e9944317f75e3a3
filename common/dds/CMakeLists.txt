# The DDS layer (docs/dds.md): RAII over Cyclone DDS's C API, QoS profiles, the waitset loop,
# configurations, discovery, and conversions between the generated IDL structs (papertrack::idl)
# and the libraries' types. With services/, the only code that includes Cyclone or IDL headers.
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
          src/convert.cpp src/validate.cpp src/message_json.cpp src/discovery.cpp
  DEPS papertrack::idl papertrack::process papertrack::geometry papertrack::vision
       papertrack::models papertrack::sim papertrack::markers nlohmann_json::nlohmann_json
       CycloneDDS::ddsc)
target_include_directories(papertrack_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
