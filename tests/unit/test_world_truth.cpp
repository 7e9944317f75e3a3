// Ground truth: projections, faces, occlusion by hands and by the sheet itself, speed, gt.json.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/hands.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/sheet_raycast.hpp"
#include "papertrack/sim/sheet_shapes.hpp"

namespace papertrack::sim {
namespace {

const markers::SheetLayout& layout() {
  static const markers::SheetLayout l = markers::SheetLayout::make(markers::SheetSpec{});
  return l;
}

const std::vector<geometry::PinholeCamera>& rig() {
  static const std::vector<geometry::PinholeCamera> cams = geometry::make_default_rig().cameras();
  return cams;
}

// Brute force, written differently from the library: every triangle of every cell, by the plane
// of the triangle and signed areas.
bool crosses_triangle(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                      const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      Eigen::Vector3d& at) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double d0 = n.dot(from - a), d1 = n.dot(to - a);
  if ((d0 > 0) == (d1 > 0) || d0 == d1) return false;
  at = from + (d0 / (d0 - d1)) * (to - from);
  const double s0 = n.dot((b - a).cross(at - a)), s1 = n.dot((c - b).cross(at - b)),
               s2 = n.dot((a - c).cross(at - c));
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

// Paper point of a world point on a cell's triangle, from its barycentric weights.
Eigen::Vector2d paper_of(const Eigen::Vector3d& at, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector2d& pa, const Eigen::Vector2d& pb,
                         const Eigen::Vector2d& pc) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double area = n.squaredNorm();
  const double wa = n.dot((c - b).cross(at - b)) / area;
  const double wb = n.dot((a - c).cross(at - c)) / area;
  return wa * pa + wb * pb + (1 - wa - wb) * pc;
}

bool brute_force_blocked(const SheetMesh& m, const Eigen::Vector3d& eye, const TruthPoint& p,
                         double exclude_mm) {
  const double cw = m.width_mm / (m.cols - 1), ch = m.height_mm / (m.rows - 1);
  for (int j = 0; j + 1 < m.rows; ++j) {
    for (int i = 0; i + 1 < m.cols; ++i) {
      const Eigen::Vector3d &p00 = m.node(i, j), &p10 = m.node(i + 1, j), &p01 = m.node(i, j + 1),
                            &p11 = m.node(i + 1, j + 1);
      const Eigen::Vector2d q00(i * cw, j * ch), q10((i + 1) * cw, j * ch),
          q01(i * cw, (j + 1) * ch), q11((i + 1) * cw, (j + 1) * ch);
      Eigen::Vector3d at;
      const Eigen::Vector2d here(p.paper_mm.x, p.paper_mm.y);
      if (crosses_triangle(eye, p.world_m, p00, p10, p11, at) &&
          (paper_of(at, p00, p10, p11, q00, q10, q11) - here).norm() > exclude_mm) {
        return true;
      }
      if (crosses_triangle(eye, p.world_m, p00, p11, p01, at) &&
          (paper_of(at, p00, p11, p01, q00, q11, q01) - here).norm() > exclude_mm) {
        return true;
      }
    }
  }
  return false;
}

// A corner rolled over by 5.2 rad (298 degrees) at radius 25 mm: the tip of the roll lies over the
// flat part next to the cut line (up to 25 mm before it) and hides it from above.
SheetMesh rolled_corner_mesh() {
  const SheetPlacement placement =
      table_placement(210, 297, 0.02, -0.03, 0.3, markers::Face::kFront);
  GeneratorBend bend;
  bend.across_angle_rad = std::atan2(297.0, 210.0);  // towards the corner (W, H)
  const Eigen::Vector2d a(std::cos(bend.across_angle_rad), std::sin(bend.across_angle_rad));
  bend.origin_mm = Eigen::Vector2d(210, 297) - 130.0 * a;
  bend.profile = BendProfile({{0.0, 131.0, 1.0 / 25.0}});
  return bent_mesh(210, 297, 54, 76, placement, bend);
}

TEST(GroundTruth, PointsSitOnTheSheetAtTheLayoutsPositions) {
  const WorldState w = make_scenario("cylinder", 4)->at(0);
  const FrameTruth t = place_truth_points(w, layout());
  ASSERT_EQ(t.markers.size(), layout().markers().size());
  std::size_t expected = 0;
  for (const auto& m : layout().markers())
    expected += 5 + m.dots.size();
  EXPECT_EQ(t.points.size(), expected);
  for (std::size_t mi = 0; mi < t.markers.size(); ++mi) {
    const auto& lm = layout().markers()[mi];
    const MarkerTruth& mt = t.markers[mi];
    EXPECT_EQ(mt.marker_id, lm.id);
    EXPECT_EQ(t.points[mt.first_point].kind, TruthPointKind::kCenter);
    EXPECT_EQ(t.points[mt.first_point + 2].paper_mm.x, lm.origin_mm.x + lm.width_mm);
    for (std::size_t k = 0; k < lm.dots.size(); ++k) {
      const TruthPoint& d = t.points[mt.first_point + 5 + k];
      EXPECT_EQ(d.kind, TruthPointKind::kDot);
      EXPECT_EQ(d.bar, lm.dots[k].bar);
      EXPECT_EQ(d.index, lm.dots[k].index);
      EXPECT_TRUE(d.world_m.isApprox(w.sheet.point_m(d.paper_mm.x, d.paper_mm.y)));
    }
  }
  WorldState wrong = w;
  wrong.sheet.width_mm = 200;
  EXPECT_THROW(place_truth_points(wrong, layout()), std::invalid_argument);
}

// Pixels are exactly PinholeCamera::project, and back-projecting a pixel gives a ray through the
// point.
TEST(GroundTruth, ProjectionsRoundTripThroughTheCamera) {
  for (const char* name : {"flat", "corner_curl", "hanging"}) {
    const WorldState w = make_scenario(name, 3)->at(0);
    const FrameTruth t = compute_ground_truth(w, layout(), rig());
    ASSERT_EQ(t.cameras.size(), rig().size());
    int checked = 0;
    for (std::size_t c = 0; c < rig().size(); ++c) {
      const auto& cam = rig()[c];
      EXPECT_EQ(t.cameras[c].camera_id, cam.id());
      for (std::size_t k = 0; k < t.points.size(); ++k) {
        const PointView& v = t.cameras[c].points[k];
        if (v.flags & kBehind) continue;
        const auto px = cam.project(t.points[k].world_m);
        ASSERT_TRUE(px.has_value());
        EXPECT_EQ(v.pixel_px, *px);
        EXPECT_EQ(bool(v.flags & kOutside), !cam.sees(t.points[k].world_m));
        if (v.flags & kOutside) continue;
        const geometry::Ray3 ray = cam.back_project(v.pixel_px);
        const Eigen::Vector3d to_point = t.points[k].world_m - ray.origin;
        EXPECT_LT((to_point - to_point.dot(ray.direction) * ray.direction).norm(), 1e-9);
        ++checked;
      }
    }
    EXPECT_GT(checked, 500) << name;
  }
}

// The default rig sees a flat sheet anywhere in the workspace whole from two cameras or more,
// on the face that is up, with nothing hidden.
TEST(GroundTruth, FlatSheetsAreSeenWholeByTwoCamerasOnTheFaceThatIsUp) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    for (const char* name : {"flat", "flipped"}) {
      const markers::Face up =
          std::string(name) == "flat" ? markers::Face::kFront : markers::Face::kBack;
      const FrameTruth t = compute_ground_truth(make_scenario(name, seed)->at(0), layout(), rig());
      for (std::size_t m = 0; m < t.markers.size(); ++m) {
        int views = 0;
        for (const CameraTruth& c : t.cameras) {
          views += c.markers[m].fully_visible;
          if (c.markers[m].fully_visible) {
            EXPECT_EQ(c.markers[m].face, up);
            EXPECT_GT(c.markers[m].height_px, 50.0);
            EXPECT_LT(c.markers[m].height_px, 140.0);
          }
        }
        EXPECT_GE(views, 2) << name << " seed " << seed << " marker " << t.markers[m].marker_id;
      }
      for (const CameraTruth& c : t.cameras) {
        for (const PointView& v : c.points) {
          EXPECT_FALSE(v.flags & (kHiddenBySheet | kHiddenByHand | kGrazing | kBehind));
          EXPECT_EQ(v.face, up);
          EXPECT_LT(v.view_angle_rad, 0.8);
        }
      }
    }
  }
}

