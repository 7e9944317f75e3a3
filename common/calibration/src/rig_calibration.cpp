#include "papertrack/calibration/rig_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <set>
#include <sstream>

#include "bundle_adjustment.hpp"
#include "papertrack/estimation/planar_pose.hpp"

namespace papertrack::calibration {
namespace {

using detail::BaDot;
using detail::IntrinsicBlock;
using detail::PoseBlock;
using geometry::Pose3;

constexpr double kDegenerateTiltDeg = 3.0;  // views closer than this to parallel fix no focal
constexpr double kLowTiltDeg = 20.0;
constexpr int kFewViews = 5;
constexpr int kCoverageCells = 10;

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items)
    out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string fixed(double value, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

PoseBlock block_of(const Pose3& pose) {
  const Eigen::AngleAxisd aa(pose.linear());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  const Eigen::Vector3d t = pose.translation();
  return {r.x(), r.y(), r.z(), t.x(), t.y(), t.z()};
}

Pose3 pose_of(const PoseBlock& b) {
  Pose3 pose = Pose3::Identity();
  pose.linear() = geometry::rotation_from_rodrigues(Eigen::Vector3d(b[0], b[1], b[2]));
  pose.translation() = Eigen::Vector3d(b[3], b[4], b[5]);
  return pose;
}

Pose3 pose_of_cv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r, t;
  rvec.convertTo(r, CV_64F);
  tvec.convertTo(t, CV_64F);
  return pose_of({r.at<double>(0), r.at<double>(1), r.at<double>(2), t.at<double>(0),
                  t.at<double>(1), t.at<double>(2)});
}

IntrinsicBlock block_of(const geometry::CameraIntrinsics& k) {
  const geometry::Distortion& d = k.distortion;
  return {k.fx, k.fy, k.cx, k.cy, d.k1, d.k2, d.p1, d.p2, d.k3};
}

geometry::CameraIntrinsics intrinsics_of(const IntrinsicBlock& b, int width_px, int height_px) {
  geometry::CameraIntrinsics k;
  k.fx = b[0], k.fy = b[1], k.cx = b[2], k.cy = b[3];
  k.distortion = {b[4], b[5], b[6], b[7], b[8]};
  k.width_px = width_px;
  k.height_px = height_px;
  return k;
}

// The dots of one view that survive the checks, as plane and image points.
struct ViewDots {
  std::size_t camera = 0;
  std::size_t frame = 0;
  std::vector<Eigen::Vector3d> points_m;  // sheet frame, z = 0
  std::vector<Eigen::Vector2d> pixels_px;
  std::vector<int> marker_of_dot;  // marker id, for the flatness check
  int rejected = 0;                // dots left out by the neighbourhood check
};

// A marker with a wrong id, or a wrong dot, lands far from where its neighbours' homography puts
// it; the neighbourhood is small, so the lens distortion hardly bends that homography.
ViewDots checked_view(const SheetView& view, double tolerance_px) {
  ViewDots out;
  out.camera = view.camera_index;
  out.frame = view.frame_index;
  const auto& markers = view.markers;
  constexpr std::size_t kNeighbours = 8;
  for (std::size_t m = 0; m < markers.size(); ++m) {
    std::vector<std::pair<double, std::size_t>> by_distance;
    for (std::size_t n = 0; n < markers.size(); ++n)
      if (n != m)
        by_distance.emplace_back((markers[n].center_paper_mm - markers[m].center_paper_mm).norm(),
                                 n);
    std::sort(by_distance.begin(), by_distance.end());
    std::vector<cv::Point2d> plane, image;
    for (std::size_t i = 0; i < std::min(kNeighbours, by_distance.size()); ++i)
      for (const auto& dot : markers[by_distance[i].second].dots) {
        plane.emplace_back(dot.paper_mm.x(), dot.paper_mm.y());
        image.emplace_back(dot.pixel_px.x(), dot.pixel_px.y());
      }
    cv::Mat h;
    try {
      if (plane.size() >= 8) h = cv::findHomography(plane, image, cv::RANSAC, 3.0);
    } catch (const cv::Exception&) {
      h = cv::Mat();  // degenerate neighbours: the marker is kept unchecked
    }
    std::vector<bool> keep(markers[m].dots.size(), true);
    if (!h.empty() && !markers[m].dots.empty()) {
      std::vector<cv::Point2d> mine, predicted;
      for (const auto& dot : markers[m].dots)
        mine.emplace_back(dot.paper_mm.x(), dot.paper_mm.y());
      cv::perspectiveTransform(mine, predicted, h);
      std::vector<double> errors;
      for (std::size_t i = 0; i < mine.size(); ++i)
        errors.push_back(std::hypot(predicted[i].x - markers[m].dots[i].pixel_px.x(),
                                    predicted[i].y - markers[m].dots[i].pixel_px.y()));
      std::vector<double> sorted = errors;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const bool marker_wrong = !sorted.empty() && sorted[sorted.size() / 2] > tolerance_px;
      for (std::size_t i = 0; i < errors.size(); ++i)
        keep[i] = !marker_wrong && errors[i] <= tolerance_px;
    }
    for (std::size_t i = 0; i < keep.size(); ++i) {
      const auto& dot = markers[m].dots[i];
      if (!keep[i] || !dot.pixel_px.allFinite()) {
        ++out.rejected;
        continue;
      }
      out.points_m.emplace_back(dot.paper_mm.x() * 1e-3, dot.paper_mm.y() * 1e-3, 0.0);
      out.pixels_px.push_back(dot.pixel_px);
      out.marker_of_dot.push_back(markers[m].marker_id);
    }
  }
  return out;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
}

// Largest angle between two sheet normals seen from the camera.
double max_tilt_between_deg(const std::vector<Eigen::Vector3d>& normals) {
  double best = 0;
  for (std::size_t i = 0; i < normals.size(); ++i)
    for (std::size_t j = i + 1; j < normals.size(); ++j)
      best = std::max(best, angle_deg(normals[i], normals[j]));
  return best;
}

// Sheet normals (camera frame) from the views' homographies with a rough camera matrix: a guess
// of the focal length scales the angles, but parallel views stay parallel under any guess.
std::vector<Eigen::Vector3d> rough_normals(const std::vector<const ViewDots*>& views,
                                           const Eigen::Matrix3d& k) {
  std::vector<Eigen::Vector3d> normals;
  const Eigen::Matrix3d k_inv = k.inverse();
  for (const ViewDots* v : views) {
    std::vector<Eigen::Vector2d> plane, image;
    for (std::size_t i = 0; i < v->points_m.size(); ++i) {
      plane.emplace_back(v->points_m[i].x(), v->points_m[i].y());
      image.push_back((k_inv * v->pixels_px[i].homogeneous()).hnormalized());
    }
    const auto h = estimation::fit_homography(plane, image);
    if (!h) continue;
    const auto pose = estimation::pose_from_homography(*h);
    if (pose) normals.push_back(pose->linear().col(2));
  }
  return normals;
}

struct Initial {
  IntrinsicBlock intrinsics{};
  std::map<std::size_t, Pose3> camera_T_sheet;  // by frame
};

std::vector<cv::Point3f> cv_points(const ViewDots& v) {
  std::vector<cv::Point3f> out;
  for (const auto& p : v.points_m)
    out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.0f);
  return out;
}
std::vector<cv::Point2f> cv_pixels(const ViewDots& v) {
  std::vector<cv::Point2f> out;
  for (const auto& p : v.pixels_px)
    out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return out;
}

