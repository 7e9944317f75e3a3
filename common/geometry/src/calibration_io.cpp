#include "papertrack/geometry/calibration_io.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>

#include "papertrack/text/one_line.hpp"
#include "yaml_storage.hpp"

namespace papertrack::geometry {

CalibrationError::CalibrationError(const std::string& what)
    : std::runtime_error(text::one_line(what)) {}

namespace {

constexpr double kRotationTolerance = 1e-6;

std::string format_double(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

// Reads fields of one parsed file and turns every problem into "<source>: <field>: <problem>".
class FieldReader {
 public:
  FieldReader(YAML::Node root, std::string source)
      : root_(std::move(root)), source_(std::move(source)) {}

  [[noreturn]] void fail(std::string_view field, const std::string& problem) const {
    throw CalibrationError(source_ + ": " + std::string(field) + ": " + problem);
  }

  bool present(const char* field) const { return internal::field_of(root_, field).has_value(); }

  YAML::Node node(const char* field) const {
    std::optional<YAML::Node> n = internal::field_of(root_, field);
    if (!n) fail(field, "missing");
    return *n;
  }

  int integer(const char* field) const {
    const std::optional<long long> v = internal::integer_of(node(field));
    if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max())
      fail(field, "expected an integer");
    return static_cast<int>(*v);
  }

  double real(const char* field) const {
    const std::optional<double> v = internal::number_of(node(field));
    if (!v) fail(field, "expected a number");
    if (!std::isfinite(*v)) fail(field, "is " + format_double(*v) + ", expected a finite number");
    return *v;
  }

  std::string string(const char* field) const {
    const YAML::Node n = node(field);
    if (!n.IsScalar()) fail(field, "expected a string");
    return n.Scalar();
  }

  // An opencv-matrix (a map of rows, cols, dt and data, row by row), or a plain sequence of
  // numbers (read as a column). All elements finite.
  Eigen::MatrixXd matrix(const char* field) const {
    const YAML::Node n = node(field);
    Eigen::MatrixXd out;
    auto numbers = [&](const YAML::Node& seq, Eigen::Index rows, Eigen::Index cols,
                       const char* problem) {
      out.resize(rows, cols);
      Eigen::Index i = 0;
      for (const YAML::Node& e : seq) {
        const std::optional<double> v = internal::number_of(e);
        if (!v) fail(field, problem);
        out(i / cols, i % cols) = *v;
        ++i;
      }
    };
    if (n.IsSequence()) {
      numbers(n, static_cast<Eigen::Index>(n.size()), 1, "expected a sequence of numbers");
    } else if (n.IsMap()) {
      // No camera file matrix is larger: a corrupt size is an error, not a huge allocation.
      constexpr long long kMaxSide = 64;
      const auto rows = internal::integer_of(n["rows"]), cols = internal::integer_of(n["cols"]);
      if (!rows || !cols || *rows < 1 || *cols < 1 || *rows > kMaxSide || *cols > kMaxSide)
        fail(field, "malformed opencv-matrix (rows and cols must be integers in 1.." +
                        std::to_string(kMaxSide) + ")");
      constexpr const char* kBadData =
          "malformed opencv-matrix (data must hold rows x cols numbers)";
      const YAML::Node data = internal::field_of(n, "data").value_or(YAML::Node());
      if (!data.IsSequence() || data.size() != static_cast<std::size_t>(*rows * *cols))
        fail(field, kBadData);
      numbers(data, *rows, *cols, kBadData);
    } else {
      fail(field, "expected an opencv-matrix or a sequence of numbers");
    }
    for (Eigen::Index r = 0; r < out.rows(); ++r) {
      for (Eigen::Index c = 0; c < out.cols(); ++c) {
        if (!std::isfinite(out(r, c))) {
          fail(field, "element (" + std::to_string(r) + "," + std::to_string(c) + ") is " +
                          format_double(out(r, c)) + ", expected a finite number");
        }
      }
    }
    return out;
  }

  Eigen::Matrix3d matrix3x3(const char* field) const {
    const Eigen::MatrixXd m = matrix(field);
    if (m.rows() != 3 || m.cols() != 3) fail(field, "expected 3x3, got " + shape(m));
    return m;
  }

  // A 1xN or Nx1 matrix or a sequence, as a vector.
  Eigen::VectorXd vector(const char* field) const {
    const Eigen::MatrixXd m = matrix(field);
    if (m.rows() != 1 && m.cols() != 1)
      fail(field, "expected a 1xN or Nx1 vector, got " + shape(m));
    return m.reshaped();
  }

  Eigen::Vector3d vector3(const char* field) const {
    const Eigen::VectorXd v = vector(field);
    if (v.size() != 3) fail(field, "expected 3 elements, got " + std::to_string(v.size()));
    return v;
  }

  static std::string shape(const Eigen::MatrixXd& m) {
    return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
  }

 private:
  YAML::Node root_;
  std::string source_;
};

cv::Mat to_mat(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c)
      out.at<double>(r, c) = m(r, c);
  }
  return out;
}

}  // namespace