TEST(GroundTruth, AFullyVisibleMarkerHasEveryPointVisibleOnOneFace) {
  ScenarioOptions o;
  o.with_hands = true;
  const FrameTruth t = compute_ground_truth(make_scenario("crease", 5, o)->at(0), layout(), rig());
  int full = 0, partial = 0;
  for (const CameraTruth& c : t.cameras) {
    for (std::size_t m = 0; m < t.markers.size(); ++m) {
      const MarkerTruth& mt = t.markers[m];
      bool all = true;
      int visible = 0;
      for (std::size_t k = mt.first_point; k < mt.first_point + mt.point_count; ++k) {
        all = all && c.points[k].visible() && c.points[k].face == c.points[mt.first_point].face;
        visible += c.points[k].visible();
      }
      EXPECT_EQ(c.markers[m].fully_visible, all);
      EXPECT_EQ(c.markers[m].visible_points, visible);
      full += all;
      partial += !all && visible > 0;
    }
  }
  EXPECT_GT(full, 0);
  EXPECT_GT(partial, 0);  // the hand and the fold break some markers
}

TEST(GroundTruth, GrazingViewsAreFlagged) {
  // A camera 2 cm above the table, 0.6 m from a flat sheet, looking across it.
  const geometry::PinholeCamera& base = rig()[0];
  const geometry::PinholeCamera low(
      "low", base.intrinsics(),
      geometry::look_at({0.6, 0.0, 0.02}, {0.0, 0.0, 0.0}, Eigen::Vector3d::UnitZ()));
  WorldState w;
  w.sheet = flat_mesh(210, 297, 54, 76, table_placement(210, 297, 0, 0, 0, markers::Face::kFront));
  const FrameTruth t = compute_ground_truth(w, layout(), {low});
  for (const PointView& v : t.cameras[0].points) {
    EXPECT_TRUE(v.flags & kGrazing);
    EXPECT_GT(v.view_angle_rad, 1.5);
  }
  GroundTruthOptions lenient;
  lenient.max_view_angle_rad = 1.5707;
  const FrameTruth t2 = compute_ground_truth(w, layout(), {low}, lenient);
  for (const PointView& v : t2.cameras[0].points)
    EXPECT_FALSE(v.flags & kGrazing);
}

