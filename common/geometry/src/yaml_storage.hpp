#pragma once
// Private to the library: reading YAML text (camera files, rig.yaml) with yaml-cpp, errors as
// CalibrationError messages. Reading uses yaml-cpp, not cv::FileStorage, because OpenCV 4.6's YAML
// parser hangs on some malformed text (ten bytes, "---%:0\n-\n-", found by fuzz_camera_yaml) and
// lets a std::length_error out of other text; writing stays with cv::FileStorage, so that the
// files are exactly what OpenCV's own tools write and read (docs/reliability.md).

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <string_view>

#include "papertrack/geometry/calibration_io.hpp"

namespace papertrack::geometry::internal {

/// Parses `text` (YAML, with or without OpenCV's "%YAML:1.0" directive) whose root must be a map.
/// Throws CalibrationError("<source>: ...") for an empty text, JSON or XML, a parse error (with its
/// line number) or a root that is not a map; `what` names the expected content.
YAML::Node open_yaml_map(std::string_view text, const std::string& source, std::string_view what);

/// open_yaml_map, then read(root): with any yaml-cpp exception the reader did not foresee (a
/// question asked of a node that cannot answer it) turned into CalibrationError("<source>: ...").
template <class Read>
auto read_yaml_map(std::string_view text, const std::string& source, std::string_view what,
                   Read&& read) {
  const YAML::Node root = open_yaml_map(text, source, what);
  try {
    return read(root);
  } catch (const YAML::Exception& e) {
    throw CalibrationError(source + ": " + e.msg);
  }
}

/// The field of a map, or nothing when it is absent or empty (`field:` with no value).
std::optional<YAML::Node> field_of(const YAML::Node& map, const char* field);

/// A scalar that is an integer as OpenCV writes one ("1280", "-3"), or nothing.
std::optional<long long> integer_of(const YAML::Node& node);
/// A scalar that is a number ("1.", "1.1318e+03", ".nan", "-.inf", an integer), or nothing.
std::optional<double> number_of(const YAML::Node& node);

/// The whole content of a file; throws CalibrationError("<path>: cannot read ...").
std::string read_file_text(const std::string& path);

}  // namespace papertrack::geometry::internal
