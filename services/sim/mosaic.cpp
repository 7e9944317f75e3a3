#include "mosaic.hpp"

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "papertrack/vision/overlay.hpp"
#include "render_sequence.hpp"

namespace papertrack::sim_tool {

MosaicSummary render_mosaic(const MosaicJob& job) {
  MosaicSummary summary;
  const markers::SheetLayout layout = load_layout(job.layout);
  std::string rig_source;
  const geometry::CameraRig rig = load_rig(job.rig, rig_source);
  sim::ScenarioOptions scenario_options;
  scenario_options.paper_width_mm = layout.spec().width_mm;
  scenario_options.paper_height_mm = layout.spec().height_mm;
  scenario_options.with_hands = job.hands;
  if (rig.workspace()) scenario_options.workspace = *rig.workspace();
  const auto scenario = sim::make_scenario(job.scenario, job.seed, scenario_options);
  summary.time_s = job.time_s.value_or(0.5 * scenario->duration_s());
  const sim::WorldState world = scenario->at(summary.time_s);

  sim::FrameEffects effects = sim::typical_camera_effects();
  if (!job.noise) effects.noise_sigma_grey = 0;  // PNGs of noise-free frames are a third the size
  sim::MeshRenderer renderer(layout);
  vision::MarkerDetector detector;
  std::vector<cv::Mat> views;
  std::vector<std::vector<vision::DetectedMarker>> found;
  std::vector<std::string> labels;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    if (job.camera && rig[c].id() != *job.camera) continue;
    views.push_back(
        renderer.render(world, rig[c], effects, job.seed * 100 + static_cast<std::uint32_t>(c)));
    const cv::Mat& v = views.back();
    std::string label = rig[c].id();
    if (job.detections) {
      const auto markers = detector.detect(vision::view_of(v));
      found.emplace_back(markers.begin(), markers.end());
      summary.markers_found += static_cast<int>(markers.size());
      label += ": " + std::to_string(markers.size()) + " markers";
    }
    labels.push_back(label);
  }
  if (views.empty()) throw std::runtime_error("the rig has no camera '" + *job.camera + "'");

  vision::MosaicOptions options;
  options.columns = job.columns;
  options.scale = job.scale;
  options.labels = labels;
  cv::Mat picture;
  if (job.detections) {
    std::vector<std::span<const vision::DetectedMarker>> spans(found.begin(), found.end());
    picture = vision::detection_mosaic(views, spans, options);
  } else {
    picture = vision::tile_mosaic(views, options);
  }
  if (!job.out.parent_path().empty()) std::filesystem::create_directories(job.out.parent_path());
  if (!cv::imwrite(job.out.string(), picture, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw std::runtime_error(job.out.string() + ": cannot write");
  summary.views = static_cast<int>(views.size());
  summary.width_px = picture.cols;
  summary.height_px = picture.rows;
  summary.bytes = std::filesystem::file_size(job.out);
  return summary;
}

}  // namespace papertrack::sim_tool
