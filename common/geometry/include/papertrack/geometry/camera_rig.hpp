#pragma once
// A camera rig: the calibrated cameras that watch one table, and the table's frame.
//
// On disk a rig is a folder: one camera file per camera (calibration_io.hpp; every *.yaml or *.yml
// file except rig.yaml / rig.yml), plus an optional rig.yaml (or rig.yml) that describes the world
// frame and the workspace rectangle:
//
//   %YAML:1.0
//   ---
//   world_frame: "table plane z = 0, z up, metres"
//   workspace_x_m: [ -0.5, 0.5 ]     # optional, [min, max]
//   workspace_y_m: [ -0.35, 0.35 ]   # optional, [min, max]; both or neither

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "papertrack/geometry/calibration_io.hpp"
#include "papertrack/geometry/camera.hpp"

namespace papertrack::geometry {

inline constexpr std::string_view kDefaultWorldFrame = "table plane z = 0, z up, metres";
inline constexpr std::string_view kRigFileName = "rig.yaml";

/// The part of the table (plane z = 0) the rig is built to watch.
struct Workspace {
  double x_min_m = 0.0;
  double x_max_m = 0.0;
  double y_min_m = 0.0;
  double y_max_m = 0.0;

  double size_x_m() const { return x_max_m - x_min_m; }
  double size_y_m() const { return y_max_m - y_min_m; }
  bool contains(double x_m, double y_m) const {
    return x_m >= x_min_m && x_m <= x_max_m && y_m >= y_min_m && y_m <= y_max_m;
  }
};

/// Cameras in id order (natural order: "cam2" before "cam10"), with the world they share.
class CameraRig {
 public:
  /// Throws CalibrationError if there are no cameras, two share an id, or the workspace is
  /// empty or not finite.
  explicit CameraRig(std::vector<PinholeCamera> cameras,
                     std::optional<Workspace> workspace = std::nullopt,
                     std::string world_frame = std::string(kDefaultWorldFrame));

  const std::vector<PinholeCamera>& cameras() const { return cameras_; }
  std::size_t size() const { return cameras_.size(); }
  const PinholeCamera& operator[](std::size_t i) const { return cameras_[i]; }
  /// The camera with this id, or nullptr.
  const PinholeCamera* find(std::string_view id) const;

  const std::optional<Workspace>& workspace() const { return workspace_; }
  /// Free text: what the world frame is.
  const std::string& world_frame() const { return world_frame_; }

 private:
  std::vector<PinholeCamera> cameras_;
  std::optional<Workspace> workspace_;
  std::string world_frame_;
};

/// Loads every camera file of `folder` and its rig.yaml (or rig.yml) if present. Throws
/// CalibrationError naming the file on a missing or empty folder, a bad file, or two files with the
/// same camera id.
CameraRig load_rig(const std::filesystem::path& folder);

/// Writes <camera id>.yaml for every camera and rig.yaml into `folder` (created if needed).
/// Throws CalibrationError if the folder already holds camera files of other cameras (they would
/// join the rig on the next load) or a file cannot be written.
void save_rig(const CameraRig& rig, const std::filesystem::path& folder,
              RotationFormat rotation_format = RotationFormat::kMatrix);

}  // namespace papertrack::geometry
