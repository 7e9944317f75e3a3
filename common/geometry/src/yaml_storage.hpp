#pragma once
// Private to the library: parsing YAML text with cv::FileStorage, with errors as
// CalibrationError messages.

#include <opencv2/core.hpp>
#include <string>
#include <string_view>

namespace papertrack::geometry::internal {

/// Parses `text` (YAML, with or without OpenCV's "%YAML:1.0" directive) into a storage whose root
/// is a map. Throws CalibrationError("<source>: ...") for an empty text, JSON or XML, a parse
/// error (with its line number) or a root that is not a map; `what` names the expected content.
cv::FileStorage open_yaml_map(std::string_view text, const std::string& source,
                              std::string_view what);

/// The whole content of a file; throws CalibrationError("<path>: cannot read ...").
std::string read_file_text(const std::string& path);

}  // namespace papertrack::geometry::internal
