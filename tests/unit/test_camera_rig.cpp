// Camera rigs: loading and saving folders, their errors, and the default rig: its design
// constraints, the committed files, and its coverage of an A4 sheet anywhere on the table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/geometry/rig_coverage.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/text/natural_order.hpp"
#include "support/scratch.hpp"

namespace papertrack::geometry {
namespace {

namespace fs = std::filesystem;

PinholeCamera camera(const std::string& id, double x_m) {
  CameraIntrinsics k;
  k.fx = k.fy = 1200;
  k.cx = 639.5;
  k.cy = 479.5;
  k.distortion = {-0.07, 0.02, 1e-4, -1e-4, 0};
  k.width_px = 1280;
  k.height_px = 960;
  return PinholeCamera(id, k, look_at({x_m, 0.1, 0.9}, {0, 0, 0}, Eigen::Vector3d::UnitZ()), 30);
}

void expect_error(const std::function<void()>& action, const std::string& expected) {
  try {
    action();
    ADD_FAILURE() << "no error; expected '" << expected << "'";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
        << "message '" << e.what() << "' lacks '" << expected << "'";
  }
}

TEST(NaturalOrder, DigitRunsCompareAsNumbers) {
  EXPECT_TRUE(text::natural_less("cam2", "cam10"));
  EXPECT_FALSE(text::natural_less("cam10", "cam2"));
  EXPECT_TRUE(text::natural_less("cam", "cam0"));
  EXPECT_TRUE(text::natural_less("cam1", "cam01"));
  EXPECT_FALSE(text::natural_less("cam1", "cam1"));
  EXPECT_TRUE(text::natural_less("left", "right"));
  EXPECT_TRUE(text::natural_less("a9b", "a10a"));
}

TEST(CameraRig, SortsByIdAndRejectsDuplicates) {
  const CameraRig rig({camera("cam10", 0.3), camera("cam2", -0.3), camera("cam0", 0.0)});
  ASSERT_EQ(rig.size(), 3u);
  EXPECT_EQ(rig[0].id(), "cam0");
  EXPECT_EQ(rig[1].id(), "cam2");
  EXPECT_EQ(rig[2].id(), "cam10");
  EXPECT_EQ(rig.find("cam2")->position_world().x(), -0.3);
  EXPECT_EQ(rig.find("cam3"), nullptr);
  EXPECT_EQ(rig.world_frame(), kDefaultWorldFrame);
  expect_error([] { CameraRig({}); }, "no cameras");
  expect_error(
      [] {
        CameraRig({camera("cam1", 0), camera("cam1", 0.2)});
      },
      "duplicate camera id 'cam1'");
  expect_error(
      [] {
        CameraRig({camera("cam1", 0)}, Workspace{0.5, -0.5, -0.3, 0.3});
      },
      "workspace is empty");
}

TEST(CameraRig, SaveAndLoadRoundTrip) {
  const fs::path dir = papertrack::testing::scratch_dir("round_trip") / "nested" / "rig";
  const CameraRig rig({camera("cam10", 0.3), camera("cam2", -0.3)},
                      Workspace{-0.5, 0.5, -0.35, 0.35}, "test table, z up");
  save_rig(rig, dir);
  EXPECT_TRUE(fs::exists(dir / "cam2.yaml"));
  EXPECT_TRUE(fs::exists(dir / "cam10.yaml"));
  EXPECT_TRUE(fs::exists(dir / "rig.yaml"));
  const CameraRig back = load_rig(dir);
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < rig.size(); ++i) {
    EXPECT_EQ(camera_to_yaml(back[i]), camera_to_yaml(rig[i]));
  }
  EXPECT_EQ(back.world_frame(), "test table, z up");
  ASSERT_TRUE(back.workspace().has_value());
  EXPECT_EQ(back.workspace()->x_min_m, -0.5);
  EXPECT_EQ(back.workspace()->y_max_m, 0.35);