// Readability: a sheet facing a camera straight on images one unit to f * unit / distance pixels
// along both axes; turned away from it, the gaps along the tilt shrink by the cosine, and past
// the 2 px limit a fully visible marker is no longer readable. Markers across the crease's fold
// are bent beyond 30 degrees.
TEST(GroundTruth, ReadableMarkersHaveWideEnoughGapsAndLittleBend) {
  const geometry::PinholeCamera& base = rig()[0];
  geometry::CameraIntrinsics k = base.intrinsics();
  k.distortion = {};  // no lens distortion: the expected size is f * unit / distance exactly
  WorldState w;
  w.sheet = flat_mesh(210, 297, 54, 76, table_placement(210, 297, 0, 0, 0, markers::Face::kFront));
  const double unit_m = layout().unit_mm() * 1e-3;
  for (const double tilt_deg : {0.0, 60.0, 80.0}) {
    const double tilt = tilt_deg * M_PI / 180, distance = 0.6;
    const Eigen::Vector3d eye(0.0, -distance * std::sin(tilt), distance * std::cos(tilt));
    const geometry::PinholeCamera cam(
        "tilted", k, geometry::look_at(eye, {0.0, 0.0, 0.0}, Eigen::Vector3d::UnitY()));
    GroundTruthOptions lenient;
    lenient.max_view_angle_rad = 1.55;  // let the 80 degree view count as fully visible
    const FrameTruth t = compute_ground_truth(w, layout(), {cam}, lenient);
    int fully = 0, readable = 0;
    for (std::size_t m = 0; m < t.markers.size(); ++m) {
      const MarkerView& v = t.cameras[0].markers[m];
      if (!v.fully_visible) continue;
      ++fully;
      readable += v.readable;
      EXPECT_NEAR(v.bend_rad, 0.0, 1e-6);
      const Eigen::Vector3d centre = t.points[t.markers[m].first_point].world_m;
      const double along_view = (centre - eye).norm();
      // Foreshortened by about cos(tilt), at the marker's own distance (perspective varies it a
      // little across the marker and the sheet).
      const double expected = k.fx * unit_m / along_view * std::cos(tilt);
      EXPECT_NEAR(v.min_gap_px, expected, 0.25 * expected + 0.05) << tilt_deg;
      EXPECT_EQ(v.readable, v.min_gap_px >= lenient.min_readable_gap_px);
    }
    EXPECT_GT(fully, 20) << tilt_deg;
    if (tilt_deg == 0) {
      EXPECT_EQ(readable, fully);
    }
    if (tilt_deg > 70) {
      EXPECT_EQ(readable, 0) << tilt_deg;
    }
  }
  // The crease folds some markers by about 90 degrees: fully visible, perhaps, but not readable.
  const FrameTruth crease =
      compute_ground_truth(make_scenario("crease", 1)->at(0), layout(), rig());
  int bent = 0;
  for (const CameraTruth& c : crease.cameras)
    for (const MarkerView& v : c.markers) {
      if (v.bend_rad > GroundTruthOptions{}.max_readable_bend_rad) {
        ++bent;
        EXPECT_FALSE(v.readable);
      }
      if (v.readable) {
        EXPECT_TRUE(v.fully_visible);
      }
    }
  EXPECT_GT(bent, 0);
}