Initial initial_from_opencv(const std::string& id, const std::vector<const ViewDots*>& views,
                            int width_px, int height_px) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const ViewDots* v : views) {
    object.push_back(cv_points(*v));
    image.push_back(cv_pixels(*v));
  }
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  // Few views cannot fix five distortion terms; the adjustment frees them all later.
  const int flags = views.size() < 4 ? cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST : 0;
  try {
    cv::calibrateCamera(object, image, cv::Size(width_px, height_px), k, dist, rvecs, tvecs, flags);
  } catch (const cv::Exception& e) {
    throw CalibrationFailure("camera " + id +
                             ": no initial intrinsics (cv::calibrateCamera: " + e.err + ")");
  }
  Initial init;
  dist.convertTo(dist, CV_64F);
  const auto d = [&](int i) {
    return i < static_cast<int>(dist.total()) ? dist.at<double>(i) : 0.0;
  };
  init.intrinsics = {k.at<double>(0, 0),
                     k.at<double>(1, 1),
                     k.at<double>(0, 2),
                     k.at<double>(1, 2),
                     d(0),
                     d(1),
                     d(2),
                     d(3),
                     d(4)};
  for (std::size_t i = 0; i < views.size(); ++i)
    init.camera_T_sheet[views[i]->frame] = pose_of_cv(rvecs[i], tvecs[i]);
  return init;
}

