// The rig calibration against the truth (docs/calibration.md, "Measured"): a sequence written by
// `papertrack-sim calibration` in (its rig/ is the truth), the detector on every image, then
// calibration::calibrate_rig and, on the same dots, OpenCV's cv::calibrateCamera per camera and
// cv::stereoCalibrate on every pair of cameras that share views (the anchor).
//
//   build/bench/calibration_accuracy --sequence DIR [--table NAME] [--write-rig DIR]
//                                    [--true-dots NOISE_PX]
//
// --true-dots replaces every detected dot's pixel by its true projection (the sequence's
// poses.json through the true rig) plus Gaussian noise of NOISE_PX per axis: the same views and
// dots without the detector's errors, which separates the solver's and the poses' share of the
// error from the detector's.
//
// Errors per camera: focal lengths (relative), principal point (px), the whole image's
// reprojection through the estimated intrinsics (max over a 33 x 25 pixel grid: the true lens
// undistorts the pixel, the estimated one distorts it back), the camera centre (mm) and the
// orientation (degrees) in the world frame; per pair the relative pose (baseline mm, rotation
// degrees), which is what the OpenCV anchor gives.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <random>

#include "papertrack/calibration/rig_calibration.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/vision/image_io.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;
namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// The whole image through the estimated intrinsics: max and RMS px difference over a grid.
struct ImageError {
  double max_px = 0, rms_px = 0;
};
ImageError image_reprojection_px(const geometry::PinholeCamera& truth,
                                 const geometry::CameraIntrinsics& estimate) {
  const geometry::PinholeCamera est("estimate", estimate, geometry::Pose3::Identity());
  double worst = 0, sum_sq = 0;
  for (int j = 0; j <= 24; ++j)
    for (int i = 0; i <= 32; ++i) {
      const Eigen::Vector2d pixel(i * (truth.width_px() - 1) / 32.0,
                                  j * (truth.height_px() - 1) / 24.0);
      const Eigen::Vector2d back = est.distort_and_scale(truth.undistort(pixel));
      worst = std::max(worst, (back - pixel).norm());
      sum_sq += (back - pixel).squaredNorm();
    }
  return {worst, std::sqrt(sum_sq / (25 * 33))};
}

// The whole image through the estimated camera, pose included: each grid pixel's true ray meets
// the table (or, looking above it, a point 1 m out), and the estimated camera projects that point.
// A principal point traded against the camera's rotation costs nothing here, as in tracking.
ImageError world_reprojection_px(const geometry::PinholeCamera& truth,
                                 const geometry::PinholeCamera& estimate) {
  double worst = 0, sum_sq = 0;
  for (int j = 0; j <= 24; ++j)
    for (int i = 0; i <= 32; ++i) {
      const Eigen::Vector2d pixel(i * (truth.width_px() - 1) / 32.0,
                                  j * (truth.height_px() - 1) / 24.0);
      const geometry::Ray3 ray = truth.back_project(pixel);
      const double s = ray.direction.z() < -1e-3 ? -ray.origin.z() / ray.direction.z() : 1.0;
      const auto back = estimate.project(ray.at(s));
      const double e = back ? (*back - pixel).norm() : 1e9;
      worst = std::max(worst, e);
      sum_sq += e * e;
    }
  return {worst, std::sqrt(sum_sq / (25 * 33))};
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / kPi;
}

geometry::CameraIntrinsics intrinsics_of(const cv::Mat& k, const cv::Mat& dist, int w, int h) {
  geometry::CameraIntrinsics out;
  out.fx = k.at<double>(0, 0), out.fy = k.at<double>(1, 1);
  out.cx = k.at<double>(0, 2), out.cy = k.at<double>(1, 2);
  out.distortion = {dist.at<double>(0), dist.at<double>(1), dist.at<double>(2), dist.at<double>(3),
                    dist.at<double>(4)};
  out.width_px = w, out.height_px = h;
  return out;
}

struct CvView {
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::map<std::pair<int, int>, std::size_t> index;  // (marker, dot key) -> position
};

CvView cv_view(const calibration::SheetView& view) {
  CvView out;
  for (const auto& m : view.markers)
    for (const auto& d : m.dots) {
      out.index[{m.marker_id, estimation::dot_key(d.bar, d.index)}] = out.object.size();
      out.object.emplace_back(static_cast<float>(d.paper_mm.x() * 1e-3),
                              static_cast<float>(d.paper_mm.y() * 1e-3), 0.0f);
      out.image.emplace_back(static_cast<float>(d.pixel_px.x()),
                             static_cast<float>(d.pixel_px.y()));
    }
  return out;
}

