// The detector against the viewing angle (issue 10: a sheet hanging from a robot hand is seen by
// the ceiling cameras at 50 degrees and more from its normal). A measured harness (not a
// benchmark) whose table is docs/accuracy.md's "Markers seen obliquely".
//
//   build/bench/view_angle_accuracy [--frames N] [--bend-radius-mm R] [--pickup-seeds N]
//                                   [--details]
//
// Frames: the standard sheet (flat, or bent about generators to radius R), rendered by
// sim::MeshRenderer for one camera with the default rig's intrinsics, placed so that the line of
// sight to the sheet's centre makes a nominal angle of 0..75 degrees with the sheet's normal, at
// the distance where a marker seen face-on would be 55-70 px tall (the default rig's range),
// from a random azimuth, the sheet turned at random, every fourth frame the back face; optics
// (Gaussian sigma 0.6 px) and sensor noise (sigma 2 grey) as world_detection_accuracy. Truth:
// sim::compute_ground_truth. Each marker is scored in the bin of its own centre's view angle;
// expected are the fully visible markers (every point in view on one face, within 75 degrees),
// of which the readable ones (one-unit gaps >= 2 px, docs/sim.md) are counted on the side. A
// detection is a false id when its id is not on the sheet or lies more than 5 px from that
// marker's true centre; it is counted in the bin of the nearest true marker.
//
// --pickup-seeds N scores the frames docs/pickup.md describes instead: the pick-up's sheet
// hanging from the robot's hand (trials::run_pickup_trial, oracle, seeds 1..N) up to 1 s into the
// hold, rendered for the five cameras of the default rig with sim::typical_camera_effects().
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/robot/task_state.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/sheet_shapes.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/trials/pickup_trial.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: view_angle_accuracy [--frames N] [--bend-radius-mm R] [--pickup-seeds N] [--details]\n"
    "The detector against the angle between the line of sight and each marker's normal, on\n"
    "rendered frames of the standard sheet; a markdown table on stdout (docs/accuracy.md).\n"
    "  --frames N          frames per nominal angle 0, 15, 30, 45, 55, 60, 65, 70, 75 (default 8)\n"
    "  --bend-radius-mm R  bend the sheet about generators to radius R mm (default: flat)\n"
    "  --pickup-seeds N    instead: the pick-up's hanging sheet, oracle trials of seeds 1..N\n"
    "                      1 s into the hold, the five cameras of the default rig\n"
    "  --rig DIR           with --pickup-seeds: this calibration folder's cameras instead\n"
    "  --details           on stderr: every false id and the detector's rejection counts\n";

constexpr double kPi = 3.14159265358979323846;
constexpr std::array<double, 9> kNominalAnglesDeg{0, 15, 30, 45, 55, 60, 65, 70, 75};
// Bins of the markers' own view angles, degrees: [edge k, edge k + 1).
constexpr std::array<double, 9> kBinEdgesDeg{0, 20, 40, 50, 55, 60, 65, 70, 75};

struct Bin {
  int fully_visible = 0, readable = 0, found = 0, found_readable = 0, false_ids = 0;
};

int bin_of(double angle_deg) {
  for (std::size_t k = 0; k + 1 < kBinEdgesDeg.size(); ++k)
    if (angle_deg < kBinEdgesDeg[k + 1]) return static_cast<int>(k);
  return static_cast<int>(kBinEdgesDeg.size()) - 2;
}