Initial initial_from_known(const std::string& id, const geometry::CameraIntrinsics& known,
                           const std::vector<const ViewDots*>& views) {
  Initial init;
  init.intrinsics = block_of(known);
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << known.fx, known.skew, known.cx, 0, known.fy, known.cy, 0, 0, 1);
  const geometry::Distortion& d = known.distortion;
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
  for (const ViewDots* v : views) {
    cv::Mat rvec, tvec;
    try {
      cv::solvePnP(cv_points(*v), cv_pixels(*v), k, dist, rvec, tvec);
    } catch (const cv::Exception& e) {
      throw CalibrationFailure("camera " + id + ": no pose of the sheet (cv::solvePnP: " + e.err +
                               ")");
    }
    init.camera_T_sheet[v->frame] = pose_of_cv(rvec, tvec);
  }
  return init;
}

std::string corner_gaps(const std::vector<Eigen::Vector2d>& pixels, int width_px, int height_px) {
  // The image's 3 x 3 corner cells.
  bool seen[2][2] = {{false, false}, {false, false}};
  for (const auto& p : pixels) {
    const int cx = p.x() < width_px / 3.0 ? 0 : (p.x() > 2 * width_px / 3.0 ? 1 : -1);
    const int cy = p.y() < height_px / 3.0 ? 0 : (p.y() > 2 * height_px / 3.0 ? 1 : -1);
    if (cx >= 0 && cy >= 0) seen[cy][cx] = true;
  }
  std::vector<std::string> gaps;
  const char* names[2][2] = {{"top-left", "top-right"}, {"bottom-left", "bottom-right"}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
      if (!seen[y][x]) gaps.emplace_back(names[y][x]);
  return join(gaps);
}

double coverage_share(const std::vector<Eigen::Vector2d>& pixels, int width_px, int height_px) {
  std::vector<bool> cells(kCoverageCells * kCoverageCells, false);
  for (const auto& p : pixels) {
    const int x = std::clamp(static_cast<int>((p.x() + 0.5) * kCoverageCells / width_px), 0,
                             kCoverageCells - 1);
    const int y = std::clamp(static_cast<int>((p.y() + 0.5) * kCoverageCells / height_px), 0,
                             kCoverageCells - 1);
    cells[static_cast<std::size_t>(y * kCoverageCells + x)] = true;
  }
  return static_cast<double>(std::count(cells.begin(), cells.end(), true)) /
         static_cast<double>(cells.size());
}

}  // namespace

Pose3 table_T_sheet_flat(double width_mm, double height_mm) {
  Pose3 pose = Pose3::Identity();
  // Columns: the sheet's axes in the world. Paper x -> world y, paper y -> world x, paper z -> -z.
  pose.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  pose.translation() = -pose.linear() * Eigen::Vector3d(width_mm * 0.5e-3, height_mm * 0.5e-3, 0);
  return pose;
}