int run(const cli::Args& args) {
  const fs::path sequence = args.required("--sequence");
  const geometry::CameraRig truth = geometry::load_rig(sequence / "rig");
  const markers::SheetLayout layout = markers::SheetLayout::read_file(sequence / "layout.json");
  std::vector<std::string> ids;
  for (const auto& c : truth.cameras())
    ids.push_back(c.id());

  // Frames: the stems in the first camera's folder.
  std::vector<std::string> stems;
  for (const auto& e : fs::directory_iterator(sequence / ids[0]))
    stems.push_back(e.path().stem().string());
  std::sort(stems.begin(), stems.end());

  calibration::CalibrationProblem problem;
  problem.camera_ids = ids;
  problem.sheet_width_mm = layout.spec().width_mm;
  problem.sheet_height_mm = layout.spec().height_mm;
  vision::MarkerDetector detector;
  const auto detect_start = std::chrono::steady_clock::now();
  for (std::size_t f = 0; f < stems.size(); ++f) {
    problem.frame_names.push_back(stems[f]);
    for (std::size_t c = 0; c < ids.size(); ++c) {
      const auto image =
          vision::read_grey_image((sequence / ids[c] / (stems[f] + ".png")).string());
      if (!image.ok()) throw std::runtime_error(image.error);
      const auto found = detector.detect(vision::view_of(image.image));
      calibration::SheetView view{
          c, f, image.image.cols, image.image.rows,
          estimation::make_observations(layout, estimation::pixels_from_detections(c, found))};
      if (!view.markers.empty()) problem.views.push_back(std::move(view));
    }
  }
  const double detect_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - detect_start).count();
  if (args.has("--true-dots")) {
    const double noise_px = args.number("--true-dots", 0.0, 0.0, 10.0);
    const nlohmann::json poses = nlohmann::json::parse(std::ifstream(sequence / "poses.json"));
    std::map<std::string, geometry::Pose3> world_T_sheet;
    for (const auto& frame : poses.at("frames")) {
      Eigen::Matrix4d m;
      for (int i = 0; i < 16; ++i)
        m(i / 4, i % 4) = frame.at("world_T_sheet")[static_cast<std::size_t>(i)].get<double>();
      world_T_sheet[frame.at("name").get<std::string>()] = geometry::Pose3(m);
    }
    std::mt19937 rng(1);
    std::normal_distribution<double> gauss(0.0, noise_px);
    for (auto& view : problem.views)
      for (auto& marker : view.markers)
        for (auto& dot : marker.dots) {
          const Eigen::Vector3d p =
              world_T_sheet.at(stems[view.frame_index]) *
              Eigen::Vector3d(dot.paper_mm.x() * 1e-3, dot.paper_mm.y() * 1e-3, 0.0);
          dot.pixel_px =
              *truth[view.camera_index].project(p) + Eigen::Vector2d(gauss(rng), gauss(rng));
        }
  }

  calibration::CalibrationOptions options;
  const std::string table = args.value("--table").value_or("000000");
  const auto it = std::find(stems.begin(), stems.end(), table);
  if (it == stems.end()) throw std::runtime_error("no table frame " + table);
  options.table_frame = static_cast<std::size_t>(it - stems.begin());
  const auto solve_start = std::chrono::steady_clock::now();
  const auto result = calibration::calibrate_rig(problem, options);
  const double solve_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
  if (const auto out = args.value("--write-rig")) geometry::save_rig(result.rig, *out);

  // The anchor: OpenCV on the same dots (all dots the detector gave, as a user would feed it).
  std::vector<std::map<std::size_t, CvView>> views_of(ids.size());  // camera -> frame -> view
  for (const auto& v : problem.views)
    views_of[v.camera_index][v.frame_index] = cv_view(v);
  std::vector<cv::Mat> cv_k(ids.size()), cv_dist(ids.size());
  std::vector<double> cv_rms(ids.size());
  double cv_single_s = 0;
  for (std::size_t c = 0; c < ids.size(); ++c) {
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    for (const auto& [f, v] : views_of[c])
      if (v.object.size() >= 20) {
        object.push_back(v.object);
        image.push_back(v.image);
      }
    std::vector<cv::Mat> rvecs, tvecs;
    const auto t0 = std::chrono::steady_clock::now();
    cv_rms[c] =
        cv::calibrateCamera(object, image, cv::Size(truth[c].width_px(), truth[c].height_px()),
                            cv_k[c], cv_dist[c], rvecs, tvecs);
    cv_single_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  std::printf(
      "sequence %s: %zu cameras, %zu frames; detection %.1f s, calibrate_rig %.1f s, "
      "cv::calibrateCamera x %zu %.1f s\n\n",
      sequence.string().c_str(), ids.size(), stems.size(), detect_s, solve_s, ids.size(),
      cv_single_s);
  std::printf(
      "| camera | method | views | RMS px | fx err %% | fy err %% | pp err px | intrinsics: image "
      "max (RMS) px | with pose: image max (RMS) px | position err mm | orientation err deg |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  double worst[6] = {0, 0, 0, 0, 0, 0};
  double worst_world = 0;
  for (std::size_t c = 0; c < ids.size(); ++c) {
    const auto& t = truth[c];
    const auto& k = result.rig[c].intrinsics();
    const double fx = 100 * std::abs(k.fx / t.intrinsics().fx - 1);
    const double fy = 100 * std::abs(k.fy / t.intrinsics().fy - 1);
    const double pp = std::hypot(k.cx - t.intrinsics().cx, k.cy - t.intrinsics().cy);
    const ImageError img = image_reprojection_px(t, k);
    const ImageError world = world_reprojection_px(t, result.rig[c]);
    const double pos = (result.rig[c].position_world() - t.position_world()).norm() * 1e3;
    const double rot =
        angle_deg(result.rig[c].world_T_camera().linear(), t.world_T_camera().linear());
    const double values[6] = {
        std::max(fx, fy), pp, img.max_px, pos, rot, result.cameras[c].reprojection_rms_px};
    for (int i = 0; i < 6; ++i)
      worst[i] = std::max(worst[i], values[i]);
    std::printf(
        "| %s | ours | %d | %.3f | %.4f | %.4f | %.3f | %.3f (%.3f) | %.3f (%.3f) | %.3f | %.4f "
        "|\n",
        ids[c].c_str(), result.cameras[c].views, result.cameras[c].reprojection_rms_px, fx, fy, pp,
        img.max_px, img.rms_px, world.max_px, world.rms_px, pos, rot);
    worst_world = std::max(worst_world, world.max_px);
    const auto ck = intrinsics_of(cv_k[c], cv_dist[c], t.width_px(), t.height_px());
    const ImageError cv_img = image_reprojection_px(t, ck);
    std::printf(
        "| %s | cv::calibrateCamera | %zu | %.3f | %.4f | %.4f | %.3f | %.3f (%.3f) | | | |\n",
        ids[c].c_str(), views_of[c].size(), cv_rms[c],
        100 * std::abs(ck.fx / t.intrinsics().fx - 1),
        100 * std::abs(ck.fy / t.intrinsics().fy - 1),
        std::hypot(ck.cx - t.intrinsics().cx, ck.cy - t.intrinsics().cy), cv_img.max_px,
        cv_img.rms_px);
  }
  std::printf(
      "\nworst over the cameras (ours): focal %.4f %%, principal point %.3f px, image "
      "reprojection %.3f px, position %.3f mm, orientation %.4f deg, RMS %.3f px\n",
      worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);

  // Pairs: relative pose b_T_a, ours against cv::stereoCalibrate (intrinsics fixed at its own
  // calibrateCamera results, as its documentation recommends) on the dots both cameras saw.
  std::printf(
      "\n| pair | shared views | ours: baseline err mm | ours: rotation err deg | "
      "cv::stereoCalibrate: baseline err mm | rotation err deg | RMS px |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  double cv_stereo_s = 0;
  for (std::size_t a = 0; a < ids.size(); ++a)
    for (std::size_t b = a + 1; b < ids.size(); ++b) {
      std::vector<std::vector<cv::Point3f>> object;
      std::vector<std::vector<cv::Point2f>> image_a, image_b;
      for (const auto& [f, va] : views_of[a]) {
        const auto vb = views_of[b].find(f);
        if (vb == views_of[b].end()) continue;
        std::vector<cv::Point3f> o;
        std::vector<cv::Point2f> ia, ib;
        for (const auto& [key, i] : va.index) {
          const auto j = vb->second.index.find(key);
          if (j == vb->second.index.end()) continue;
          o.push_back(va.object[i]);
          ia.push_back(va.image[i]);
          ib.push_back(vb->second.image[j->second]);
        }
        if (o.size() < 20) continue;
        object.push_back(o);
        image_a.push_back(ia);
        image_b.push_back(ib);
      }
      if (object.size() < 2) continue;
      cv::Mat ka = cv_k[a].clone(), da = cv_dist[a].clone(), kb = cv_k[b].clone(),
              db = cv_dist[b].clone(), r, t, e, fm;
      const auto t0 = std::chrono::steady_clock::now();
      const double rms = cv::stereoCalibrate(object, image_a, image_b, ka, da, kb, db,
                                             cv::Size(truth[a].width_px(), truth[a].height_px()), r,
                                             t, e, fm, cv::CALIB_FIX_INTRINSIC);
      cv_stereo_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const geometry::Pose3 true_b_T_a = truth[b].camera_T_world() * truth[a].world_T_camera();
      const geometry::Pose3 our_b_T_a =
          result.rig[b].camera_T_world() * result.rig[a].world_T_camera();
      Eigen::Matrix3d cv_r;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          cv_r(i, j) = r.at<double>(i, j);
      const Eigen::Vector3d cv_t(t.at<double>(0), t.at<double>(1), t.at<double>(2));
      std::printf("| %s-%s | %zu | %.3f | %.4f | %.3f | %.4f | %.3f |\n", ids[a].c_str(),
                  ids[b].c_str(), object.size(),
                  (our_b_T_a.translation() - true_b_T_a.translation()).norm() * 1e3,
                  angle_deg(our_b_T_a.linear(), true_b_T_a.linear()),
                  (cv_t - true_b_T_a.translation()).norm() * 1e3,
                  angle_deg(cv_r, true_b_T_a.linear()), rms);
    }
  std::printf("\ncv::stereoCalibrate over the pairs: %.1f s\n", cv_stereo_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("calibration_accuracy", [&] {
    const cli::Args args(argc, argv, {"--sequence", "--table", "--write-rig", "--true-dots"}, {});
    return run(args);
  });
}
