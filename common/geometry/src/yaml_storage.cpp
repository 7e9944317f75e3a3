#include "yaml_storage.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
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

}  // namespace

YAML::Node open_yaml_map(std::string_view text, const std::string& source, std::string_view what) {
  const std::string_view body = skip_space(text);
  if (body.empty()) throw CalibrationError(source + ": file is empty");
  if (body.front() == '{' || body.front() == '<') {
    throw CalibrationError(source + ": not a YAML file (looks like JSON or XML)");
  }
  // OpenCV's "%YAML:1.0" is not a YAML directive yaml-cpp reads: blank it, keeping line numbers.
  std::string yaml(text);
  const std::size_t at = static_cast<std::size_t>(body.data() - text.data());
  if (body.substr(0, 5) == "%YAML") {
    const std::size_t eol = yaml.find('\n', at);
    yaml.replace(at, (eol == std::string::npos ? yaml.size() : eol) - at, "");
  }
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw CalibrationError(source + ": not valid YAML (line " + std::to_string(e.mark.line + 1) +
                           ": " + e.msg + ")");
  } catch (const YAML::Exception& e) {
    throw CalibrationError(source + ": not valid YAML (" + e.msg + ")");
  }
  if (!root.IsMap()) throw CalibrationError(source + ": not a YAML map of " + std::string(what));
  return root;
}

std::optional<YAML::Node> field_of(const YAML::Node& map, const char* field) {
  const YAML::Node node = map[field];
  if (!node.IsDefined() || node.IsNull()) return std::nullopt;
  return node;
}

// yaml-cpp: a missing key of a const map gives an invalid node whose Type() throws; IsDefined()
// is the one safe question to ask it first (found by fuzz_camera_yaml).
std::optional<long long> integer_of(const YAML::Node& node) {
  if (!node.IsDefined() || !node.IsScalar()) return std::nullopt;
  std::string_view s = node.Scalar();
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long value = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (error != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return value;
}

std::optional<double> number_of(const YAML::Node& node) {
  if (!node.IsDefined() || !node.IsScalar()) return std::nullopt;
  std::string s = node.Scalar();
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // YAML's (and OpenCV's) spellings of the special values.
  if (lower == ".nan") return std::numeric_limits<double>::quiet_NaN();
  if (lower == ".inf" || lower == "+.inf") return std::numeric_limits<double>::infinity();
  if (lower == "-.inf") return -std::numeric_limits<double>::infinity();
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front())) ||
      lower.find_first_of("xn") != std::string::npos)  // no hex floats, "nan" or "inf" words
    return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE) return std::nullopt;
  return value;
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
