# What every DDS service shares: its DDS flags (domain, configuration, partition), the rig and the
# layout it works with, and the clock of capture times. A library of services/, not of common/,
# because it joins command lines to DDS.
add_library(papertrack_service_support STATIC service_support.cpp)
add_library(papertrack::service_support ALIAS papertrack_service_support)
target_include_directories(papertrack_service_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(papertrack_service_support PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(papertrack_service_support PUBLIC papertrack::cli papertrack::dds
                      papertrack::geometry papertrack::markers papertrack::camera)
