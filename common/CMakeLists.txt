# Libraries in dependency order; each has one job (docs/architecture.md).
add_subdirectory(markers)
add_subdirectory(vision)

# Everything, for tests and tools that use the whole stack.
add_library(papertrack_all INTERFACE)
target_link_libraries(papertrack_all INTERFACE papertrack::markers papertrack::vision)
