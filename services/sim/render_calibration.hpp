#pragma once
// papertrack-sim calibration: the sheet on a flat board in random poses in front of a rig, filmed
// by every camera with the synthetic cameras' blur and noise, for papertrack-calibrate
// (docs/calibration.md). Frame 000000 shows the sheet flat on the table (the table frame).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace papertrack::sim_tool {

struct CalibrationRenderJob {
  int poses = 25;  // board poses after the table frame
  std::uint32_t seed = 1;
  std::filesystem::path out;
  /// A rig folder, or "random:SEED" for sim::random_rig(SEED); none: as papertrack-sim render.
  std::optional<std::string> rig;
  std::optional<std::filesystem::path> layout;
};

struct CalibrationRenderSummary {
  int frames = 0;
  int cameras = 0;
  std::string rig_source;
  double seconds = 0.0;
};

/// Writes OUT/<camera>/<frame:06d>.png, OUT/rig/ (the true rig), OUT/layout.json and
/// OUT/poses.json ({"table_frame": "000000", "frames": [{"name", "world_T_sheet": 4x4
/// row-major}]}). Throws std::runtime_error (or a subclass) on a bad rig or layout, or when a file
/// cannot be written; cli::UsageError for a malformed "random:SEED".
CalibrationRenderSummary render_calibration(const CalibrationRenderJob& job);

}  // namespace papertrack::sim_tool