bool is_valid_camera_id(std::string_view id) {
  if (id.empty() || id.front() == '.') return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

namespace {

PinholeCamera read_camera_fields(const FieldReader& in, const std::string& source) {
  const std::string id = in.string("camera_id");
  if (!is_valid_camera_id(id)) {
    in.fail("camera_id", "'" + id + "' is not a valid id (letters, digits, '_', '-', '.')");
  }

  CameraIntrinsics k;
  k.width_px = in.integer("image_width");
  if (k.width_px <= 0) in.fail("image_width", "must be > 0, got " + std::to_string(k.width_px));
  k.height_px = in.integer("image_height");
  if (k.height_px <= 0) in.fail("image_height", "must be > 0, got " + std::to_string(k.height_px));

  const Eigen::Matrix3d km = in.matrix3x3("camera_matrix");
  if (km(1, 0) != 0 || km(2, 0) != 0 || km(2, 1) != 0 || km(2, 2) != 1) {
    in.fail("camera_matrix", "expected the form [fx s cx; 0 fy cy; 0 0 1]");
  }
  k.fx = km(0, 0);
  k.fy = km(1, 1);
  k.skew = km(0, 1);
  k.cx = km(0, 2);
  k.cy = km(1, 2);
  if (!(k.fx > 0)) in.fail("camera_matrix", "fx must be > 0, got " + format_double(k.fx));
  if (!(k.fy > 0)) in.fail("camera_matrix", "fy must be > 0, got " + format_double(k.fy));
  if (k.cx < -0.5 * k.width_px || k.cx > 1.5 * k.width_px || k.cy < -0.5 * k.height_px ||
      k.cy > 1.5 * k.height_px) {
    in.fail("camera_matrix", "principal point (" + format_double(k.cx) + ", " +
                                 format_double(k.cy) + ") is far outside the " +
                                 std::to_string(k.width_px) + "x" + std::to_string(k.height_px) +
                                 " image");
  }

  const Eigen::VectorXd d = in.vector("distortion_coefficients");
  const auto n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    in.fail("distortion_coefficients",
            "expected 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(n));
  }
  for (Eigen::Index i = 5; i < n; ++i) {
    if (d(i) != 0) {
      in.fail("distortion_coefficients",
              "coefficient " + std::to_string(i) + " is " + format_double(d(i)) +
                  "; only k1 k2 p1 p2 k3 are modelled, the rest must be 0");
    }
  }
  k.distortion = {d(0), d(1), d(2), d(3), n > 4 ? d(4) : 0.0};

  double frame_rate_hz = 0.0;
  if (in.present("frame_rate_hz")) {
    frame_rate_hz = in.real("frame_rate_hz");
    if (!(frame_rate_hz > 0)) {
      in.fail("frame_rate_hz", "must be > 0, got " + format_double(frame_rate_hz));
    }
  }

  const bool has_matrix = in.present("world_R_camera");
  const bool has_rodrigues = in.present("world_r_camera");
  if (has_matrix && has_rodrigues) {
    in.fail("world_R_camera", "given together with world_r_camera; give one rotation");
  }
  if (!has_matrix && !has_rodrigues) in.fail("world_R_camera", "missing (or world_r_camera)");
  Eigen::Matrix3d rotation;
  if (has_matrix) {
    rotation = in.matrix3x3("world_R_camera");
    const double error = orthonormality_error(rotation);
    if (error > kRotationTolerance) {
      in.fail("world_R_camera", "not a rotation: max |R^T R - I| = " + format_double(error));
    }
    if (!(rotation.determinant() > 0)) {
      in.fail("world_R_camera",
              "not a rotation: det = " + format_double(rotation.determinant()) + " (a reflection)");
    }
  } else {
    rotation = rotation_from_rodrigues(in.vector3("world_r_camera"));
  }

  Pose3 world_T_camera = Pose3::Identity();
  world_T_camera.linear() = rotation;
  world_T_camera.translation() = in.vector3("world_t_camera_m");

  // Exposure and lens (optional, docs/rig.md): a file without them gets CameraOptics' defaults.
  CameraOptics optics;
  bool optics_stated = false;
  for (const auto& [field, value, positive] :
       {std::tuple{"exposure_s", &optics.exposure_s, false},
        std::tuple{"f_number", &optics.f_number, true},
        std::tuple{"pixel_pitch_um", &optics.pixel_pitch_um, true},
        std::tuple{"focus_distance_m", &optics.focus_distance_m, false}}) {
    if (!in.present(field)) continue;
    optics_stated = true;
    *value = in.real(field);
    if (positive ? !(*value > 0) : !(*value >= 0))
      in.fail(field, std::string("must be ") + (positive ? "> 0" : ">= 0") + ", got " +
                         format_double(*value));
  }

  try {
    PinholeCamera camera(id, k, world_T_camera, frame_rate_hz);
    if (optics_stated) camera.set_optics(optics);
    return camera;
  } catch (const std::invalid_argument& e) {
    throw CalibrationError(source + ": " + e.what());
  }
}

}  // namespace

PinholeCamera camera_from_yaml(std::string_view text, std::string_view source_view) {
  const std::string source(source_view);
  return internal::read_yaml_map(text, source, "calibration fields", [&](const YAML::Node& root) {
    return read_camera_fields(FieldReader(root, source), source);
  });
}

PinholeCamera read_camera_file(const std::filesystem::path& path) {
  const std::string source = path.string();
  return camera_from_yaml(internal::read_file_text(source), source);
}

std::string camera_to_yaml(const PinholeCamera& camera, RotationFormat rotation_format) {
  if (!is_valid_camera_id(camera.id())) {
    throw CalibrationError("camera '" + camera.id() + "': camera_id: not a valid id");
  }
  const CameraIntrinsics& k = camera.intrinsics();
  cv::FileStorage out(
      ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  out.writeComment(
      "papertrack camera calibration (docs/rig.md). Camera frame: x right, y down, z forward.\n"
      "world_T_camera = [world_R_camera | world_t_camera_m] maps camera to world coordinates;\n"
      "world: table plane z = 0, z up, metres.");
  out << "camera_id" << camera.id();
  out << "image_width" << k.width_px;
  out << "image_height" << k.height_px;
  out << "camera_matrix" << to_mat(k.camera_matrix());
  const Distortion& d = k.distortion;
  Eigen::MatrixXd coefficients(5, 1);
  coefficients << d.k1, d.k2, d.p1, d.p2, d.k3;
  out << "distortion_coefficients" << to_mat(coefficients);
  if (camera.frame_rate_hz() > 0) out << "frame_rate_hz" << camera.frame_rate_hz();
  if (camera.optics_stated()) {
    const CameraOptics& o = camera.optics();
    out << "exposure_s" << o.exposure_s << "f_number" << o.f_number << "pixel_pitch_um"
        << o.pixel_pitch_um << "focus_distance_m" << o.focus_distance_m;
  }
  const Eigen::Matrix3d rotation = camera.world_T_camera().linear();
  if (rotation_format == RotationFormat::kMatrix) {
    out << "world_R_camera" << to_mat(rotation);
  } else {
    out << "world_r_camera" << to_mat(rodrigues_from_rotation(rotation));
  }
  out << "world_t_camera_m" << to_mat(camera.world_T_camera().translation());
  return out.releaseAndGetString();
}

void write_camera_file(const std::filesystem::path& path, const PinholeCamera& camera,
                       RotationFormat rotation_format) {
  const std::string text = camera_to_yaml(camera, rotation_format);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw CalibrationError(path.string() + ": cannot write");
}

}  // namespace papertrack::geometry