// Occlusion by hands, checked another way: the signed distance to a capsule along a line of sight
// is convex, so a ternary search finds its minimum and bisection the entry into the capsule. A
// point is flagged hidden exactly when some capsule's minimum is negative (lines of sight within
// 0.01 mm of a capsule's surface are too close to call and skipped); the entry lies between
// camera and point and images onto the point's pixel.
TEST(GroundTruth, HandOcclusionAgreesWithTheCapsulesInEveryCamera) {
  ScenarioOptions o;
  o.with_hands = true;
  int hidden = 0, hidden_in_some_camera_only = 0, compared = 0;
  for (const char* name : {"flat", "cylinder", "pickup", "slide"}) {
    const auto s = make_scenario(name, 11, o);
    const WorldState w = s->at(0.5 * s->duration_s());
    ASSERT_FALSE(w.hands.empty());
    const FrameTruth t = compute_ground_truth(w, layout(), rig());
    for (std::size_t k = 0; k < t.points.size(); ++k) {
      const Eigen::Vector3d& p = t.points[k].world_m;
      int cameras_hiding = 0;
      for (std::size_t c = 0; c < rig().size(); ++c) {
        const PointView& v = t.cameras[c].points[k];
        if (v.flags & kBehind) continue;
        const Eigen::Vector3d eye = rig()[c].position_world();
        auto at = [&](double u) { return Eigen::Vector3d(eye + u * (p - eye)); };
        double deepest = 1e9;
        std::optional<Eigen::Vector3d> entry;
        for (const HandShape& h : w.hands) {
          for (const Capsule& cap : h.parts) {
            auto d = [&](double u) { return capsule_distance_m(cap, at(u)); };
            double lo = 0, hi = 1;
            for (int it = 0; it < 200; ++it) {
              const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
              (d(m1) < d(m2) ? hi : lo) = d(m1) < d(m2) ? m2 : m1;
            }
            const double u_min = 0.5 * (lo + hi);
            deepest = std::min(deepest, d(u_min));
            if (d(u_min) < 0) {
              double a = 0, b = u_min;  // d(a) > 0 (the camera is outside), d(b) < 0
              for (int it = 0; it < 100; ++it)
                (d(0.5 * (a + b)) > 0 ? a : b) = 0.5 * (a + b);
              if (!entry || (at(a) - eye).norm() < (*entry - eye).norm()) entry = at(a);
            }
          }
        }
        if (std::abs(deepest) < 0.01e-3) continue;
        ++compared;
        EXPECT_EQ(bool(v.flags & kHiddenByHand), deepest < 0)
            << name << " camera " << c << " point " << k;
        if (entry) {
          ++cameras_hiding;
          ++hidden;
          EXPECT_LT((*entry - eye).norm(), (p - eye).norm());  // the hand is in front of the point
          const auto px = rig()[c].project(*entry);
          ASSERT_TRUE(px.has_value());
          EXPECT_LT((*px - v.pixel_px).norm(), 1e-6);
        }
      }
      if (cameras_hiding > 0 && cameras_hiding < static_cast<int>(rig().size())) {
        ++hidden_in_some_camera_only;
      }
    }
  }
  std::cout << compared << " lines of sight compared, " << hidden << " hidden by hands, "
            << hidden_in_some_camera_only << " points hidden from some cameras only\n";
  EXPECT_GT(hidden, 200);
  EXPECT_GT(hidden_in_some_camera_only, 20);  // seen past a hand by one camera, not another
}