CalibrationResult calibrate_rig(const CalibrationProblem& problem,
                                const CalibrationOptions& options) {
  const std::size_t camera_count = problem.camera_ids.size();
  const std::size_t frame_count = problem.frame_names.size();
  if (camera_count == 0 || frame_count == 0 || problem.views.empty())
    throw CalibrationFailure("no frames: nothing to calibrate from");
  if (options.known_intrinsics && options.known_intrinsics->size() != camera_count)
    throw CalibrationFailure("the known intrinsics are for " +
                             std::to_string(options.known_intrinsics->size()) +
                             " cameras, the frames show " + std::to_string(camera_count));

  // Image sizes: one per camera.
  std::vector<std::pair<int, int>> size(camera_count, {0, 0});
  for (const SheetView& view : problem.views) {
    if (view.camera_index >= camera_count || view.frame_index >= frame_count)
      throw CalibrationFailure("a view names a camera or frame that does not exist");
    auto& s = size[view.camera_index];
    const std::pair<int, int> here{view.width_px, view.height_px};
    if (here.first <= 0 || here.second <= 0)
      throw CalibrationFailure("camera " + problem.camera_ids[view.camera_index] +
                               ": an image of size " + std::to_string(here.first) + "x" +
                               std::to_string(here.second));
    if (s.first == 0) s = here;
    if (s != here)
      throw CalibrationFailure("camera " + problem.camera_ids[view.camera_index] +
                               ": images of mixed sizes (" + std::to_string(s.first) + "x" +
                               std::to_string(s.second) + " and " + std::to_string(here.first) +
                               "x" + std::to_string(here.second) + ", frame " +
                               problem.frame_names[view.frame_index] + ")");
  }
  if (options.known_intrinsics)
    for (std::size_t c = 0; c < camera_count; ++c) {
      const auto& k = (*options.known_intrinsics)[c];
      if (k.width_px != size[c].first || k.height_px != size[c].second)
        throw CalibrationFailure("camera " + problem.camera_ids[c] + ": the images are " +
                                 std::to_string(size[c].first) + "x" +
                                 std::to_string(size[c].second) +
                                 ", its known intrinsics are for " + std::to_string(k.width_px) +
                                 "x" + std::to_string(k.height_px));
    }

  std::vector<ViewDots> views;
  std::vector<int> rejected(camera_count, 0);
  for (const SheetView& view : problem.views) {
    ViewDots v = checked_view(view, options.homography_tolerance_px);
    rejected[v.camera] += v.rejected;
    if (static_cast<int>(v.points_m.size()) >= options.min_view_dots) views.push_back(std::move(v));
  }
  std::vector<std::vector<const ViewDots*>> views_of(camera_count);
  for (const ViewDots& v : views)
    views_of[v.camera].push_back(&v);
  for (std::size_t c = 0; c < camera_count; ++c)
    if (views_of[c].empty())
      throw CalibrationFailure("camera " + problem.camera_ids[c] +
                               " never sees the sheet (no frame with " +
                               std::to_string(options.min_view_dots) + " or more dots)");

  // Initial intrinsics and camera_T_sheet per view.
  std::vector<Initial> initial(camera_count);
  std::vector<double> tilt_deg(camera_count, 0.0);
  for (std::size_t c = 0; c < camera_count; ++c) {
    const auto [w, h] = size[c];
    const std::string& id = problem.camera_ids[c];
    Eigen::Matrix3d k_guess;
    k_guess << std::max(w, h), 0, 0.5 * (w - 1), 0, std::max(w, h), 0.5 * (h - 1), 0, 0, 1;
    if (options.known_intrinsics) k_guess = (*options.known_intrinsics)[c].camera_matrix();
    tilt_deg[c] = max_tilt_between_deg(rough_normals(views_of[c], k_guess));
    if (options.known_intrinsics) {
      initial[c] = initial_from_known(id, (*options.known_intrinsics)[c], views_of[c]);
      continue;
    }
    if (views_of[c].size() < 2)
      throw CalibrationFailure("camera " + id +
                               ": one view of the sheet cannot fix its intrinsics (" +
                               "show it in several poses, or give --intrinsics)");
    if (tilt_deg[c] < kDegenerateTiltDeg)
      throw CalibrationFailure("camera " + id + ": degenerate poses: all " +
                               std::to_string(views_of[c].size()) +
                               " views show the sheet parallel (largest angle between them " +
                               fixed(tilt_deg[c], 1) + " degrees); tilt the sheet");
    initial[c] = initial_from_opencv(id, views_of[c], w, h);
    // With Zhang's start the tilt is measured again, now with the camera's own focal length.
    std::vector<Eigen::Vector3d> normals;
    for (const auto& [f, pose] : initial[c].camera_T_sheet)
      normals.push_back(pose.linear().col(2));
    tilt_deg[c] = max_tilt_between_deg(normals);
  }

  // Spanning tree over cameras (maximum weight: the shared view with most dots), from camera 0.
  std::map<std::size_t, std::map<std::size_t, int>> dots_in;  // frame -> camera -> dots
  for (const ViewDots& v : views)
    dots_in[v.frame][v.camera] = static_cast<int>(v.points_m.size());
  std::vector<std::optional<Pose3>> camera_T_ref(camera_count);
  camera_T_ref[0] = Pose3::Identity();
  while (true) {
    int best = 0;
    std::size_t best_from = 0, best_to = 0, best_frame = 0;
    for (const auto& [f, by_camera] : dots_in)
      for (const auto& [a, na] : by_camera)
        for (const auto& [b, nb] : by_camera)
          if (camera_T_ref[a] && !camera_T_ref[b] && std::min(na, nb) > best) {
            best = std::min(na, nb);
            best_from = a, best_to = b, best_frame = f;
          }
    if (best == 0) break;
    camera_T_ref[best_to] = initial[best_to].camera_T_sheet.at(best_frame) *
                            initial[best_from].camera_T_sheet.at(best_frame).inverse() *
                            *camera_T_ref[best_from];
  }
  std::vector<std::string> unconnected;
  for (std::size_t c = 0; c < camera_count; ++c)
    if (!camera_T_ref[c]) unconnected.push_back(problem.camera_ids[c]);
  if (!unconnected.empty())
    throw CalibrationFailure("the rig cannot be connected: " + join(unconnected) +
                             (unconnected.size() == 1 ? " shares" : " share") +
                             " no view of the sheet with " + problem.camera_ids[0] +
                             " or the cameras linked to it");

  detail::BaState state;
  for (std::size_t c = 0; c < camera_count; ++c) {
    IntrinsicBlock k = initial[c].intrinsics;
    if (!options.known_intrinsics) {
      const FixedDistortion& fixed = options.fixed_distortion;
      if (fixed.k1) k[4] = 0;
      if (fixed.k2) k[5] = 0;
      if (fixed.p1) k[6] = 0;
      if (fixed.p2) k[7] = 0;
      if (fixed.k3) k[8] = 0;
    }
    state.intrinsics.push_back(k);
    state.camera_T_ref.push_back(block_of(*camera_T_ref[c]));
  }
  state.ref_T_sheet.assign(frame_count, PoseBlock{0, 0, 0, 0, 0, 1});
  std::vector<bool> frame_used(frame_count, false);
  for (const auto& [f, by_camera] : dots_in) {
    const auto best =
        std::max_element(by_camera.begin(), by_camera.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    const std::size_t c = best->first;
    state.ref_T_sheet[f] = block_of(camera_T_ref[c]->inverse() * initial[c].camera_T_sheet.at(f));
    frame_used[f] = true;
  }
  if (options.table_frame &&
      (*options.table_frame >= frame_count || !frame_used[*options.table_frame]))
    throw CalibrationFailure("the table frame " +
                             (*options.table_frame < frame_count
                                  ? problem.frame_names[*options.table_frame]
                                  : std::to_string(*options.table_frame)) +
                             ": no camera sees enough of the sheet in it");

  std::vector<BaDot> dots;
  for (const ViewDots& v : views)
    for (std::size_t i = 0; i < v.points_m.size(); ++i)
      dots.push_back({v.camera, v.frame, v.points_m[i], v.pixels_px[i], v.marker_of_dot[i]});

  detail::BaOptions ba;
  ba.fix_intrinsics = options.known_intrinsics.has_value();
  ba.fixed_distortion = options.fixed_distortion;
  ba.huber_px = options.huber_px;
  ba.max_iterations = options.max_iterations;
  // The first pass only has to find the outliers.
  ba.max_iterations = std::min(options.max_iterations, 30);
  detail::BaSummary summary = detail::run_bundle_adjustment(dots, state, ba);
  ba.max_iterations = options.max_iterations;
  if (!summary.usable) throw CalibrationFailure("the bundle adjustment failed: " + summary.message);
  int iterations = summary.iterations;

  // Outliers: dots that still miss.
  const auto residual = [&](const BaDot& d) {
    return (detail::project_dot(state.intrinsics[d.camera], state.camera_T_ref[d.camera],
                                state.ref_T_sheet[d.frame], d.point_sheet_m) -
            d.pixel_px)
        .norm();
  };
  std::vector<BaDot> inliers;
  for (const BaDot& d : dots) {
    if (residual(d) <= options.outlier_px) {
      inliers.push_back(d);
    } else {
      ++rejected[d.camera];
    }
  }
  ba.covariance = options.covariance;
  summary = detail::run_bundle_adjustment(inliers, state, ba);
  if (!summary.usable) throw CalibrationFailure("the bundle adjustment failed: " + summary.message);
  iterations += summary.iterations;

  // The world frame.
  Pose3 world_T_ref = Pose3::Identity();
  std::string world_text, world_name;
  if (options.table_frame) {
    world_T_ref = table_T_sheet_flat(problem.sheet_width_mm, problem.sheet_height_mm) *
                  pose_of(state.ref_T_sheet[*options.table_frame]).inverse();
    world_name = "table (frame " + problem.frame_names[*options.table_frame] + ")";
    world_text = std::string(geometry::kDefaultWorldFrame);
  } else {
    world_name = "camera " + problem.camera_ids[0];
    world_text =
        "camera " + problem.camera_ids[0] + "'s frame (x right, y down, z forward), metres";
  }
  std::vector<geometry::PinholeCamera> cameras;
  for (std::size_t c = 0; c < camera_count; ++c) {
    const Pose3 world_T_camera = world_T_ref * pose_of(state.camera_T_ref[c]).inverse();
    cameras.emplace_back(problem.camera_ids[c],
                         intrinsics_of(state.intrinsics[c], size[c].first, size[c].second),
                         world_T_camera, options.frame_rate_hz);
  }
  CalibrationResult result{geometry::CameraRig(std::move(cameras), std::nullopt, world_text),
                           world_name,
                           {},
                           {},
                           {},
                           0.0,
                           0};
  for (std::size_t f = 0; f < frame_count; ++f)
    result.world_T_sheet.push_back(
        frame_used[f] ? std::optional<Pose3>(world_T_ref * pose_of(state.ref_T_sheet[f]))
                      : std::nullopt);
  result.iterations = iterations;

  // Residuals per camera, and per view and marker for the flatness check.
  double total_sq = 0;
  std::vector<double> sq(camera_count, 0.0);
  std::vector<CameraReport> reports(camera_count);
  std::map<std::pair<std::size_t, std::size_t>, std::map<int, std::pair<Eigen::Vector2d, int>>>
      marker_means;  // (camera, frame) -> marker -> (sum, count)
  std::vector<std::map<std::size_t, int>> view_dots(camera_count);
  for (const BaDot& d : inliers) {
    const Eigen::Vector2d r =
        detail::project_dot(state.intrinsics[d.camera], state.camera_T_ref[d.camera],
                            state.ref_T_sheet[d.frame], d.point_sheet_m) -
        d.pixel_px;
    CameraReport& rep = reports[d.camera];
    sq[d.camera] += r.squaredNorm();
    total_sq += r.squaredNorm();
    rep.reprojection_max_px = std::max(rep.reprojection_max_px, r.norm());
    ++rep.dots;
    rep.dot_pixels_px.push_back(d.pixel_px);
    ++view_dots[d.camera][d.frame];
    auto& mean = marker_means[{d.camera, d.frame}][d.marker_id];
    if (mean.second == 0) mean.first.setZero();
    mean.first += r;
    ++mean.second;
  }
  result.reprojection_rms_px =
      std::sqrt(total_sq / static_cast<double>(std::max<std::size_t>(1, inliers.size())));
  const double cameras_d = static_cast<double>(camera_count);
  const double dof =
      2.0 * static_cast<double>(inliers.size()) - (ba.fix_intrinsics ? 0.0 : 9.0 * cameras_d) -
      6.0 * (cameras_d - 1) -
      6.0 * static_cast<double>(std::count(frame_used.begin(), frame_used.end(), true));
  const double variance = dof > 0 ? total_sq / dof : 0.0;

  std::set<std::string> unflat_frames;
  for (std::size_t c = 0; c < camera_count; ++c) {
    CameraReport& rep = reports[c];
    rep.camera_id = problem.camera_ids[c];
    rep.width_px = size[c].first;
    rep.height_px = size[c].second;
    rep.views = static_cast<int>(view_dots[c].size());
    rep.outlier_dots = rejected[c];
    rep.reprojection_rms_px = rep.dots > 0 ? std::sqrt(sq[c] / rep.dots) : 0.0;
    rep.max_tilt_between_views_deg = tilt_deg[c];
    rep.coverage = coverage_share(rep.dot_pixels_px, rep.width_px, rep.height_px);
    if (summary.covariance) {
      const auto& ck = summary.covariance->intrinsics[c];
      ParameterDeviations& dev = rep.deviations;
      double* fields[9] = {&dev.fx_px, &dev.fy_px, &dev.cx_px, &dev.cy_px, &dev.k1,
                           &dev.k2,    &dev.p1,    &dev.p2,    &dev.k3};
      for (int i = 0; i < 9; ++i)
        *fields[i] = std::sqrt(std::max(0.0, ck(i, i) * variance));
      // The centre C = -R^T t of camera_T_ref, by central differences of the six parameters.
      const auto& cp = summary.covariance->camera_T_ref[c];
      Eigen::Matrix<double, 3, 6> j;
      for (int i = 0; i < 6; ++i) {
        PoseBlock plus = state.camera_T_ref[c], minus = state.camera_T_ref[c];
        constexpr double kStep = 1e-7;
        plus[static_cast<std::size_t>(i)] += kStep;
        minus[static_cast<std::size_t>(i)] -= kStep;
        j.col(i) =
            (pose_of(plus).inverse().translation() - pose_of(minus).inverse().translation()) /
            (2 * kStep);
      }
      const Eigen::Matrix3d cov_c = world_T_ref.linear() * j * cp * j.transpose() *
                                    world_T_ref.linear().transpose() * variance;
      for (int i = 0; i < 3; ++i) {
        dev.position_mm[i] = std::sqrt(std::max(0.0, cov_c(i, i))) * 1e3;
        dev.rotation_deg[i] =
            std::sqrt(std::max(0.0, cp(i, i) * variance)) * 180.0 / std::numbers::pi;
      }
    }
    if (!options.known_intrinsics) {
      if (rep.views < kFewViews)
        rep.warnings.push_back("few views (" + std::to_string(rep.views) +
                               "): intrinsics poorly constrained; show the sheet in at least " +
                               std::to_string(kFewViews) + " poses");
      if (tilt_deg[c] < kLowTiltDeg)
        rep.warnings.push_back("little tilt between views (at most " + fixed(tilt_deg[c], 1) +
                               " degrees): focal length poorly constrained; tilt the sheet more");
      const std::string gaps = corner_gaps(rep.dot_pixels_px, rep.width_px, rep.height_px);
      if (!gaps.empty())
        rep.warnings.push_back("image corners never covered (" + gaps +
                               "): distortion poorly constrained there");
    }
    if (rep.reprojection_rms_px > 0.5)
      rep.warnings.push_back("reprojection RMS " + fixed(rep.reprojection_rms_px, 2) +
                             " px: the lens model or the sheet's flatness does not fit");
  }
  // A sheet that is not flat leaves a pattern: the mean residual of each marker's dots stays
  // away from zero, well beyond what the noise of a mean allows.
  for (const auto& [key, means] : marker_means) {
    const auto [c, f] = key;
    double mean_sq = 0, n = 0;
    for (const auto& [id, sum_count] : means) {
      mean_sq += (sum_count.first / sum_count.second).squaredNorm();
      ++n;
    }
    const double marker_rms = std::sqrt(mean_sq / std::max(1.0, n));
    const double per_dot = reports[c].reprojection_rms_px;
    const double dots_per_marker = static_cast<double>(view_dots[c][f]) / std::max(1.0, n);
    if (n >= 4 && marker_rms > 0.25 && marker_rms > 4.0 * per_dot / std::sqrt(dots_per_marker)) {
      reports[c].warnings.push_back("frame " + problem.frame_names[f] +
                                    ": residuals follow a pattern over the sheet (marker means " +
                                    fixed(marker_rms, 2) + " px RMS): the sheet may not be flat");
      unflat_frames.insert(problem.frame_names[f]);
    }
  }
  if (!unflat_frames.empty())
    result.warnings.push_back("the sheet may not have been flat in " +
                              std::to_string(unflat_frames.size()) +
                              " frame(s): " + join({unflat_frames.begin(), unflat_frames.end()}));
  if (options.covariance && !summary.covariance)
    result.warnings.push_back(
        "no standard deviations: the covariance could not be computed (rank deficient)");
  result.cameras = std::move(reports);
  return result;
}

}  // namespace papertrack::calibration