double percent(int n, int of) {
  return of ? 100.0 * n / of : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("view_angle_accuracy", [&] {
    const cli::Args args(argc, argv, {"--frames", "--bend-radius-mm", "--pickup-seeds", "--rig"},
                         {"--details"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    if (!args.positional().empty())
      throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
    const int frames = args.integer("--frames", 8, 1, 1000);
    const int pickup_seeds = args.integer("--pickup-seeds", 0, 0, 100);
    const double bend_radius_mm = args.number("--bend-radius-mm", 0.0, 0.0, 1e6);
    if (bend_radius_mm > 0 && bend_radius_mm < 50)
      throw cli::UsageError("--bend-radius-mm must be 0 (flat) or at least 50");
    const bool details = args.has("--details");
    const auto layout = markers::SheetLayout::make({});
    const double w = layout.spec().width_mm, h = layout.spec().height_mm;
    const geometry::CameraIntrinsics intrinsics = geometry::make_default_rig()[0].intrinsics();
    const double marker_height_mm = layout.markers().front().height_mm;
    sim::MeshRenderer renderer(layout);
    vision::MarkerDetector detector;
    sim::FrameEffects effects;
    effects.blur_sigma_px = 0.6;
    effects.noise_sigma_grey = 2.0;
    std::vector<Bin> bins(kBinEdgesDeg.size() - 1);
    vision::DetectionStats rejected;
    // Scores one camera's frame of a world against its truth into the bins.
    auto score_view = [&](const cv::Mat& image, const sim::FrameTruth& truth, std::size_t c,
                          int frame_index) {
      const auto found = detector.detect(vision::view_of(image));
      rejected += detector.last_stats();
      const sim::CameraTruth& cam = truth.cameras[c];
      auto angle_deg = [&](std::size_t k) {
        return cam.points[truth.markers[k].first_point].view_angle_rad * 180 / kPi;
      };
      auto centre_px = [&](std::size_t k) {
        return cam.points[truth.markers[k].first_point].pixel_px;
      };
      std::vector<bool> seen(truth.markers.size(), false);
      for (std::size_t k = 0; k < truth.markers.size(); ++k) {
        if (!cam.markers[k].fully_visible) continue;
        Bin& bin = bins[bin_of(angle_deg(k))];
        ++bin.fully_visible;
        bin.readable += cam.markers[k].readable;
      }
      for (const auto& m : found) {
        std::size_t nearest = 0;
        double best = 1e18;
        for (std::size_t k = 0; k < truth.markers.size(); ++k)
          if (const double d =
                  std::hypot(centre_px(k).x() - m.center_px.x, centre_px(k).y() - m.center_px.y);
              d < best)
            best = d, nearest = k;
        if (truth.markers[nearest].marker_id != m.id || best > 5.0) {
          ++bins[bin_of(angle_deg(nearest))].false_ids;
          if (details)
            std::fprintf(
                stderr,
                "frame %d: false id %d at %.1f %.1f; nearest marker %d %.1f px, %.1f "
                "deg, bend %.1f deg, fully visible %d, readable %d\n",
                frame_index, m.id, m.center_px.x, m.center_px.y, truth.markers[nearest].marker_id,
                best, angle_deg(nearest), cam.markers[nearest].bend_rad * 180 / kPi,
                int(cam.markers[nearest].fully_visible), int(cam.markers[nearest].readable));
          continue;
        }
        if (!cam.markers[nearest].fully_visible || seen[nearest]) continue;
        seen[nearest] = true;
        Bin& bin = bins[bin_of(angle_deg(nearest))];
        ++bin.found;
        bin.found_readable += cam.markers[nearest].readable;
      }
    };
    int frame_index = 0;
    // The pick-up's hanging sheet: the oracle trial of each seed (the robot's physics; the
    // controller fed the true sheet) observed 1 s into the hold, seen by the rig (--rig).
    const geometry::CameraRig rig = geometry::load_rig_or_default(args.value("--rig"));
    for (int seed = 1; seed <= pickup_seeds; ++seed) {
      trials::TrialOptions options;
      options.seed = static_cast<std::uint32_t>(seed);
      options.source = trials::SheetSource::kOracle;
      std::optional<double> hold_start_s;
      std::optional<sim::WorldState> held;
      // The latest moment of the hold up to 1 s into it (the judge may end the trial sooner).
      options.observe = [&](const trials::TrialOptions::Moment& m) {
        if (robot::path_string(m.controller.state()).find("pickup/attempt/hold") ==
            std::string::npos)
          return;
        const double now_s = m.world.time_s();
        if (!hold_start_s) hold_start_s = now_s;
        if (now_s <= *hold_start_s + 1.0) held = m.world.world_state();
      };
      const trials::TrialResult result = trials::run_pickup_trial(options, rig, layout);
      if (!held) {
        std::fprintf(stderr, "seed %d: no hold (%s)\n", seed, result.cause.c_str());
        continue;
      }
      const sim::FrameTruth truth = sim::compute_ground_truth(*held, layout, rig.cameras());
      for (std::size_t c = 0; c < rig.size(); ++c, ++frame_index) {
        const cv::Mat image =
            renderer.render(*held, rig[c], sim::typical_camera_effects(),
                            sim::synthetic_frame_seed(options.seed, rig[c].id(), 0));
        score_view(image, truth, c, frame_index);
      }
    }
    for (const double nominal_deg : kNominalAnglesDeg) {
      if (pickup_seeds > 0) break;
      for (int i = 0; i < frames; ++i, ++frame_index) {
        std::mt19937 rng(5000u + static_cast<std::uint32_t>(frame_index));
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const markers::Face face = i % 4 == 3 ? markers::Face::kBack : markers::Face::kFront;
        const sim::SheetPlacement placement =
            sim::table_placement(w, h, 0.0, 0.0, 2 * kPi * unit(rng), face);
        sim::WorldState world;
        if (bend_radius_mm > 0) {
          sim::GeneratorBend bend;
          bend.origin_mm = {0.5 * w, 0.5 * h};
          bend.across_angle_rad = unit(rng) < 0.5 ? 0.0 : 0.5 * kPi;
          const double sign = unit(rng) < 0.5 ? 1.0 : -1.0;
          bend.profile = sim::BendProfile({{-(w + h), w + h, sign / bend_radius_mm}});
          world.sheet = sim::bent_mesh(w, h, 43, 60, placement, bend);
        } else {
          world.sheet = sim::flat_mesh(w, h, 2, 2, placement);
        }
        // The camera on a cone of the nominal angle about the sheet's up normal at its centre.
        const Eigen::Vector3d centre = world.sheet.point_m(0.5 * w, 0.5 * h);
        const double height_px = 55 + 15 * unit(rng);
        const double distance_m = 1e-3 * marker_height_mm * intrinsics.fy / height_px;
        const double theta = nominal_deg * kPi / 180, azimuth = 2 * kPi * unit(rng);
        const Eigen::Vector3d position =
            centre + distance_m * Eigen::Vector3d(std::sin(theta) * std::cos(azimuth),
                                                  std::sin(theta) * std::sin(azimuth),
                                                  std::cos(theta));
        // Image "up" at random about the line of sight.
        const double roll = 2 * kPi * unit(rng);
        const Eigen::Vector3d sight = (centre - position).normalized();
        Eigen::Vector3d any =
            std::abs(sight.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
        const Eigen::Vector3d a = sight.cross(any).normalized(), b = sight.cross(a);
        const Eigen::Vector3d up = std::cos(roll) * a + std::sin(roll) * b;
        const geometry::PinholeCamera camera("view", intrinsics,
                                             geometry::look_at(position, centre, up));
        const sim::FrameTruth truth =
            sim::compute_ground_truth(world, layout, std::vector<geometry::PinholeCamera>{camera});
        const cv::Mat image =
            renderer.render(world, camera, effects, 11u + static_cast<std::uint32_t>(frame_index));
        score_view(image, truth, 0, frame_index);
      }
    }
    std::printf(
        "| view angle | fully visible | found | found %% | readable | found of readable | false "
        "ids |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
    Bin all;
    for (std::size_t k = 0; k < bins.size(); ++k) {
      const Bin& b = bins[k];
      all.fully_visible += b.fully_visible, all.readable += b.readable, all.found += b.found;
      all.found_readable += b.found_readable, all.false_ids += b.false_ids;
      if (b.fully_visible == 0 && b.false_ids == 0) continue;
      char range[48];
      std::snprintf(range, sizeof range, "%g-%g deg", kBinEdgesDeg[k], kBinEdgesDeg[k + 1]);
      std::printf("| %s | %d | %d | %.1f %% | %d | %.1f %% | %d |\n", range, b.fully_visible,
                  b.found, percent(b.found, b.fully_visible), b.readable,
                  percent(b.found_readable, b.readable), b.false_ids);
    }
    std::printf("| all | %d | %d | %.1f %% | %d | %.1f %% | %d |\n", all.fully_visible, all.found,
                percent(all.found, all.fully_visible), all.readable,
                percent(all.found_readable, all.readable), all.false_ids);
    if (details)
      std::fprintf(stderr,
                   "candidates %d: too_small %d bar_order %d bar_spacing %d bar_shape %d "
                   "marker_size %d low_contrast %d dot_place %d dot_slots %d\n",
                   rejected.candidates, rejected.too_small, rejected.bar_order,
                   rejected.bar_spacing, rejected.bar_shape, rejected.marker_size,
                   rejected.low_contrast, rejected.dot_place, rejected.dot_slots);
    return 0;
  });
}
