# Child processes owned RAII-style, launch plans, and the supervisor that starts, watches and
# stops services (papertrack launch, the demo, integration tests). POSIX only; no DDS.
find_package(nlohmann_json REQUIRED)
papertrack_library(process
  SOURCES src/child_process.cpp src/launch_plan.cpp src/supervisor.cpp src/stop_signal.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json papertrack::text)