TEST(GroundTruth, ARolledCornerHidesTheSheetUnderItAsABruteForceRayTestSays) {
  WorldState w;
  w.sheet = rolled_corner_mesh();
  const FrameTruth t = compute_ground_truth(w, layout(), rig());
  const SheetRaycaster rc(w.sheet);
  const double exclude = 1.5 * std::hypot(rc.cell_width_mm(), rc.cell_height_mm());
  int hidden_from_above = 0, hidden_total = 0;
  for (std::size_t c = 0; c < rig().size(); ++c) {
    const Eigen::Vector3d eye = rig()[c].position_world();
    for (std::size_t k = 0; k < t.points.size(); ++k) {
      const bool flagged = t.cameras[c].points[k].flags & kHiddenBySheet;
      EXPECT_EQ(flagged, brute_force_blocked(w.sheet, eye, t.points[k], exclude))
          << "camera " << c << " point " << k;
      hidden_total += flagged;
      // What cam0 (looking down) cannot see of the flat part lies under the roll's tip.
      const double angle = std::atan2(297.0, 210.0);
      const Eigen::Vector2d a(std::cos(angle), std::sin(angle));
      const double s = (Eigen::Vector2d(t.points[k].paper_mm.x, t.points[k].paper_mm.y) -
                        (Eigen::Vector2d(210, 297) - 130.0 * a))
                           .dot(a);
      if (c == 0 && flagged && s < 0) {
        EXPECT_GT(s, -30.0) << "point " << k;
        ++hidden_from_above;
      }
    }
  }
  EXPECT_GT(hidden_from_above, 5);
  EXPECT_GT(hidden_total, hidden_from_above);
}

TEST(SheetRaycaster, FirstHitMatchesBruteForce) {
  const SheetMesh m = rolled_corner_mesh();
  const SheetRaycaster rc(m);
  // Rays from above the sheet to points on and under it.
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const double u = (k % 20 + 0.5) / 20, v = (k / 20 + 0.5) / 20;
    const Eigen::Vector3d target = m.point_m(210 * u, 297 * v) - Eigen::Vector3d(0, 0, 0.01);
    const Eigen::Vector3d eye(0.3 * std::sin(k), 0.2 * std::cos(k), 0.8);
    const auto hit = rc.first_hit(eye, (target - eye).normalized(), (target - eye).norm());
    double best = 1e9;
    for (int j = 0; j + 1 < m.rows; ++j) {
      for (int i = 0; i + 1 < m.cols; ++i) {
        Eigen::Vector3d at;
        for (int tri = 0; tri < 2; ++tri) {
          const Eigen::Vector3d& b = tri == 0 ? m.node(i + 1, j) : m.node(i + 1, j + 1);
          const Eigen::Vector3d& c = tri == 0 ? m.node(i + 1, j + 1) : m.node(i, j + 1);
          if (crosses_triangle(eye, target, m.node(i, j), b, c, at)) {
            best = std::min(best, (at - eye).norm());
          }
        }
      }
    }
    ASSERT_EQ(hit.has_value(), best < 1e9) << k;
    if (hit) {
      EXPECT_NEAR(hit->distance_m, best, 1e-9);
      const Eigen::Vector3d at = eye + hit->distance_m * (target - eye).normalized();
      // The paper point of the hit lies on the sheet where the ray is (triangles vs bilinear:
      // within a fraction of a millimetre).
      EXPECT_LT((m.point_m(hit->x_mm, hit->y_mm) - at).norm(), 0.3e-3);
      ++hits;
    }
  }
  EXPECT_GT(hits, 350);  // a few rays near the edges pass beside the sheet
}