  // Saving the same rig again overwrites; saving in Rodrigues form reads back to 1e-12.
  EXPECT_NO_THROW(save_rig(rig, dir, RotationFormat::kRodrigues));
  const CameraRig rodrigues = load_rig(dir);
  EXPECT_LT((rodrigues[1].world_T_camera().matrix() - rig[1].world_T_camera().matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(CameraRig, LoadsWithoutRigYamlAndAcceptsYml) {
  const fs::path dir = papertrack::testing::scratch_dir("no_rig_yaml");
  write_camera_file(dir / "b.yml", camera("cam1", 0.1));
  write_camera_file(dir / "a.yaml", camera("cam0", 0.0));
  std::ofstream(dir / "notes.txt") << "not a camera";
  const CameraRig rig = load_rig(dir);
  ASSERT_EQ(rig.size(), 2u);
  EXPECT_EQ(rig[0].id(), "cam0");
  EXPECT_FALSE(rig.workspace().has_value());
  EXPECT_EQ(rig.world_frame(), kDefaultWorldFrame);
  // rig.yml is the rig file too, not a camera.
  std::ofstream(dir / "rig.yml") << "world_frame: lab bench\nworkspace_x_m: [0, 1]\n"
                                    "workspace_y_m: [0, 0.5]\n";
  const CameraRig with_rig_yml = load_rig(dir);
  EXPECT_EQ(with_rig_yml.size(), 2u);
  EXPECT_EQ(with_rig_yml.world_frame(), "lab bench");
  ASSERT_TRUE(with_rig_yml.workspace().has_value());
  EXPECT_EQ(with_rig_yml.workspace()->y_max_m, 0.5);
}

TEST(CameraRig, LoadErrorsNameTheFile) {
  const fs::path empty = papertrack::testing::scratch_dir("empty");
  expect_error([&] { load_rig(empty); }, empty.string() + ": no camera files");
  expect_error([&] { load_rig(empty / "absent"); }, "absent: not a folder");

  const fs::path dupes = papertrack::testing::scratch_dir("duplicates");
  write_camera_file(dupes / "first.yaml", camera("cam0", 0.0));
  write_camera_file(dupes / "second.yaml", camera("cam0", 0.2));
  expect_error([&] { load_rig(dupes); }, (dupes / "second.yaml").string() +
                                             ": camera_id: 'cam0' is also the id in " +
                                             (dupes / "first.yaml").string());

  const fs::path bad = papertrack::testing::scratch_dir("bad_file");
  write_camera_file(bad / "cam0.yaml", camera("cam0", 0.0));
  std::ofstream(bad / "cam1.yaml") << "%YAML:1.0\n---\ncamera_id: cam1\nimage_width: 1280\n";
  expect_error([&] { load_rig(bad); }, (bad / "cam1.yaml").string() + ": image_height: missing");

  const fs::path bad_rig = papertrack::testing::scratch_dir("bad_rig_yaml");
  write_camera_file(bad_rig / "cam0.yaml", camera("cam0", 0.0));
  std::ofstream(bad_rig / "rig.yaml") << "workspace_x_m: [ 0.5, -0.5 ]\nworkspace_y_m: [ -1, 1 ]\n";
  expect_error([&] { load_rig(bad_rig); },
               (bad_rig / "rig.yaml").string() + ": workspace_x_m: min must be < max");
  std::ofstream(bad_rig / "rig.yaml") << "workspace_x_m: [ -0.5, 0.5 ]\n";
  expect_error([&] { load_rig(bad_rig); }, "rig.yaml: workspace_y_m: missing");
  std::ofstream(bad_rig / "rig.yaml")
      << "workspace_x_m: [ -0.5, .nan ]\nworkspace_y_m: [ -1, 1 ]\n";
  expect_error([&] { load_rig(bad_rig); }, "rig.yaml: workspace_x_m: not finite");
  std::ofstream(bad_rig / "rig.yaml") << "world_frame: [ 1 ]\n";
  expect_error([&] { load_rig(bad_rig); }, "rig.yaml: world_frame: expected a string");
}

TEST(CameraRig, SaveRefusesAFolderHoldingOtherCameras) {
  const fs::path dir = papertrack::testing::scratch_dir("foreign");
  write_camera_file(dir / "old.yaml", camera("old", 0.0));
  expect_error([&] { save_rig(CameraRig({camera("cam0", 0.0)}), dir); },
               (dir / "old.yaml").string() + ": holds a camera that is not in the rig");
}

// ---- The default rig -------------------------------------------------------------------------

double tilt_deg(const PinholeCamera& c) {
  return std::acos(std::clamp(-c.optical_axis_world().z(), -1.0, 1.0)) * 180 / std::numbers::pi;
}

TEST(DefaultRig, MeetsItsDesignConstraints) {
  const CameraRig rig = make_default_rig();
  ASSERT_EQ(rig.size(), 5u);
  ASSERT_TRUE(rig.workspace().has_value());
  EXPECT_DOUBLE_EQ(rig.workspace()->size_x_m(), 1.0);
  EXPECT_DOUBLE_EQ(rig.workspace()->size_y_m(), 0.7);
  EXPECT_DOUBLE_EQ(rig.workspace()->x_min_m + rig.workspace()->x_max_m, 0.0);
  int near_vertical = 0, tilted = 0;
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const PinholeCamera& c = rig[i];
    const CameraIntrinsics& k = c.intrinsics();
    EXPECT_EQ(c.id(), "cam" + std::to_string(i));
    EXPECT_EQ(c.width_px(), 1280);
    EXPECT_EQ(c.height_px(), 960);
    EXPECT_EQ(c.frame_rate_hz(), 15.0);
    EXPECT_GE(c.position_world().z(), 0.8) << c.id();
    EXPECT_LE(c.position_world().z(), 1.0) << c.id();
    EXPECT_GE(k.fx, 1100) << c.id();
    EXPECT_LE(k.fx, 1400) << c.id();
    const double hfov_deg = k.horizontal_fov_rad() * 180 / std::numbers::pi;
    EXPECT_GE(hfov_deg, 49) << c.id();
    EXPECT_LE(hfov_deg, 60) << c.id();
    EXPECT_LE(k.distortion.k1, -0.05) << c.id();
    EXPECT_GE(k.distortion.k1, -0.1) << c.id();
    EXPECT_LT(std::abs(k.distortion.p1), 3e-4) << c.id();
    EXPECT_LT(std::abs(k.distortion.p2), 3e-4) << c.id();
    // The distortion stays one-to-one well beyond the image corners.
    EXPECT_GT(c.max_monotonic_radius(), 1.5 * std::hypot(640.0, 480.0) / k.fx) << c.id();
    const double tilt = tilt_deg(c);
    if (tilt < 5) ++near_vertical;
    if (tilt >= 20 - 1e-9 && tilt <= 35) ++tilted;
    // Every camera looks at the table, and its image centre falls inside the workspace.
    const Ray3 centre = c.back_project({k.cx, k.cy});
    ASSERT_LT(centre.direction.z(), 0) << c.id();
    const Eigen::Vector3d hit = centre.at(-centre.origin.z() / centre.direction.z());
    EXPECT_TRUE(rig.workspace()->contains(hit.x(), hit.y())) << c.id();
  }
  EXPECT_EQ(near_vertical, 1);
  EXPECT_EQ(tilted, 4);
  const CameraRig fast = make_default_rig(30.0);
  for (const PinholeCamera& c : fast.cameras())
    EXPECT_EQ(c.frame_rate_hz(), 30);
}

TEST(DefaultRig, CommittedFilesAreTheGeneratedRig) {
  const fs::path committed = fs::path(PAPERTRACK_SOURCE_DIR) / "deploy" / "rig" / "default";
  const CameraRig loaded = load_rig(committed);
  const CameraRig generated = make_default_rig();
  ASSERT_EQ(loaded.size(), generated.size());
  // Equal to rounding (the tool test rig_tool.make_default compares the bytes).
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    const PinholeCamera &a = loaded[i], &b = generated[i];
    EXPECT_EQ(a.id(), b.id());
    EXPECT_EQ(a.frame_rate_hz(), b.frame_rate_hz());
    EXPECT_EQ(a.width_px(), b.width_px());
    EXPECT_LT((a.intrinsics().camera_matrix() - b.intrinsics().camera_matrix()).norm(), 1e-9);
    const Distortion &da = a.intrinsics().distortion, &db = b.intrinsics().distortion;
    EXPECT_LT(std::abs(da.k1 - db.k1) + std::abs(da.k2 - db.k2) + std::abs(da.p1 - db.p1) +
                  std::abs(da.p2 - db.p2) + std::abs(da.k3 - db.k3),
              1e-12);
    EXPECT_LT((a.world_T_camera().matrix() - b.world_T_camera().matrix()).norm(), 1e-12) << a.id();
  }
  ASSERT_TRUE(loaded.workspace().has_value());
  EXPECT_EQ(loaded.workspace()->x_min_m, generated.workspace()->x_min_m);
  EXPECT_EQ(loaded.workspace()->y_max_m, generated.workspace()->y_max_m);
}

FlatSheet standard_a4() {
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  FlatSheet sheet;
  sheet.width_m = layout.spec().width_mm / 1000;
  sheet.height_m = layout.spec().height_mm / 1000;
  for (const markers::PlacedMarker& m : layout.markers()) {
    sheet.marks.push_back({m.origin_mm.x / 1000, m.origin_mm.y / 1000,
                           (m.origin_mm.x + m.width_mm) / 1000,
                           (m.origin_mm.y + m.height_mm) / 1000});
  }
  return sheet;
}

TEST(RigCoverage, PlacementsKeepTheSheetInsideTheWorkspace) {
  const FlatSheet sheet = standard_a4();
  const Workspace w = default_workspace();
  const auto placements = sample_placements(w, sheet, 5, 12, 500, 3);
  EXPECT_EQ(placements.size(), 5u * 5u * 12u + 500u);
  double max_x = -1;
  for (const TablePlacement& p : placements) {
    for (double sx : {0.0, sheet.width_m}) {
      for (double sy : {0.0, sheet.height_m}) {
        const Eigen::Vector3d corner = sheet_point_world(sheet, p, sx, sy);
        EXPECT_TRUE(w.contains(corner.x() * (1 - 1e-12), corner.y() * (1 - 1e-12)));
        max_x = std::max(max_x, corner.x());
      }
    }
  }
  EXPECT_NEAR(max_x, w.x_max_m, 1e-12);  // the grid reaches the workspace's edge
  // Yaw 0, face up: paper x along world x, paper y along world -y.
  const TablePlacement origin{0.1, 0.2, 0.0};
  const Eigen::Vector3d top_left = sheet_point_world(sheet, origin, 0, 0);
  EXPECT_NEAR(top_left.x(), 0.1 - 0.105, 1e-15);
  EXPECT_NEAR(top_left.y(), 0.2 + 0.1485, 1e-15);
}

TEST(RigCoverage, MarkHeightsMatchAPinholeLookingStraightDown) {
  // No distortion, straight down from 1 m: a 44.2 mm mark is f * 0.0442 px tall anywhere.
  CameraIntrinsics k;
  k.fx = k.fy = 1000;
  k.cx = 639.5;
  k.cy = 479.5;
  k.width_px = 1280;
  k.height_px = 960;
  const CameraRig rig(
      {PinholeCamera("down", k, look_at({0, 0, 1}, {0, 0, 0}, Eigen::Vector3d::UnitY()))});
  const FlatSheet sheet = standard_a4();
  const auto views = view_sheet(rig, sheet, {0.05, -0.02, 0.3});
  ASSERT_EQ(views.size(), 1u);
  ASSERT_TRUE(views[0].full);
  ASSERT_EQ(views[0].mark_heights_px.size(), 30u);
  for (double h : views[0].mark_heights_px)
    EXPECT_NEAR(h, 1000 * 0.0442, 0.05);
  // Pushed off the edge of the image, the sheet is not seen whole.
  EXPECT_FALSE(view_sheet(rig, sheet, {0.6, 0.0, 0.0})[0].full);
}

// What docs/rig.md claims for the default rig, measured with the placements below (55 px for two
// views everywhere was not reachable with five cameras >= 0.8 m high, tilted >= 20 degrees,
// f <= 1400 px; docs/rig.md says why).
constexpr double kWholeViewMinPx = 50.0;        // every marker of every whole view (50.9)
constexpr double kSecondViewMinPx = 52.5;       // second-best whole view's smallest marker (52.7)
constexpr double kTwoGoodViewsFraction = 0.74;  // placements with two views all in 55..130 px
                                                // (75.3 %)

std::string spread_text(const Spread& s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << s.min << " / " << s.median << " / " << s.max;
  return out.str();
}

TEST(DefaultRig, SeesAnA4SheetAnywhereInTheWorkspaceTwice) {
  const CameraRig rig = make_default_rig();
  const FlatSheet sheet = standard_a4();
  ASSERT_EQ(sheet.marks.size(), 30u);
  ASSERT_NEAR(sheet.marks[0].y1_m - sheet.marks[0].y0_m, 0.0442, 1e-4);
  // Every yaw in 10-degree steps on a 13 x 13 grid reaching the workspace's edges and corners,
  // plus 5000 random placements.
  const auto placements = sample_placements(*rig.workspace(), sheet, 13, 36, 5000, 1);
  CoverageOptions options;  // whole sheet 2 px inside the image; band 55..130 px
  const CoverageReport r = measure_coverage(rig, sheet, placements, options);

  std::cout << "default rig, " << r.placements << " A4 placements\n"
            << "  fewest whole views " << r.min_full_views << ", fewest good views "
            << r.min_good_views << "\n  placements by good views:";
  for (std::size_t n : r.placements_by_good_views)
    std::cout << ' ' << n;
  std::cout << "\n  marker px (min / median / max): whole views "
            << spread_text(r.mark_heights_full_px) << ", good views "
            << spread_text(r.mark_heights_good_px) << ", second-best view's smallest "
            << spread_text(r.per_placement_second_best_min_px) << '\n';
  RecordProperty("marker_px_whole_views", spread_text(r.mark_heights_full_px));
  RecordProperty("marker_px_second_best_view", spread_text(r.per_placement_second_best_min_px));

  // The claims of docs/rig.md.
  EXPECT_GE(r.min_full_views, 2u) << "worst at (" << r.worst.x_m << ", " << r.worst.y_m << ")";
  EXPECT_GE(r.mark_heights_full_px.min, kWholeViewMinPx);
  EXPECT_LE(r.mark_heights_full_px.max, options.band_max_px);
  EXPECT_GE(r.per_placement_second_best_min_px.min, kSecondViewMinPx);
  const double two_good =
      1.0 - static_cast<double>(r.placements_by_good_views[0] + r.placements_by_good_views[1]) /
                static_cast<double>(r.placements);
  EXPECT_GE(two_good, kTwoGoodViewsFraction);
}

}  // namespace
}  // namespace papertrack::geometry
