# The typed topics (docs/topics.md): IDL compiled to C by Cyclone DDS's idlc. Only the dds
# layer (common/dds) and services include the generated headers (papertrack_*.h).
# GLOBAL: the dds layer, services and tests link CycloneDDS::ddsc too.
find_package(CycloneDDS REQUIRED GLOBAL)

set(idl_names papertrack_common papertrack_camera papertrack_paper2d papertrack_paper3d
    papertrack_robot papertrack_world)
set(idl_files "")
set(generated_sources "")
foreach(name ${idl_names})
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND generated_sources ${CMAKE_CURRENT_BINARY_DIR}/${name}.c)
endforeach()
# Appendable by default (docs/topics.md, "Types that grow"): a type may gain members at its end
# and a process built from the older IDL (on another PC) still reads it, and the reverse. Each
# struct states its extensibility in the IDL; pure values that cannot grow (Vec3, Pose, ...) are
# @final. The default only covers what does not say (the enums).
idlc_generate(TARGET papertrack_idl_generated FILES ${idl_files}
              INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} DEFAULT_EXTENSIBILITY appendable)

# One static library of the generated code (idlc_generate's own target is an INTERFACE library
# whose sources would be compiled again into every consumer).
add_library(papertrack_idl STATIC ${generated_sources})
add_library(papertrack::idl ALIAS papertrack_idl)
add_dependencies(papertrack_idl papertrack_idl_generated_generate)
target_include_directories(papertrack_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(papertrack_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(papertrack_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
