// A rig folder (docs/rig.md): the input is split at lines "--- NAME" into files of a fresh
// folder (NAME as given, so names themselves are fuzzed: rig.yaml, cam0.yaml, a.txt, ...), then
// loaded as `papertrack-capture --rig` does. A rig, or CalibrationError with one line.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_support.hpp"
#include "papertrack/geometry/camera_rig.hpp"

using namespace papertrack;
namespace fs = std::filesystem;

namespace {

bool is_plain_name(std::string_view name) {
  if (name.empty() || name.size() > 40 || name == "." || name == "..") return false;
  for (char c : name)
    if (c == '/' || c == '\0') return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path root =
      fs::temp_directory_path() / ("papertrack-fuzz-rig-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  std::string_view rest = fuzz::text_of(data, size);
  std::string name = "cam0.yaml";
  for (;;) {
    const std::size_t next = rest.find("\n--- ");
    const std::string_view body = rest.substr(0, next);
    if (is_plain_name(name)) std::ofstream(root / name, std::ios::binary) << body;
    if (next == std::string_view::npos) break;
    rest.remove_prefix(next + 5);
    const std::size_t eol = rest.find('\n');
    name = std::string(rest.substr(0, eol));
    rest.remove_prefix(eol == std::string_view::npos ? rest.size() : eol + 1);
  }
  try {
    const geometry::CameraRig rig = geometry::load_rig(root);
    if (rig.size() == 0) fuzz::broken("a rig without cameras");
  } catch (const geometry::CalibrationError& e) {
    fuzz::expect_one_line(e.what());
  }
  fs::remove_all(root);
  return 0;
}