TEST(GroundTruth, FastEnoughForEveryFrame) {
  // A denser layout (48 markers) and the crease's 28k-node mesh, five cameras.
  const markers::SheetLayout dense = markers::SheetLayout::make({210, 297, 6, 8});
  for (const char* name : {"corner_curl", "crease"}) {
    ScenarioOptions o;
    o.with_hands = true;
    const WorldState w = make_scenario(name, 2, o)->at(0);
    const auto start = std::chrono::steady_clock::now();
    const FrameTruth t = compute_ground_truth(w, dense, rig());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::cout << name << ": " << t.points.size() << " points x " << rig().size() << " cameras, "
              << w.sheet.cols << "x" << w.sheet.rows << " nodes: " << ms << " ms\n";
    EXPECT_GT(t.points.size(), 650u);
    EXPECT_LT(ms, 1000.0);  // ~10-20 ms in a release build; generous for sanitizers
  }
}

// gt.json keeps everything to its documented rounding (world 0.1 um, pixels 1e-4 px, angles 1e-3
// degree) and flags exactly; writing what was read gives the same bytes.
TEST(GroundTruthJson, RoundTripsToItsRounding) {
  ScenarioOptions o;
  o.with_hands = true;
  const auto s = make_scenario("pickup", 8, o);
  std::vector<TruthFrame> frames;
  for (double t : {0.0, 2.5}) {
    TruthFrame f;
    f.state = s->at(t);
    f.truth = compute_ground_truth(f.state, layout(), rig());
    frames.push_back(std::move(f));
  }
  GroundTruthHeader header;
  header.scenario = "pickup";
  header.seed = 8;
  header.rig = "rig";
  header.layout = "layout.json";
  const std::string text = ground_truth_to_json(header, frames);
  const GroundTruthFile back = ground_truth_from_json(text);
  EXPECT_EQ(ground_truth_to_json(back.header, back.frames), text);
  EXPECT_EQ(back.header.scenario, "pickup");
  EXPECT_EQ(back.header.seed, 8u);
  EXPECT_EQ(back.header.rig, "rig");
  EXPECT_EQ(back.header.layout, "layout.json");
  const double world = 0.5e-7 + 1e-15, pixel = 0.5e-4 + 1e-12;
  auto near3 = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
    return (a - b).cwiseAbs().maxCoeff() <= tol;
  };
  ASSERT_EQ(back.frames.size(), 2u);
  for (std::size_t f = 0; f < 2; ++f) {
    const TruthFrame &a = frames[f], &b = back.frames[f];
    EXPECT_EQ(a.state.time_s, b.state.time_s);
    EXPECT_EQ(a.state.sheet.cols, b.state.sheet.cols);
    EXPECT_EQ(a.state.sheet.rows, b.state.sheet.rows);
    ASSERT_EQ(a.state.sheet.nodes_m.size(), b.state.sheet.nodes_m.size());
    for (std::size_t k = 0; k < a.state.sheet.nodes_m.size(); ++k) {
      ASSERT_TRUE(near3(a.state.sheet.nodes_m[k], b.state.sheet.nodes_m[k], world));
    }
    ASSERT_EQ(a.state.hands.size(), b.state.hands.size());
    for (std::size_t h = 0; h < a.state.hands.size(); ++h) {
      ASSERT_EQ(a.state.hands[h].parts.size(), b.state.hands[h].parts.size());
      EXPECT_EQ(a.state.hands[h].grey, b.state.hands[h].grey);
      EXPECT_TRUE(near3(a.state.hands[h].parts[3].b_m, b.state.hands[h].parts[3].b_m, world));
      EXPECT_NEAR(a.state.hands[h].parts[3].radius_m, b.state.hands[h].parts[3].radius_m, world);
    }
    ASSERT_EQ(a.truth.points.size(), b.truth.points.size());
    for (std::size_t k = 0; k < a.truth.points.size(); ++k) {
      EXPECT_EQ(a.truth.points[k].kind, b.truth.points[k].kind);
      EXPECT_EQ(a.truth.points[k].marker_id, b.truth.points[k].marker_id);
      EXPECT_EQ(a.truth.points[k].bar, b.truth.points[k].bar);
      EXPECT_EQ(a.truth.points[k].index, b.truth.points[k].index);
      EXPECT_NEAR(a.truth.points[k].paper_mm.x, b.truth.points[k].paper_mm.x, 1e-6);
      EXPECT_TRUE(near3(a.truth.points[k].world_m, b.truth.points[k].world_m, world));
      EXPECT_TRUE(near3(a.truth.points[k].front_normal, b.truth.points[k].front_normal, world));
    }
    ASSERT_EQ(a.truth.cameras.size(), b.truth.cameras.size());
    for (std::size_t c = 0; c < a.truth.cameras.size(); ++c) {
      EXPECT_EQ(a.truth.cameras[c].camera_id, b.truth.cameras[c].camera_id);
      for (std::size_t k = 0; k < a.truth.points.size(); ++k) {
        const PointView &va = a.truth.cameras[c].points[k], &vb = b.truth.cameras[c].points[k];
        EXPECT_EQ(va.flags, vb.flags);
        EXPECT_EQ(va.face, vb.face);
        if (!(va.flags & kBehind)) {
          EXPECT_LE((va.pixel_px - vb.pixel_px).cwiseAbs().maxCoeff(), pixel);
        }
        EXPECT_NEAR(va.view_angle_rad, vb.view_angle_rad, 0.5e-3 * M_PI / 180 + 1e-12);
      }
      for (std::size_t m = 0; m < a.truth.markers.size(); ++m) {
        const MarkerView &ma = a.truth.cameras[c].markers[m], &mb = b.truth.cameras[c].markers[m];
        EXPECT_EQ(ma.marker_id, mb.marker_id);
        EXPECT_EQ(ma.fully_visible, mb.fully_visible);
        EXPECT_EQ(ma.visible_points, mb.visible_points);
        EXPECT_EQ(ma.face, mb.face);
        EXPECT_NEAR(ma.height_px, mb.height_px, pixel);
        EXPECT_NEAR(ma.min_gap_px, mb.min_gap_px, pixel);
        EXPECT_NEAR(ma.bend_rad, mb.bend_rad, 0.5e-3 * M_PI / 180 + 1e-12);
        EXPECT_EQ(ma.readable, mb.readable);
      }
    }
  }
  std::cout << "gt.json: " << text.size() / 2 << " bytes per frame (pickup, 5 cameras, "
            << frames[0].state.sheet.nodes_m.size() << " nodes)\n";
}

TEST(GroundTruthJson, BadFilesGiveReasons) {
  auto message = [](const std::string& text) {
    try {
      ground_truth_from_json(text);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("not JSON"), std::string::npos);
  EXPECT_NE(message(R"({"format":"other"})").find("format"), std::string::npos);
  TruthFrame f;
  f.state = make_scenario("flat", 1)->at(0);
  f.truth = compute_ground_truth(f.state, layout(), {rig()[0]});
  std::string good = ground_truth_to_json({}, {f});
  EXPECT_EQ(message(good), "no error");
  std::string no_nodes = good;
  no_nodes.replace(no_nodes.find("\"nodes_m\""), 9, "\"nodes_x\"");
  EXPECT_NE(message(no_nodes).find("nodes_m"), std::string::npos);
  std::string bad_flag = good;
  bad_flag.replace(bad_flag.find("\"flags\":[]"), 10, "\"flags\":[\"x\"]");
  EXPECT_NE(message(bad_flag).find("unknown flag"), std::string::npos);
}

}  // namespace
}  // namespace papertrack::sim
