#pragma once
// papertrack-sim mosaic: one moment of a scenario as every camera of a rig sees it, side by side
// in one picture (docs/sim.md, "Pictures"), optionally with the detector's findings drawn.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace papertrack::sim_tool {

struct MosaicJob {
  std::string scenario;
  std::uint32_t seed = 1;
  std::optional<double> time_s;  // none: the middle of a timed scenario, 0 for a static one
  std::filesystem::path out;     // a .png file
  std::optional<std::filesystem::path> rig;
  std::optional<std::filesystem::path> layout;
  std::optional<std::string> camera;  // one camera's view only
  bool hands = false;
  bool detections = false;  // draw the detector's findings (a colour picture)
  bool noise = false;       // sensor noise as the cameras have it (larger files)
  double scale = 0.25;
  int columns = 3;
};

struct MosaicSummary {
  int views = 0;
  int markers_found = 0;  // over all views, when detections are drawn
  double time_s = 0;
  int width_px = 0, height_px = 0;
  std::uintmax_t bytes = 0;
};

/// Renders and writes the mosaic. Throws std::runtime_error on a bad rig or layout file, an
/// unknown camera id, or when the file cannot be written.
MosaicSummary render_mosaic(const MosaicJob& job);

}  // namespace papertrack::sim_tool
