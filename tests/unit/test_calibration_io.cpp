// Camera calibration files: exact round trips in both rotation forms, files as OpenCV's own
// FileStorage writes them, and a CalibrationError naming file and field for every bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <string>

#include "papertrack/geometry/calibration_io.hpp"
#include "support/scratch.hpp"

namespace papertrack::geometry {
namespace {

namespace fs = std::filesystem;

PinholeCamera sample_camera() {
  CameraIntrinsics k;
  k.fx = 1234.5678901234567;
  k.fy = 1236.1000000000001;
  k.cx = 641.23456789;
  k.cy = 478.98765432;
  k.distortion = {-0.0812345678901, 0.0234567890123, 1.23456789e-4, -9.87654321e-5,
                  -0.0034567890123};
  k.width_px = 1280;
  k.height_px = 960;
  const Pose3 pose = look_at({0.31, -0.42, 0.87}, {0.02, 0.05, 0.0}, Eigen::Vector3d::UnitZ());
  return PinholeCamera("cam3", k, pose, 15.0);
}

void expect_same(const PinholeCamera& a, const PinholeCamera& b, double tolerance) {
  EXPECT_EQ(a.id(), b.id());
  const CameraIntrinsics &ka = a.intrinsics(), &kb = b.intrinsics();
  EXPECT_EQ(ka.width_px, kb.width_px);
  EXPECT_EQ(ka.height_px, kb.height_px);
  EXPECT_NEAR(ka.fx, kb.fx, tolerance);
  EXPECT_NEAR(ka.fy, kb.fy, tolerance);
  EXPECT_NEAR(ka.cx, kb.cx, tolerance);
  EXPECT_NEAR(ka.cy, kb.cy, tolerance);
  EXPECT_NEAR(ka.skew, kb.skew, tolerance);
  EXPECT_NEAR(ka.distortion.k1, kb.distortion.k1, tolerance);
  EXPECT_NEAR(ka.distortion.k2, kb.distortion.k2, tolerance);
  EXPECT_NEAR(ka.distortion.p1, kb.distortion.p1, tolerance);
  EXPECT_NEAR(ka.distortion.p2, kb.distortion.p2, tolerance);
  EXPECT_NEAR(ka.distortion.k3, kb.distortion.k3, tolerance);
  EXPECT_EQ(a.frame_rate_hz(), b.frame_rate_hz());
  EXPECT_LE((a.world_T_camera().matrix() - b.world_T_camera().matrix()).cwiseAbs().maxCoeff(),
            tolerance);
}

TEST(CalibrationIo, MatrixFormRoundTripsExactly) {
  const PinholeCamera camera = sample_camera();
  const fs::path file = papertrack::testing::scratch_dir("matrix") / "cam3.yaml";
  write_camera_file(file, camera);
  const PinholeCamera back = read_camera_file(file);
  // 17 significant digits: every double reads back bit for bit.
  expect_same(camera, back, 0.0);
  EXPECT_EQ(camera_to_yaml(back), camera_to_yaml(camera));
}

TEST(CalibrationIo, RodriguesFormRoundTrips) {
  const PinholeCamera camera = sample_camera();
  const std::string text = camera_to_yaml(camera, RotationFormat::kRodrigues);
  EXPECT_NE(text.find("\nworld_r_camera:"), std::string::npos);
  EXPECT_EQ(text.find("\nworld_R_camera:"), std::string::npos);
  expect_same(camera, camera_from_yaml(text), 1e-12);
}

TEST(CalibrationIo, FrameRateIsOptional) {
  const PinholeCamera camera(sample_camera().id(), sample_camera().intrinsics(),
                             sample_camera().world_T_camera());
  const std::string text = camera_to_yaml(camera);
  EXPECT_EQ(text.find("frame_rate_hz"), std::string::npos);
  EXPECT_EQ(camera_from_yaml(text).frame_rate_hz(), 0.0);
}

// Issue 15: exposure and lens are optional; an old file gets CameraOptics' defaults and writes
// back without them, a stated set round-trips exactly, a bad value names its field.
TEST(CalibrationIo, OpticsAreOptional) {
  const std::string old_text = camera_to_yaml(sample_camera());
  EXPECT_EQ(old_text.find("exposure_s"), std::string::npos);
  const PinholeCamera old_file = camera_from_yaml(old_text);
  EXPECT_FALSE(old_file.optics_stated());
  EXPECT_EQ(old_file.optics().exposure_s, 0.010);
  EXPECT_EQ(old_file.optics().f_number, 2.0);
  EXPECT_EQ(camera_to_yaml(old_file), old_text);

  PinholeCamera camera = sample_camera();
  camera.set_optics({0.004, 2.8, 4.8, 0.9});
  const PinholeCamera back = camera_from_yaml(camera_to_yaml(camera));
  EXPECT_TRUE(back.optics_stated());
  EXPECT_EQ(back.optics().exposure_s, 0.004);
  EXPECT_EQ(back.optics().f_number, 2.8);
  EXPECT_EQ(back.optics().pixel_pitch_um, 4.8);
  EXPECT_EQ(back.optics().focus_distance_m, 0.9);

  // One field alone is enough; the others keep their defaults.
  const std::string one = old_text + "exposure_s: 0.02\n";
  EXPECT_EQ(camera_from_yaml(one).optics().exposure_s, 0.02);
  EXPECT_EQ(camera_from_yaml(one).optics().f_number, 2.0);
  try {
    camera_from_yaml(old_text + "f_number: 0\n", "cam3.yaml");
    FAIL() << "f_number 0 was accepted";
  } catch (const CalibrationError& e) {
    EXPECT_EQ(std::string(e.what()), "cam3.yaml: f_number: must be > 0, got 0");
  }
}

// A file written by OpenCV's own FileStorage, the way its calibration sample writes
// camera_matrix and distortion_coefficients, with the pose added.
std::string opencv_written(const cv::Mat& distortion, bool rodrigues) {
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "calibration_time"
      << "Thu Jan  1 00:00:00 2026";
  out << "nframes" << 20;
  out << "image_width" << 1280;
  out << "image_height" << 960;
  out << "camera_matrix" << (cv::Mat_<double>(3, 3) << 1200, 0, 640, 0, 1201, 481, 0, 0, 1);
  out << "distortion_coefficients" << distortion;
  out << "avg_reprojection_error" << 0.21;
  out << "camera_id"
      << "usb-left";
  if (rodrigues) {
    out << "world_r_camera" << (cv::Mat_<double>(3, 1) << 3.0, 0.1, -0.2);
  } else {
    out << "world_R_camera" << (cv::Mat_<double>(3, 3) << 1, 0, 0, 0, -1, 0, 0, 0, -1);
  }
  out << "world_t_camera_m" << (cv::Mat_<double>(3, 1) << 0.1, 0.2, 0.9);
  return out.releaseAndGetString();
}

TEST(CalibrationIo, ReadsFilesAsOpenCvWritesThem) {
  const cv::Mat column = (cv::Mat_<double>(5, 1) << -0.08, 0.02, 1e-4, -2e-4, 0.003);
  const PinholeCamera camera = camera_from_yaml(opencv_written(column, false), "opencv.yml");
  EXPECT_EQ(camera.id(), "usb-left");
  EXPECT_EQ(camera.width_px(), 1280);
  EXPECT_EQ(camera.intrinsics().fy, 1201);
  EXPECT_EQ(camera.intrinsics().cy, 481);
  EXPECT_EQ(camera.intrinsics().distortion.p2, -2e-4);
  EXPECT_EQ(camera.intrinsics().distortion.k3, 0.003);
  // Looking straight down from 0.9 m: the table origin is 0.9 m ahead.
  EXPECT_NEAR((camera.camera_T_world() * Eigen::Vector3d::Zero()).z(), 0.9, 1e-15);

  // 1x5 row vector, 4 coefficients (k3 = 0), 8 with zero rational terms.
  const cv::Mat row = column.t();
  EXPECT_EQ(camera_from_yaml(opencv_written(row, false)).intrinsics().distortion.k3, 0.003);
  const cv::Mat four = (cv::Mat_<double>(1, 4) << -0.08, 0.02, 1e-4, -2e-4);
  EXPECT_EQ(camera_from_yaml(opencv_written(four, false)).intrinsics().distortion.k3, 0.0);
  const cv::Mat eight = (cv::Mat_<double>(8, 1) << -0.08, 0.02, 1e-4, -2e-4, 0.003, 0, 0, 0);
  EXPECT_EQ(camera_from_yaml(opencv_written(eight, false)).intrinsics().distortion.k1, -0.08);
  const cv::Mat fourteen = cv::Mat::zeros(1, 14, CV_64F);
  EXPECT_NO_THROW(camera_from_yaml(opencv_written(fourteen, false)));
  // float matrices (dt: f) are fine too.
  cv::Mat as_float;
  column.convertTo(as_float, CV_32F);
  EXPECT_NEAR(camera_from_yaml(opencv_written(as_float, false)).intrinsics().distortion.k1, -0.08,
              1e-8);

  const PinholeCamera turned = camera_from_yaml(opencv_written(column, true));
  const Eigen::Vector3d r(3.0, 0.1, -0.2);
  EXPECT_LT((turned.world_T_camera().linear() - rotation_from_rodrigues(r)).norm(), 1e-15);
}

TEST(CalibrationIo, AcceptsPlainYamlWithoutTheDirective) {
  std::string text = camera_to_yaml(sample_camera());
  text = text.substr(text.find("---") + 4);  // drop "%YAML:1.0\n---\n"
  expect_same(camera_from_yaml(text), sample_camera(), 0.0);
}

// ---- Errors ----------------------------------------------------------------------------------

// The fields of a valid file, each as the YAML text after "key: ".
std::map<std::string, std::string> valid_fields() {
  return {
      {"camera_id", "cam0"},
      {"image_width", "1280"},
      {"image_height", "960"},
      {"camera_matrix",
       "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1200., 0., 639.5, 0., "
       "1200., 479.5, 0., 0., 1. ]"},
      {"distortion_coefficients",
       "!!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n   data: [ -0.08, 0.02, 1.e-4, "
       "-1.e-4, 0. ]"},
      {"frame_rate_hz", "15."},
      {"world_R_camera",
       "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., -1., 0., "
       "0., 0., -1. ]"},
      {"world_t_camera_m",
       "!!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., 0., "
       "0.9 ]"},
  };
}

std::string to_text(const std::map<std::string, std::string>& fields) {
  std::string text = "%YAML:1.0\n---\n";
  for (const auto& [key, value] : fields)
    text += key + ": " + value + "\n";
  return text;
}

std::string with(const std::string& key, const std::string& value) {
  auto fields = valid_fields();
  fields[key] = value;
  return to_text(fields);
}

std::string without(const std::string& key) {
  auto fields = valid_fields();
  fields.erase(key);
  return to_text(fields);
}

std::string matrix(int rows, int cols, const std::string& data) {
  return "!!opencv-matrix\n   rows: " + std::to_string(rows) +
         "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]";
}

// Reading `text` from a file throws a CalibrationError whose message names the file and
// contains `expected`.
void expect_error(const std::string& text, const std::string& expected) {
  const fs::path file = papertrack::testing::scratch_dir("errors") / "bad.yaml";
  std::ofstream(file) << text;
  try {
    read_camera_file(file);
    ADD_FAILURE() << "no error; expected one naming '" << expected << "' for:\n" << text;
  } catch (const CalibrationError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos)
        << "message '" << message << "' lacks '" << expected << "'";
  }
}

TEST(CalibrationIo, TheValidFixtureIsValid) {
  EXPECT_NO_THROW(camera_from_yaml(to_text(valid_fields())));
}

TEST(CalibrationIoErrors, MissingFields) {
  for (const char* field : {"camera_id", "image_width", "image_height", "camera_matrix",
                            "distortion_coefficients", "world_R_camera", "world_t_camera_m"}) {
    expect_error(without(field), std::string(field) + ": missing");
  }
}

TEST(CalibrationIoErrors, WrongShapesAndTypes) {
  expect_error(with("camera_matrix", matrix(2, 3, "1200, 0, 640, 0, 1200, 480")),
               "camera_matrix: expected 3x3, got 2x3");
  expect_error(with("camera_matrix", "1200"), "camera_matrix: expected an opencv-matrix");
  expect_error(with("camera_matrix", matrix(3, 3, "1200, 0, 640, 0, 1200, 480")),
               "camera_matrix: malformed opencv-matrix");
  // A corrupt size is refused before anything is allocated for it (found by fuzz_camera_yaml).
  expect_error(with("distortion_coefficients", matrix(5, 1 << 30, "0, 0, 0, 0, 0")),
               "distortion_coefficients: malformed opencv-matrix (rows and cols");
  expect_error(with("world_R_camera", matrix(-3, 3, "1, 0, 0")),
               "world_R_camera: malformed opencv-matrix (rows and cols");
  expect_error(with("world_R_camera", "!!opencv-matrix\n   cols: 3\n   data: [ 1, 0, 0 ]"),
               "world_R_camera: malformed opencv-matrix (rows and cols");
  expect_error(with("world_R_camera", "!!opencv-matrix\n   rows: 1\n   cols: 3\n"),
               "world_R_camera: malformed opencv-matrix (data must hold");
  expect_error(with("camera_matrix", matrix(3, 3, "1200, 0, 640, 0, 1200, 480, 0, 0.1, 1")),
               "camera_matrix: expected the form");
  expect_error(with("distortion_coefficients", matrix(1, 3, "0.1, 0, 0")),
               "distortion_coefficients: expected 4, 5, 8, 12 or 14 coefficients, got 3");
  expect_error(with("distortion_coefficients", matrix(2, 4, "0, 0, 0, 0, 0, 0, 0, 0")),
               "distortion_coefficients: expected a 1xN or Nx1 vector, got 2x4");
  expect_error(with("distortion_coefficients", matrix(8, 1, "-0.08, 0.02, 0, 0, 0, 0.5, 0, 0")),
               "distortion_coefficients: coefficient 5");
  expect_error(with("world_R_camera", matrix(3, 2, "1, 0, 0, 1, 0, 0")),
               "world_R_camera: expected 3x3");
  expect_error(with("world_t_camera_m", matrix(2, 1, "0, 0.9")),
               "world_t_camera_m: expected 3 elements, got 2");
  expect_error(with("world_t_camera_m", "[ 0, zero, 0.9 ]"),
               "world_t_camera_m: expected a sequence of numbers");
  expect_error(with("image_width", "1280.5"), "image_width: expected an integer");
  expect_error(with("image_height", "tall"), "image_height: expected an integer");
  expect_error(with("camera_id", "[ 1, 2 ]"), "camera_id: expected a string");
  expect_error(with("camera_id", "\"cam 0/left\""), "camera_id: 'cam 0/left' is not a valid id");
  expect_error(with("frame_rate_hz", "fast"), "frame_rate_hz: expected a number");
}

TEST(CalibrationIoErrors, NanAndInfinity) {
  expect_error(with("camera_matrix", matrix(3, 3, "1200, 0, .nan, 0, 1200, 480, 0, 0, 1")),
               "camera_matrix: element (0,2) is NaN");
  expect_error(with("distortion_coefficients", matrix(5, 1, "-0.08, .inf, 0, 0, 0")),
               "distortion_coefficients: element (1,0) is inf");
  expect_error(with("world_t_camera_m", "[ 0., -.inf, 0.9 ]"), "world_t_camera_m: element (1,0)");
  expect_error(with("world_R_camera", matrix(3, 3, "1, 0, 0, 0, -1, 0, 0, 0, .nan")),
               "world_R_camera: element (2,2) is NaN");
  expect_error(with("frame_rate_hz", ".nan"), "frame_rate_hz: is NaN");
  auto fields = valid_fields();
  fields.erase("world_R_camera");
  fields["world_r_camera"] = "[ 3.14, .nan, 0 ]";
  expect_error(to_text(fields), "world_r_camera: element (1,0) is NaN");
}

TEST(CalibrationIoErrors, ImpossibleValues) {
  expect_error(with("camera_matrix", matrix(3, 3, "0, 0, 640, 0, 1200, 480, 0, 0, 1")),
               "camera_matrix: fx must be > 0, got 0");
  expect_error(with("camera_matrix", matrix(3, 3, "1200, 0, 640, 0, -1200, 480, 0, 0, 1")),
               "camera_matrix: fy must be > 0, got -1200");
  expect_error(with("image_width", "0"), "image_width: must be > 0, got 0");
  expect_error(with("image_height", "-960"), "image_height: must be > 0, got -960");
  expect_error(with("camera_matrix", matrix(3, 3, "1200, 0, 2000, 0, 1200, 480, 0, 0, 1")),
               "camera_matrix: principal point (2000, 480) is far outside the 1280x960 image");
  expect_error(with("camera_matrix", matrix(3, 3, "1200, 0, 640, 0, 1200, -600, 0, 0, 1")),
               "camera_matrix: principal point");
  expect_error(with("frame_rate_hz", "0"), "frame_rate_hz: must be > 0");
  expect_error(with("frame_rate_hz", "-15"), "frame_rate_hz: must be > 0");
}

TEST(CalibrationIoErrors, NotARotation) {
  // Scaled, sheared, and a reflection (det -1, orthonormal).
  expect_error(with("world_R_camera", matrix(3, 3, "1.001, 0, 0, 0, -1, 0, 0, 0, -1")),
               "world_R_camera: not a rotation: max |R^T R - I| =");
  expect_error(with("world_R_camera", matrix(3, 3, "1, 0.01, 0, 0, -1, 0, 0, 0, -1")),
               "world_R_camera: not a rotation");
  expect_error(with("world_R_camera", matrix(3, 3, "1, 0, 0, 0, 1, 0, 0, 0, -1")),
               "world_R_camera: not a rotation: det = -1");
  // Within 1e-6 of orthonormal is accepted (values printed with 7 digits by other tools).
  EXPECT_NO_THROW(camera_from_yaml(
      with("world_R_camera", matrix(3, 3, "1, 0, 0, 0, -0.9999996, 0, 0, 0, -1"))));
  // Both forms at once is ambiguous.
  expect_error(with("world_r_camera", "[ 3.14159, 0, 0 ]"),
               "world_R_camera: given together with world_r_camera");
}

TEST(CalibrationIoErrors, UnreadableOrNotYaml) {
  const fs::path dir = papertrack::testing::scratch_dir("unreadable");
  for (const fs::path& path : {dir / "absent.yaml", dir}) {
    try {
      read_camera_file(path);
      ADD_FAILURE() << "read " << path;
    } catch (const CalibrationError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string() + ": cannot read"), std::string::npos)
          << e.what();
    }
  }
  expect_error("", "file is empty");
  expect_error("  \n\n", "file is empty");
  expect_error("{\"camera_id\": \"cam0\"}", "not a YAML file");
  expect_error("<?xml version=\"1.0\"?>\n<opencv_storage/>\n", "not a YAML file");
  expect_error("camera_id: [ cam0\nimage_width: 1280\n", "not valid YAML");
  expect_error("%YAML:1.0\n---\n- 1\n- 2\n", "not a YAML map");
  expect_error(std::string("\x7f"
                           "ELF\x01\x02\x03\x00\xff",
                           9),
               "");
}

// Text that OpenCV 4.6's YAML parser loops on forever, or throws std::length_error for (found by
// fuzz_camera_yaml; tests/fuzz/corpus/camera_yaml/regression-*): one CalibrationError, at once.
TEST(CalibrationIoErrors, TextThatBrokeOpenCvsParser) {
  expect_error("---%:0\n-\n-", "");
  expect_error("%YAML:1.0\n---%:0\n-\n-", "");
  expect_error(
      "%YAML:1.0\n---\ncamera_id: cam1\nworld_R_camera: !!opencv-matrix\n   rows: 3\n   : 3\n"
      "   cols: 1\n",
      "");
}

TEST(CalibrationIoErrors, WritingNeedsAValidIdAndAWritablePath) {
  const PinholeCamera spaced("left camera", sample_camera().intrinsics(),
                             sample_camera().world_T_camera());
  EXPECT_THROW(camera_to_yaml(spaced), CalibrationError);
  const fs::path dir = papertrack::testing::scratch_dir("unwritable");
  EXPECT_THROW(write_camera_file(dir / "no" / "such" / "folder.yaml", sample_camera()),
               CalibrationError);
}

}  // namespace
}  // namespace papertrack::geometry
