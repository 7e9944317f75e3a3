#pragma once
// One camera's calibration file: OpenCV FileStorage YAML, with the keys OpenCV's own calibration
// writes plus the camera's name, frame rate and pose in the world (docs/rig.md):
//
//   %YAML:1.0
//   ---
//   camera_id: cam0                      # required; [A-Za-z0-9_.-]+ (a rig saves it as cam0.yaml)
//   image_width: 1280                    # required, integer > 0
//   image_height: 960                    # required, integer > 0
//   camera_matrix: !!opencv-matrix       # required, 3x3 [fx s cx; 0 fy cy; 0 0 1]
//   distortion_coefficients: !!opencv-matrix  # required, 1xN or Nx1, N in {4, 5, 8, 12, 14}:
//                                        # k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4 [tx ty]]]]; only the
//                                        # first five may be non-zero (rational, thin-prism and
//                                        # tilt terms are not modelled)
//   frame_rate_hz: 15.                   # optional, > 0
//   world_R_camera: !!opencv-matrix      # required: either this 3x3 rotation ...
//   world_r_camera: !!opencv-matrix      # ... or this 3x1 Rodrigues vector (not both)
//   world_t_camera_m: !!opencv-matrix    # required, 3x1, metres
//
// world_T_camera = [world_R_camera | world_t_camera_m] maps camera coordinates (OpenCV: x right,
// y down, z forward) to world coordinates (table plane z = 0, z up). Vectors may also be given
// as plain YAML sequences ([a, b, c]). Doubles are written with 17 significant digits, so a file
// reads back exactly.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "papertrack/geometry/camera.hpp"

namespace papertrack::geometry {

/// A calibration that cannot be read, parsed or trusted. The message names the file (or source)
/// and the field: "<source>: <field>: <problem>".
class CalibrationError : public std::runtime_error {
 public:
  /// The message with control characters from the input escaped (text::one_line): one line.
  explicit CalibrationError(const std::string& what);
};

/// How a pose's rotation is written.
enum class RotationFormat {
  kMatrix,     // world_R_camera, 3x3
  kRodrigues,  // world_r_camera, 3x1 axis * angle
};

/// Reads one camera file. Throws CalibrationError on an unreadable or non-YAML file, a missing
/// field, a wrong shape or type, NaN or infinity, fx or fy <= 0, an image size <= 0, a
/// principal point outside [-w/2, 3w/2] x [-h/2, 3h/2], a rotation that is not one
/// (max |R^T R - I| > 1e-6 or det R < 0), or an invalid camera id.
PinholeCamera read_camera_file(const std::filesystem::path& path);

/// Parses the text of a camera file; `source` names it in error messages.
PinholeCamera camera_from_yaml(std::string_view text, std::string_view source = "<yaml>");

/// The text of a camera file for `camera`.
std::string camera_to_yaml(const PinholeCamera& camera,
                           RotationFormat rotation_format = RotationFormat::kMatrix);

/// Writes `camera` to `path` (creating nothing but the file). Throws CalibrationError if the
/// file cannot be written or the camera's id is not a valid file stem.
void write_camera_file(const std::filesystem::path& path, const PinholeCamera& camera,
                       RotationFormat rotation_format = RotationFormat::kMatrix);

/// True when `id` is a usable camera id (and file stem): non-empty, [A-Za-z0-9_.-], not starting
/// with '.'.
bool is_valid_camera_id(std::string_view id);

}  // namespace papertrack::geometry
