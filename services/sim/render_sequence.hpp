#pragma once
// papertrack-sim render: a scenario filmed by every camera of a rig, written as PNG frames, the
// rig, the layout and gt.json (docs/services/sim.md).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::sim_tool {

struct RenderJob {
  std::string scenario;
  int frames = 1;
  std::uint32_t seed = 1;
  std::filesystem::path out;
  /// The rig folder; none: deploy/rig/default if it exists here, else the built-in default rig.
  std::optional<std::filesystem::path> rig;
  /// A layout.json (papertrack-sheet); none: the standard A4 5 x 6 sheet.
  std::optional<std::filesystem::path> layout;
  bool hands = false;                   // the scenario's own hands
  std::optional<double> hide_fraction;  // extra hands hiding this share of the seen markers
  std::optional<double> fps;            // none: the rig's cameras' rate
};

struct RenderSummary {
  int frames = 0;
  int cameras = 0;
  double rate_hz = 0.0;
  std::string rig_source;                 // where the rig came from
  std::optional<double> hidden_fraction;  // achieved, with hide_fraction
  int extra_hands = 0;
  std::uintmax_t gt_bytes = 0;
  double seconds = 0.0;
};

/// The layout file, or the standard A4 5 x 6 sheet when none is given. Throws std::runtime_error
/// naming the file.
markers::SheetLayout load_layout(const std::optional<std::filesystem::path>& layout);
/// The rig folder; none: deploy/rig/default if it exists here, else the built-in default rig.
/// `source` receives where it came from.
geometry::CameraRig load_rig(const std::optional<std::filesystem::path>& rig, std::string& source);

/// Renders the job. Throws std::runtime_error (or a subclass: geometry::CalibrationError,
/// camera::FrameSourceError, std::filesystem::filesystem_error) on a bad rig or layout file, a
/// rig without one frame rate and no fps, or when a file cannot be written.
RenderSummary render_sequence(const RenderJob& job);

}  // namespace papertrack::sim_tool
