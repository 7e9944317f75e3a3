#pragma once
// JSON of every papertrack message (the monitor's echo, logs, tests). Field names are the IDL's.

#include <nlohmann/json.hpp>
#include <string>

#include "papertrack/dds/topics.hpp"

namespace papertrack::dds {

nlohmann::json to_json(const CameraInfoMsg& m);
nlohmann::json to_json(const Paper2DMsg& m);
nlohmann::json to_json(const Paper3DMsg& m);
nlohmann::json to_json(const WorldStateMsg& m);
nlohmann::json to_json(const RobotCommandMsg& m);
nlohmann::json to_json(const RobotStateMsg& m);
nlohmann::json to_json(const TaskStateMsg& m);

/// The instance key as text ("" for unkeyed Paper3D and WorldState).
std::string key_of(const CameraInfoMsg& m);
std::string key_of(const Paper2DMsg& m);
std::string key_of(const Paper3DMsg& m);
std::string key_of(const WorldStateMsg& m);
std::string key_of(const RobotCommandMsg& m);
std::string key_of(const RobotStateMsg& m);
std::string key_of(const TaskStateMsg& m);

}  // namespace papertrack::dds
