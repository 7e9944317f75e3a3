// The detector on the synthetic world (issue 3's figures): every scenario, every camera of the
// default rig, rendered by sim::MeshRenderer, scored against sim::compute_ground_truth.
//
//   build/bench/world_detection_accuracy [SEEDS]     (markdown table on stdout)
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/vision/marker_detector.hpp"

namespace {

using namespace papertrack;

struct Score {
  int views = 0, expected = 0, found = 0, wrong = 0, dots = 0;
  double sq = 0, max = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 2;
  const auto layout = markers::SheetLayout::make({});
  const geometry::CameraRig rig = geometry::make_default_rig();
  sim::MeshRenderer renderer(layout);
  vision::MarkerDetector detector;
  sim::FrameEffects effects;
  effects.blur_sigma_px = 0.6;
  effects.noise_sigma_grey = 2.0;
  std::printf("| scenario | camera views | fully visible markers | found | wrong ids | dot error RMS | dot error max |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  Score all;
  for (const std::string& name : sim::scenario_names()) {
    Score s;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto scenario = sim::make_scenario(name, static_cast<std::uint32_t>(seed));
      const double d = scenario->duration_s();
      for (const double t : d > 0 ? std::vector<double>{0.0, 0.5 * d, d} : std::vector<double>{0.0}) {
        const sim::WorldState world = scenario->at(t);
        const sim::FrameTruth truth = sim::compute_ground_truth(world, layout, rig.cameras());
        for (std::size_t c = 0; c < rig.size(); ++c) {
          const cv::Mat image = renderer.render(world, rig[c], effects, static_cast<std::uint32_t>(seed * 100 + c));
          const auto found = detector.detect({image.data, image.cols, image.rows, static_cast<std::ptrdiff_t>(image.step)});
          const sim::CameraTruth& cam = truth.cameras[c];
          ++s.views;
          std::map<int, std::size_t> index_of;  // marker id -> truth index
          for (std::size_t k = 0; k < truth.markers.size(); ++k) {
            index_of[truth.markers[k].marker_id] = k;
            s.expected += cam.markers[k].fully_visible;
          }
          for (const auto& m : found) {
            const auto it = index_of.find(m.id);
            if (it == index_of.end()) {
              ++s.wrong;
              continue;
            }
            const sim::MarkerTruth& mt = truth.markers[it->second];
            const Eigen::Vector2d centre = cam.points[mt.first_point].pixel_px;
            if (std::hypot(centre.x() - m.center_px.x, centre.y() - m.center_px.y) > 5.0) {
              ++s.wrong;  // an id read where that marker is not
              continue;
            }
            if (!cam.markers[it->second].fully_visible) continue;
            ++s.found;
            for (const auto& dot : m.dots())
              for (std::size_t p = mt.first_point; p < mt.first_point + mt.point_count; ++p) {
                const sim::TruthPoint& tp = truth.points[p];
                if (tp.kind != sim::TruthPointKind::kDot || tp.bar != dot.bar || tp.index != dot.index) continue;
                const double e = std::hypot(cam.points[p].pixel_px.x() - dot.center_px.x,
                                            cam.points[p].pixel_px.y() - dot.center_px.y);
                s.sq += e * e;
                s.max = std::max(s.max, e);
                ++s.dots;
              }
          }
        }
      }
    }
    std::printf("| %s | %d | %d | %d (%.1f %%) | %d | %.3f px | %.3f px |\n", name.c_str(), s.views,
                s.expected, s.found, s.expected ? 100.0 * s.found / s.expected : 0.0, s.wrong,
                s.dots ? std::sqrt(s.sq / s.dots) : 0.0, s.max);
    all.views += s.views, all.expected += s.expected, all.found += s.found, all.wrong += s.wrong;
    all.dots += s.dots, all.sq += s.sq, all.max = std::max(all.max, s.max);
  }
  std::printf("| all | %d | %d | %d (%.1f %%) | %d | %.3f px | %.3f px |\n", all.views, all.expected,
              all.found, all.expected ? 100.0 * all.found / all.expected : 0.0, all.wrong,
              all.dots ? std::sqrt(all.sq / all.dots) : 0.0, all.max);
}
