#include "yaml_storage.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "papertrack/geometry/calibration_io.hpp"

namespace papertrack::geometry::internal {
namespace {

std::string_view skip_space(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t' || text.front() == '\r' ||
                           text.front() == '\n')) {
    text.remove_prefix(1);
  }
  return text;
}

// OpenCV's parse errors carry "(<line>): <message>" in the function field.
std::string describe(const cv::Exception& e, int line_offset) {
  const std::string& func = e.func;
  const auto close = func.find("): ");
  if (!func.empty() && func.front() == '(' && close != std::string::npos) {
    const std::string number = func.substr(1, close - 1);
    const std::string message = func.substr(close + 3);
    try {
      return "line " + std::to_string(std::stoi(number) - line_offset) + ": " + message;
    } catch (const std::exception&) {
      return message;
    }
  }
  return e.err;
}

}  // namespace

cv::FileStorage open_yaml_map(std::string_view text, const std::string& source,
                              std::string_view what) {
  const std::string_view body = skip_space(text);
  if (body.empty()) throw CalibrationError(source + ": file is empty");
  if (body.front() == '{' || body.front() == '<') {
    throw CalibrationError(source + ": not a YAML file (looks like JSON or XML)");
  }
  // OpenCV recognises YAML by its "%YAML" directive; accept plain YAML without one.
  const int skipped_lines =
      static_cast<int>(std::count(text.begin(), text.begin() + (body.data() - text.data()), '\n'));
  std::string yaml(body);
  int line_offset = -skipped_lines;
  if (body.substr(0, 5) != "%YAML") {
    yaml = "%YAML:1.0\n" + yaml;
    line_offset += 1;
  }
  cv::FileStorage storage;
  try {
    storage.open(yaml,
                 cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw CalibrationError(source + ": not valid YAML (" + describe(e, line_offset) + ")");
  }
  if (!storage.isOpened() || !storage.root().isMap()) {
    throw CalibrationError(source + ": not a YAML map of " + std::string(what));
  }
  return storage;
}

std::string read_file_text(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw CalibrationError(path + ": cannot read: not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw CalibrationError(path + ": cannot read");
  return text.str();
}

}  // namespace papertrack::geometry::internal
