#pragma once
// Ground truth of one world state for a set of cameras: where every marker centre, marker corner
// and dot of the layout is in the world, where each camera images it (with lens distortion), and
// whether that camera can see it (docs/sim.md, "Ground truth").
//
// A paper point carries the same dot on both faces (markers.md), so a camera sees a point on
// whichever face points at it; visibility is about the image, the line of sight and the angle:
//   behind      the point is not in front of the camera (no pixel);
//   outside     it does not land in the image (PinholeCamera::sees is false);
//   grazing     the line of sight meets the surface more than max_view_angle from its normal;
//   hand        the segment camera -> point passes through a hand's capsule;
//   sheet       the segment crosses the sheet itself farther than a few cells from the point.
// A point is visible when none of these hold. A marker is fully visible from a camera when its
// centre, its four corners and all its dots are visible on one and the same face. Fully visible
// is not yet readable: a marker seen edge-on or folded may have every point in view and still
// not be imaged well enough to read. A fully visible marker is **readable** when its narrowest
// imaged one-unit gap is at least min_readable_gap_px and its surface bends by at most
// max_readable_bend_rad (docs/sim.md, "Readable markers"); detection figures count those.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "papertrack/geometry/camera.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

enum class TruthPointKind : std::uint8_t { kCenter, kCorner, kDot };
std::string_view to_string(TruthPointKind kind);

/// One paper point of a marker, in the world.
struct TruthPoint {
  TruthPointKind kind = TruthPointKind::kCenter;
  int marker_id = 0;
  /// Dots: bar i and index j (markers.md). Corners: 0..3 = paper (x0, y0), (x1, y0), (x1, y1),
  /// (x0, y1) of the marker's rectangle A. Centres: 0.
  int bar = 0;
  int index = 0;
  markers::Point2 paper_mm;
  Eigen::Vector3d world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d front_normal = Eigen::Vector3d::UnitZ();
};

/// Why a camera does not see a point; bits, several may be set.
enum VisibilityFlag : std::uint8_t {
  kBehind = 1u << 0,
  kOutside = 1u << 1,
  kGrazing = 1u << 2,
  kHiddenByHand = 1u << 3,
  kHiddenBySheet = 1u << 4,
};

/// One point as one camera sees it.
struct PointView {
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Constant(-1.0);  // valid unless kBehind
  markers::Face face = markers::Face::kFront;  // the face on the camera's side of the sheet
  double view_angle_rad = 0.0;  // between the line of sight and the surface normal; pi/2 grazing
  std::uint8_t flags = 0;       // VisibilityFlag bits
  bool visible() const { return flags == 0; }
};

/// One marker as one camera sees it.
struct MarkerView {
  int marker_id = 0;
  bool fully_visible = false;
  markers::Face face = markers::Face::kFront;  // at the marker centre
  int visible_points = 0;                      // of the marker's points
  /// Mean length of the imaged left and right edges of the marker's rectangle (0 when a corner is
  /// behind the camera): its height in the image.
  double height_px = 0.0;
  /// The narrowest image of a one-unit-wide strip of the marker along either of its axes (the
  /// gaps between bars and between dots), over the marker's points, pixels; 0 when a point is
  /// behind the camera.
  double min_gap_px = 0.0;
  /// Largest angle between the surface normal at the marker's centre and at any of its points.
  double bend_rad = 0.0;
  /// Fully visible, min_gap_px >= min_readable_gap_px and bend_rad <= max_readable_bend_rad.
  bool readable = false;
};

struct CameraTruth {
  std::string camera_id;
  std::vector<PointView> points;    // FrameTruth::points order
  std::vector<MarkerView> markers;  // FrameTruth::markers order
};

/// Where a marker's points are in FrameTruth::points: the centre, four corners, then its dots in
/// layout order, contiguously from `first_point`.
struct MarkerTruth {
  int marker_id = 0;
  std::size_t first_point = 0;
  std::size_t point_count = 0;
};

struct FrameTruth {
  double time_s = 0.0;
  std::vector<TruthPoint> points;
  std::vector<MarkerTruth> markers;  // layout order
  std::vector<CameraTruth> cameras;  // camera order
};

struct GroundTruthOptions {
  /// Beyond this angle between line of sight and normal a point counts as grazing.
  double max_view_angle_rad = 1.3089969389957472;  // 75 degrees
  /// Sheet hits within this many cell diagonals (paper distance) of the point are the point's own
  /// surface, not an occluder.
  double self_exclusion_cells = 1.5;
  /// A one-unit gap narrower than this in the image is closed by the optics (blur ~0.6 px) and
  /// the pixel grid: 2 px is the sampling limit of a bright-dark-bright pattern.
  double min_readable_gap_px = 2.0;
  /// A marker whose surface turns more than this within it is no longer one plane to look at.
  double max_readable_bend_rad = 0.5235987755982988;  // 30 degrees
};

/// The marker points of a layout, placed on the sheet (no cameras).
FrameTruth place_truth_points(const WorldState& state, const markers::SheetLayout& layout);

/// The ground truth of a world state for these cameras. Throws std::invalid_argument if the
/// sheet mesh is malformed or its paper size differs from the layout's by more than 0.01 mm.
FrameTruth compute_ground_truth(const WorldState& state, const markers::SheetLayout& layout,
                                const std::vector<geometry::PinholeCamera>& cameras,
                                const GroundTruthOptions& options = {});

/// The markers no camera sees fully.
std::vector<int> markers_unseen(const FrameTruth& truth);

// ---- gt.json (docs/sim.md) --------------------------------------------------------------------

/// One frame of a ground-truth file: the world state and its truth.
struct TruthFrame {
  WorldState state;
  FrameTruth truth;
};

/// What a ground-truth file says about where it comes from.
struct GroundTruthHeader {
  std::string scenario;
  std::uint32_t seed = 0;
  std::string rig;     // the rig folder, relative to the file
  std::string layout;  // the layout.json, relative to the file
  double paper_width_mm = 210.0;
  double paper_height_mm = 297.0;
};

/// One frame as a JSON object (docs/sim.md, "gt.json").
std::string frame_to_json(const TruthFrame& frame);
/// A whole gt.json: {"format":"papertrack-gt/1", header fields, "frames":[...]}.
std::string ground_truth_to_json(const GroundTruthHeader& header,
                                 const std::vector<TruthFrame>& frames);

struct GroundTruthFile {
  GroundTruthHeader header;
  std::vector<TruthFrame> frames;
};
/// Reads what ground_truth_to_json writes; throws std::runtime_error with a reason (bad JSON, a
/// wrong format tag, a missing or mistyped field, inconsistent counts).
GroundTruthFile ground_truth_from_json(std::string_view text);

}  // namespace papertrack::sim
