// Where the simulated robot's sheet starts (robot_sim/sheet_start.hpp), and that the existing
// synthetic cameras film the robot world: one frame of every default camera rendered from
// RobotWorld::world_state(), written to PNG and read back, and the markers detected on it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/robot_sim/sheet_start.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/detection_checks.hpp"
#include "support/scratch.hpp"

namespace papertrack::robot_sim {
namespace {

constexpr double kW = 210.0, kH = 297.0;

TEST(SheetStart, GivenPoseIsWhereTheSheetLies) {
  const SheetStart s = sheet_start(kW, kH, 0.12, -0.07, 0.4);
  const StartPose p = start_pose(s, kW, kH);
  EXPECT_NEAR(p.x_m, 0.12, 1e-12);
  EXPECT_NEAR(p.y_m, -0.07, 1e-12);
  EXPECT_NEAR(p.yaw_rad, 0.4, 1e-12);
  EXPECT_FALSE(s.bend.has_value());
  EXPECT_TRUE(sheet_start(kW, kH, 0, 0, 0, 50.0).bend.has_value());
  EXPECT_THROW(curl_bend(kH, 0.0), std::invalid_argument);
  EXPECT_THROW(curl_bend(kH, 400.0), std::invalid_argument);
}

TEST(SheetStart, RandomStartsLieInTheAreaAndRepeatPerSeed) {
  const StartArea area;
  int curled = 0;
  double min_x = 1, max_x = -1;
  std::set<long> yaws_deg;
  for (std::uint32_t seed = 0; seed < 200; ++seed) {
    const SheetStart s = random_sheet_start(seed, kW, kH, area);
    for (double x : {0.0, kW})
      for (double y : {0.0, kH}) {
        const Eigen::Vector3d c = s.placement.point_m(x, y);
        EXPECT_GE(c.x(), area.x_min_m + area.margin_m - 1e-12) << seed;
        EXPECT_LE(c.x(), area.x_max_m - area.margin_m + 1e-12) << seed;
        EXPECT_GE(c.y(), area.y_min_m + area.margin_m - 1e-12) << seed;
        EXPECT_LE(c.y(), area.y_max_m - area.margin_m + 1e-12) << seed;
      }
    curled += s.bend.has_value();
    const StartPose p = start_pose(s, kW, kH);
    min_x = std::min(min_x, p.x_m);
    max_x = std::max(max_x, p.x_m);
    yaws_deg.insert(std::lround(p.yaw_rad * 180 / std::numbers::pi / 30));
    const SheetStart again = random_sheet_start(seed, kW, kH, area);
    EXPECT_EQ(again.placement.origin_m, s.placement.origin_m);
    EXPECT_EQ(again.bend.has_value(), s.bend.has_value());
  }
  // Spread over the area and every yaw; about 30 % curled.
  EXPECT_LT(min_x, -0.2);
  EXPECT_GT(max_x, 0.2);
  EXPECT_GE(yaws_deg.size(), 12u);
  EXPECT_GT(curled, 35);
  EXPECT_LT(curled, 85);
  EXPECT_THROW(random_sheet_start(1, kW, kH, StartArea{-0.1, 0.1, -0.1, 0.1, 0.0, 0.0}),
               std::invalid_argument);
}

TEST(SheetStart, TheCamerasFilmTheRobotWorld) {
  RobotWorld world({}, sheet_start(kW, kH, 0.05, -0.03, 0.3));
  world.step(0.3);  // settled on the table
  const sim::WorldState state = world.world_state();
  ASSERT_EQ(state.hands.size(), 2u);
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  const geometry::CameraRig rig = geometry::make_default_rig();
  sim::MeshRenderer renderer(layout);
  vision::MarkerDetector detector;
  const auto dir = testing::scratch_dir("robot_world_render");
  std::set<int> found;
  for (std::size_t c = 0; c < rig.cameras().size(); ++c) {
    const cv::Mat frame =
        renderer.render(state, rig.cameras()[c], sim::typical_camera_effects(), std::uint32_t(c));
    const auto file = dir / ("cam" + std::to_string(c) + ".png");
    ASSERT_TRUE(cv::imwrite(file.string(), frame));
    const cv::Mat back = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(back.size(), frame.size());
    const auto markers = detector.detect(vision::view_of(back));
    std::printf("robot world, camera %zu: %zu markers\n", c, markers.size());
    for (const auto& m : markers)
      found.insert(m.id);
  }
  EXPECT_GE(found.size(), 28u) << "of the sheet's 30 markers, over the five cameras";
  // The hands are drawn too: without them some camera's frame changes.
  sim::WorldState bare = state;
  bare.hands.clear();
  double changed_px = 0;
  for (std::size_t c = 0; c < rig.cameras().size(); ++c) {
    const sim::FrameEffects none{};
    cv::Mat diff;
    cv::absdiff(renderer.render(state, rig.cameras()[c], none, 0),
                renderer.render(bare, rig.cameras()[c], none, 0), diff);
    changed_px += cv::countNonZero(diff > 20);
  }
  EXPECT_GT(changed_px, 100) << "the hands' capsules are not in any frame";
}

}  // namespace
}  // namespace papertrack::robot_sim
