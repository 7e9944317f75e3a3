// The rig calibration's solver on projected dots (no images): exact data, noise, outliers, each bad
// input, the world frame, and the rig files. The truth comes from the simulator's rigs and board
// poses (sim/calibration_sequence.hpp), never from the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <set>

#include "papertrack/calibration/rig_calibration.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/calibration_sequence.hpp"
#include "support/scratch.hpp"

namespace papertrack {
namespace {

using calibration::CalibrationFailure;
using calibration::CalibrationOptions;
using calibration::CalibrationProblem;
using calibration::SheetView;

constexpr double kPi = 3.14159265358979323846;

struct Scene {
  geometry::CameraRig rig;
  std::vector<sim::SheetPlacement> placements;
};

const markers::SheetLayout& layout() {
  static const markers::SheetLayout l = markers::SheetLayout::make({});
  return l;
}

Scene make_scene(geometry::CameraRig rig, int poses, std::uint32_t seed = 3) {
  sim::CalibrationPosesOptions options;
  options.poses = poses;
  auto placements = sim::calibration_placements(rig.cameras(), layout().spec().width_mm,
                                                layout().spec().height_mm, seed, options);
  return {std::move(rig), std::move(placements)};
}

// Every dot each camera sees, projected exactly (plus Gaussian noise of noise_px). The sheet of
// frame `bent_frame` sags by up to bend_m along its normal (a parabola along paper y).
CalibrationProblem project(const Scene& scene, double noise_px = 0.0, std::uint32_t seed = 7,
                           std::optional<std::size_t> bent_frame = std::nullopt,
                           double bend_m = 0.0) {
  std::mt19937 rng(seed);
  const auto gauss = [&] {  // Box-Muller: portable, unlike std::normal_distribution
    const double u1 = (static_cast<double>(rng()) + 1.0) / 4294967297.0;
    const double u2 = static_cast<double>(rng()) / 4294967296.0;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
  };
  CalibrationProblem problem;
  problem.sheet_width_mm = layout().spec().width_mm;
  problem.sheet_height_mm = layout().spec().height_mm;
  for (const auto& camera : scene.rig.cameras())
    problem.camera_ids.push_back(camera.id());
  for (std::size_t f = 0; f < scene.placements.size(); ++f) {
    problem.frame_names.push_back("frame" + std::to_string(f));
    for (std::size_t c = 0; c < scene.rig.size(); ++c) {
      const geometry::PinholeCamera& camera = scene.rig[c];
      SheetView view{c, f, camera.width_px(), camera.height_px(), {}};
      for (const markers::PlacedMarker& marker : layout().markers()) {
        estimation::MarkerObservation obs;
        obs.camera_index = c;
        obs.marker_id = marker.id;
        obs.center_paper_mm = {marker.center_mm.x, marker.center_mm.y};
        for (const markers::PlacedDot& dot : marker.dots) {
          Eigen::Vector3d p = scene.placements[f].point_m(dot.center_mm.x, dot.center_mm.y);
          if (bent_frame == f) {
            const double v = 2 * dot.center_mm.y / layout().spec().height_mm - 1;
            p += bend_m * (1 - v * v) * scene.placements[f].front_normal();
          }
          if (!camera.sees(p, 2.0)) continue;
          Eigen::Vector2d px = *camera.project(p);
          if (noise_px > 0) px += noise_px * Eigen::Vector2d(gauss(), gauss());
          obs.dots.push_back({dot.bar, dot.index, {dot.center_mm.x, dot.center_mm.y}, px});
        }
        if (obs.dots.size() >= 4) view.markers.push_back(std::move(obs));
      }
      if (!view.markers.empty()) problem.views.push_back(std::move(view));
    }
  }
  return problem;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / kPi;
}

struct Errors {
  double focal_rel = 0, principal_px = 0, position_m = 0, orientation_deg = 0, distortion = 0;
};

Errors compare(const geometry::CameraRig& truth, const geometry::CameraRig& got) {
  Errors e;
  for (std::size_t c = 0; c < truth.size(); ++c) {
    const auto& t = truth[c].intrinsics();
    const auto& g = got[c].intrinsics();
    e.focal_rel = std::max({e.focal_rel, std::abs(g.fx / t.fx - 1), std::abs(g.fy / t.fy - 1)});
    e.principal_px = std::max({e.principal_px, std::abs(g.cx - t.cx), std::abs(g.cy - t.cy)});
    const double d[5] = {g.distortion.k1 - t.distortion.k1, g.distortion.k2 - t.distortion.k2,
                         g.distortion.p1 - t.distortion.p1, g.distortion.p2 - t.distortion.p2,
                         g.distortion.k3 - t.distortion.k3};
    for (double x : d)
      e.distortion = std::max(e.distortion, std::abs(x));
    e.position_m =
        std::max(e.position_m, (got[c].position_world() - truth[c].position_world()).norm());
    e.orientation_deg = std::max(e.orientation_deg, angle_deg(got[c].world_T_camera().linear(),
                                                              truth[c].world_T_camera().linear()));
  }
  return e;
}

CalibrationOptions table_options() {
  CalibrationOptions options;
  options.table_frame = 0;
  return options;
}

TEST(CalibrationSolver, ExactDotsRecoverTheDefaultRigTo1e6) {
  const Scene scene = make_scene(geometry::make_default_rig(), 10);
  const auto result = calibration::calibrate_rig(project(scene), table_options());
  const Errors e = compare(scene.rig, result.rig);
  EXPECT_LT(e.focal_rel, 1e-6);
  EXPECT_LT(e.principal_px, 1e-6);
  EXPECT_LT(e.distortion, 1e-6);
  EXPECT_LT(e.position_m, 1e-6);
  EXPECT_LT(e.orientation_deg, 1e-6);
  EXPECT_LT(result.reprojection_rms_px, 1e-6);
  EXPECT_EQ(result.world_frame, "table (frame frame0)");
  for (std::size_t f = 0; f < scene.placements.size(); ++f) {
    ASSERT_TRUE(result.world_T_sheet[f].has_value());
    const geometry::Pose3 truth = sim::world_T_sheet(scene.placements[f]);
    EXPECT_LT((result.world_T_sheet[f]->translation() - truth.translation()).norm(), 1e-6);
  }
  for (const auto& camera : result.cameras) {
    EXPECT_GT(camera.views, 2) << camera.camera_id;
    EXPECT_EQ(camera.outlier_dots, 0) << camera.camera_id;
  }
}

TEST(CalibrationSolver, WithoutATableTheFirstCameraIsTheWorld) {
  const Scene scene = make_scene(geometry::make_default_rig(), 6);
  CalibrationOptions options;
  options.covariance = false;
  const auto result = calibration::calibrate_rig(project(scene), options);
  EXPECT_EQ(result.world_frame, "camera cam0");
  EXPECT_LT((result.rig[0].world_T_camera().matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  // Camera 2 relative to camera 0 as in the truth.
  const geometry::Pose3 truth = scene.rig[0].camera_T_world() * scene.rig[2].world_T_camera();
  EXPECT_LT((result.rig[2].world_T_camera().translation() - truth.translation()).norm(), 1e-6);
}

TEST(CalibrationSolver, NoisyDotsOfARandomRigStayWithinTheTargets) {
  const Scene scene = make_scene(sim::random_rig(11), 25);
  const auto result = calibration::calibrate_rig(project(scene, 0.1), table_options());
  const Errors e = compare(scene.rig, result.rig);
  EXPECT_LT(e.focal_rel, 0.002);
  EXPECT_LT(e.principal_px, 2.0);
  EXPECT_LT(e.position_m, 1e-3);
  EXPECT_LT(e.orientation_deg, 0.05);
  EXPECT_NEAR(result.reprojection_rms_px, 0.1 * std::sqrt(2.0), 0.02);
  for (const auto& camera : result.cameras) {
    // The covariance's sigmas are of the size of the errors they describe.
    EXPECT_GT(camera.deviations.fx_px, 0.0) << camera.camera_id;
    EXPECT_LT(camera.deviations.fx_px, 0.002 * result.rig[0].intrinsics().fx);
  }
  EXPECT_GT(result.cameras[1].deviations.position_mm.norm(), 0.0);
}

TEST(CalibrationSolver, AWrongDotAndAWrongMarkerIdAreLeftOut) {
  const Scene scene = make_scene(geometry::make_default_rig(), 8);
  CalibrationProblem problem = project(scene);
  // A dot 6 px off, and a marker reported under another marker's id (its dots at that marker's
  // paper positions).
  SheetView& view = *std::max_element(
      problem.views.begin(), problem.views.end(),
      [](const SheetView& a, const SheetView& b) { return a.markers.size() < b.markers.size(); });
  ASSERT_GE(view.markers.size(), 10u);
  ASSERT_GE(view.markers[2].dots.size(), 4u);
  view.markers[2].dots[1].pixel_px += Eigen::Vector2d(6.0, -4.0);
  estimation::MarkerObservation& wrong = view.markers[5];
  const auto& all = layout().markers();
  const markers::PlacedMarker* other =
      all.front().id == wrong.marker_id ? &all.back() : &all.front();
  wrong.marker_id = other->id;
  wrong.center_paper_mm = {other->center_mm.x, other->center_mm.y};
  for (auto& dot : wrong.dots)
    for (const auto& placed : other->dots)
      if (placed.bar == dot.bar && placed.index == dot.index)
        dot.paper_mm = {placed.center_mm.x, placed.center_mm.y};
  CalibrationOptions options = table_options();
  options.covariance = false;
  const auto result = calibration::calibrate_rig(problem, options);
  const Errors e = compare(scene.rig, result.rig);
  EXPECT_LT(e.focal_rel, 1e-6);
  EXPECT_LT(e.position_m, 1e-6);
  EXPECT_LT(result.reprojection_rms_px, 1e-6);
  EXPECT_GE(result.cameras[view.camera_index].outlier_dots, 1 + 4);
}

TEST(CalibrationSolver, KnownIntrinsicsSolveOnlyThePoses) {
  const Scene scene = make_scene(geometry::make_default_rig(), 6);
  CalibrationOptions options = table_options();
  std::vector<geometry::CameraIntrinsics> known;
  for (const auto& camera : scene.rig.cameras())
    known.push_back(camera.intrinsics());
  options.known_intrinsics = known;
  const auto result = calibration::calibrate_rig(project(scene, 0.1), options);
  for (std::size_t c = 0; c < scene.rig.size(); ++c) {
    EXPECT_EQ(result.rig[c].intrinsics().fx, known[c].fx);
    EXPECT_EQ(result.rig[c].intrinsics().distortion.k1, known[c].distortion.k1);
    EXPECT_EQ(result.cameras[c].deviations.fx_px, 0.0);
  }
  EXPECT_LT(compare(scene.rig, result.rig).position_m, 1e-3);
}

TEST(CalibrationSolver, FixedDistortionTermsStayZero) {
  const Scene scene = make_scene(geometry::make_default_rig(), 6);
  CalibrationOptions options = table_options();
  options.covariance = false;
  options.fixed_distortion.k3 = true;
  options.fixed_distortion.p1 = true;
  options.fixed_distortion.p2 = true;
  const auto result = calibration::calibrate_rig(project(scene), options);
  for (const auto& camera : result.rig.cameras()) {
    EXPECT_EQ(camera.intrinsics().distortion.k3, 0.0) << camera.id();
    EXPECT_EQ(camera.intrinsics().distortion.p1, 0.0) << camera.id();
    EXPECT_EQ(camera.intrinsics().distortion.p2, 0.0) << camera.id();
    EXPECT_NE(camera.intrinsics().distortion.k2, 0.0) << camera.id();
  }
  // The true lenses have tangential terms (and cam0 a k3): exact dots no longer fit exactly.
  EXPECT_GT(result.cameras[0].reprojection_rms_px, 1e-3);
}

TEST(CalibrationSolver, ASheetThatIsNotFlatIsReported) {
  const Scene scene = make_scene(geometry::make_default_rig(), 6);
  CalibrationOptions options = table_options();
  options.covariance = false;
  const auto flat = calibration::calibrate_rig(project(scene, 0.05), options);
  EXPECT_TRUE(flat.warnings.empty()) << flat.warnings.front();
  const auto bent = calibration::calibrate_rig(project(scene, 0.05, 7, 4, 0.004), options);
  ASSERT_EQ(bent.warnings.size(), 1u);
  EXPECT_NE(bent.warnings[0].find("not have been flat in 1 frame(s): frame4"), std::string::npos)
      << bent.warnings[0];
}

TEST(CalibrationSolver, PoorlyConstrainedCamerasAreWarnedAbout) {
  const Scene scene = make_scene(geometry::make_default_rig(), 3);  // 4 frames: < 5 views
  CalibrationOptions options = table_options();
  options.covariance = false;
  const auto result = calibration::calibrate_rig(project(scene, 0.05), options);
  bool few = false, corners = false;
  for (const auto& camera : result.cameras)
    for (const auto& w : camera.warnings) {
      few = few || w.find("few views") != std::string::npos;
      corners = corners || w.find("image corners never covered") != std::string::npos;
    }
  EXPECT_TRUE(few);
  EXPECT_TRUE(corners);
}

// Bad input: one line that says why.
void expect_failure(const CalibrationProblem& problem, const std::string& part,
                    const CalibrationOptions& options = {}) {
  try {
    calibration::calibrate_rig(problem, options);
    ADD_FAILURE() << "no failure, expected: " << part;
  } catch (const CalibrationFailure& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(part), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(CalibrationSolver, BadInputIsNamed) {
  const Scene scene = make_scene(geometry::make_default_rig(), 10);
  const CalibrationProblem good = project(scene);

  expect_failure({}, "no frames");

  CalibrationProblem blind = good;  // cam3 never sees the sheet
  std::erase_if(blind.views, [](const SheetView& v) { return v.camera_index == 3; });
  expect_failure(blind, "camera cam3 never sees the sheet");

  CalibrationProblem mixed = good;
  for (auto& v : mixed.views)
    if (v.camera_index == 1) {
      v.width_px = 640;
      break;
    }
  expect_failure(mixed, "camera cam1: images of mixed sizes");

  // cam4 sees the sheet only in frames no other camera sees.
  CalibrationProblem apart = good;
  std::set<std::size_t> frames4;
  for (const auto& v : apart.views)
    if (v.camera_index == 4) frames4.insert(v.frame_index);
  std::erase_if(apart.views, [&](const SheetView& v) {
    return v.camera_index != 4 && frames4.count(v.frame_index) > 0;
  });
  expect_failure(apart, "the rig cannot be connected: cam4 shares no view");

  // All views parallel: the sheet only ever lies flat on the table (shifted, turned).
  sim::CalibrationPosesOptions flat;
  flat.poses = 0;
  Scene parallel{geometry::make_default_rig(), {}};
  for (int k = 0; k < 6; ++k)
    parallel.placements.push_back(sim::table_placement(210, 297, -0.2 + 0.08 * k, 0.03 * (k % 3),
                                                       0.3 * k, markers::Face::kFront, 0.0));
  expect_failure(project(parallel), "degenerate poses");

  CalibrationOptions table_out = table_options();
  table_out.table_frame = 99;
  expect_failure(good, "the table frame", table_out);
}

TEST(CalibrationSolver, TheCalibratedRigRoundTripsThroughItsFiles) {
  const Scene scene = make_scene(geometry::make_default_rig(), 6);
  CalibrationOptions options = table_options();
  options.frame_rate_hz = 15.0;
  options.covariance = false;
  const auto result = calibration::calibrate_rig(project(scene, 0.1), options);
  const auto folder = testing::scratch_dir("calibrated_rig");
  geometry::save_rig(result.rig, folder);
  const geometry::CameraRig loaded = geometry::load_rig(folder);
  ASSERT_EQ(loaded.size(), result.rig.size());
  for (std::size_t c = 0; c < loaded.size(); ++c) {
    EXPECT_EQ(loaded[c].id(), result.rig[c].id());
    EXPECT_EQ(loaded[c].intrinsics().fx, result.rig[c].intrinsics().fx);
    EXPECT_EQ(loaded[c].intrinsics().distortion.k3, result.rig[c].intrinsics().distortion.k3);
    EXPECT_EQ(loaded[c].world_T_camera().matrix(), result.rig[c].world_T_camera().matrix());
    EXPECT_EQ(loaded[c].frame_rate_hz(), 15.0);
  }
  EXPECT_EQ(loaded.world_frame(), std::string(geometry::kDefaultWorldFrame));
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace papertrack
