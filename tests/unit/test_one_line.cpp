// text::one_line: error messages that quote an input stay on one line (the fuzzers found a
// newline from a YAML file in a parser's message).
#include <gtest/gtest.h>

#include <string>

#include "papertrack/geometry/calibration_io.hpp"
#include "papertrack/text/one_line.hpp"

namespace papertrack {
namespace {

TEST(OneLine, EscapesControlCharactersOnly) {
  EXPECT_EQ(text::one_line("cam0: fine, 1.5 mm"), "cam0: fine, 1.5 mm");
  EXPECT_EQ(text::one_line("a\nb\tc"), "a\\nb\\tc");
  EXPECT_EQ(text::one_line(std::string("x\0y\x1b[31m\x7f", 9)), "x\\x00y\\x1b[31m\\x7f");
  EXPECT_EQ(text::one_line("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 stays as it is
}

TEST(OneLine, CalibrationErrorsAreOneLine) {
  try {
    geometry::camera_from_yaml("camera_id: \"cam\\n0\"\nimage_width: 1\n");
    ADD_FAILURE() << "accepted";
  } catch (const geometry::CalibrationError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace papertrack
