#pragma once
// Where the simulated robot's sheet starts (robot_world.hpp's SheetStart): a pose given by its
// numbers, or one drawn from a seed in the reachable workspace, as the pick-up's seeded trials
// and `papertrack-sim run --robot --seed S` use. Pure arithmetic, no physics.

#include <cstdint>
#include <optional>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/robot_sim/robot_world.hpp"

namespace papertrack::robot_sim {

/// A slight curl: the last `rolled_mm` of the sheet's long axis (paper y) rolled up, front face
/// inside, at `radius_mm`. Throws std::invalid_argument unless 0 < rolled_mm < height_mm and
/// radius_mm > 0.
sim::GeneratorBend curl_bend(double height_mm, double rolled_mm, double radius_mm = 40.0);

/// Front up, flat (or curled by `curl_mm` of the long axis at 40 mm radius when > 0), centre at
/// (x_m, y_m), turned by yaw_rad about +z (sim::table_placement).
SheetStart sheet_start(double width_mm, double height_mm, double x_m, double y_m, double yaw_rad,
                       double curl_mm = 0.0);

/// The rectangle of the table the sheet must lie in (all four corners, with margin_m to spare),
/// and how often a drawn start is curled.
struct StartArea {
  double x_min_m = -0.5;
  double x_max_m = 0.5;
  double y_min_m = -0.35;
  double y_max_m = 0.35;
  double margin_m = 0.02;
  double curl_probability = 0.3;
};

/// Where a drawn start may lie: the cameras' workspace (where the tracker sees the sheet; the
/// default area without one) within the hands' reach (the world's wrist workspace).
StartArea reachable_start_area(const RobotWorldOptions& world,
                               const std::optional<geometry::Workspace>& cameras_workspace);

/// A start drawn from `seed` (the same seed gives the same start): front up, yaw uniform in
/// [-pi, pi), the centre uniform in the area, redrawn until the four corners lie inside it (less
/// the margin); with probability curl_probability curled by 30..60 mm at 40 mm radius. Throws
/// std::invalid_argument when the sheet cannot fit in the area at all.
SheetStart random_sheet_start(std::uint32_t seed, double width_mm, double height_mm,
                              const StartArea& area = {});

/// The centre (x, y) and yaw of a start's placement, for messages and tests.
struct StartPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};
StartPose start_pose(const SheetStart& start, double width_mm, double height_mm);

}  // namespace papertrack::robot_sim
