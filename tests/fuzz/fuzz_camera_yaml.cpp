// A camera calibration file's text (docs/rig.md): a camera, or geometry::CalibrationError with one
// line; nothing else may escape.
#include "fuzz_support.hpp"
#include "papertrack/geometry/calibration_io.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const geometry::PinholeCamera camera = geometry::camera_from_yaml(fuzz::text_of(data, size));
    // What was accepted writes back and reads again (the rig tool's save).
    (void)geometry::camera_from_yaml(geometry::camera_to_yaml(camera));
  } catch (const geometry::CalibrationError& e) {
    fuzz::expect_one_line(e.what());
  }
  return 0;
}
