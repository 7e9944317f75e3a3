#include "demo_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/robot/task_state.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "papertrack/vision/overlay.hpp"

namespace papertrack::demo {
namespace {

namespace fs = std::filesystem;

/// A camera at `eye` looking at `target`, image top towards world +z (OpenCV axes).
geometry::PinholeCamera view_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                    int width_px, int height_px, double focal_px) {
  const geometry::Pose3 world_T_camera = geometry::look_at(eye, target, Eigen::Vector3d::UnitZ());
  geometry::CameraIntrinsics in;
  in.fx = in.fy = focal_px;
  in.cx = 0.5 * (width_px - 1);
  in.cy = 0.5 * (height_px - 1);
  in.width_px = width_px;
  in.height_px = height_px;
  return geometry::PinholeCamera("view", in, world_T_camera);
}

/// The model's node grid as a sheet mesh (the same regular grid over the paper).
sim::SheetMesh mesh_of(const models::PaperState& state, const markers::SheetLayout& layout) {
  sim::SheetMesh mesh;
  mesh.width_mm = layout.spec().width_mm;
  mesh.height_mm = layout.spec().height_mm;
  mesh.cols = state.surface.cols;
  mesh.rows = state.surface.rows;
  mesh.nodes_m = state.surface.nodes_m;
  return mesh;
}

void write_png(const fs::path& file, const cv::Mat& picture) {
  if (!cv::imwrite(file.string(), picture, {cv::IMWRITE_PNG_COMPRESSION, 6}))
    throw std::runtime_error(file.string() + ": cannot write");
}

/// The model's grid lines projected into `picture` (the camera's image, colour).
void draw_model_grid(cv::Mat& picture, const models::PaperState& model,
                     const geometry::PinholeCamera& camera) {
  const models::SurfaceGrid& grid = model.surface;
  std::vector<std::optional<Eigen::Vector2d>> px(grid.nodes_m.size());
  for (std::size_t i = 0; i < px.size(); ++i)
    px[i] = camera.project(grid.nodes_m[i]);
  const cv::Scalar colour(0, 220, 255);  // yellow: the model, apart from the detections' green
  auto segment = [&](std::size_t a, std::size_t b) {
    if (!px[a] || !px[b]) return;
    cv::line(picture, cv::Point2d(px[a]->x(), px[a]->y()), cv::Point2d(px[b]->x(), px[b]->y()),
             colour, 2, cv::LINE_AA);
  };
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) {
      const auto i = static_cast<std::size_t>(r * grid.cols + c);
      if (c + 1 < grid.cols) segment(i, i + 1);
      if (r + 1 < grid.rows) segment(i, i + static_cast<std::size_t>(grid.cols));
    }
}

/// A state's colour by the part of the task it belongs to.
cv::Scalar state_colour(const std::string& path) {
  static const std::vector<std::pair<std::string, cv::Scalar>> kColours = {
      {"pickup/wait_sheet", {170, 170, 170}},   {"pickup/attempt/bulge", {200, 120, 40}},
      {"pickup/attempt/pinch", {40, 140, 240}}, {"pickup/attempt/handover", {180, 60, 160}},
      {"pickup/attempt/lift", {60, 180, 60}},   {"pickup/attempt/hold", {30, 120, 30}},
      {"pickup/recover", {40, 200, 230}},       {"pickup/abort", {40, 40, 220}},
      {"pickup/succeeded", {0, 160, 0}},        {"pickup/failed", {0, 0, 180}}};
  for (const auto& [prefix, colour] : kColours)
    if (path.rfind(prefix, 0) == 0) return colour;
  return {120, 120, 120};
}

void text(cv::Mat& picture, const std::string& s, cv::Point at, double scale = 0.45,
          cv::Scalar colour = {0, 0, 0}) {
  cv::putText(picture, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

int write_camera_mosaic(const sim::WorldState& world, const geometry::CameraRig& rig,
                        sim::MeshRenderer& renderer, const fs::path& file) {
  vision::MarkerDetector detector;
  std::vector<cv::Mat> views;
  std::vector<std::vector<vision::DetectedMarker>> found;
  std::vector<std::string> labels;
  int total = 0;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    views.push_back(renderer.render(world, rig[c], sim::typical_camera_effects(),
                                    sim::synthetic_frame_seed(1, rig[c].id(), 0)));
    const auto markers = detector.detect(vision::view_of(views.back()));
    found.emplace_back(markers.begin(), markers.end());
    total += static_cast<int>(markers.size());
    labels.push_back(rig[c].id() + ": " + std::to_string(markers.size()) + " markers");
  }
  std::vector<std::span<const vision::DetectedMarker>> spans(found.begin(), found.end());
  vision::MosaicOptions options;
  options.columns = 3;
  options.scale = 0.4;
  options.labels = labels;
  write_png(file, vision::detection_mosaic(views, spans, options));
  return total;
}

void write_model_picture(const sim::WorldState& truth, const models::PaperState& state,
                         const markers::SheetLayout& layout, sim::MeshRenderer& renderer,
                         const std::string& model_name, const fs::path& file) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& n : truth.sheet.nodes_m)
    centre += n;
  centre /= static_cast<double>(std::max<std::size_t>(truth.sheet.nodes_m.size(), 1));
  const geometry::PinholeCamera view =
      view_camera(centre + Eigen::Vector3d(0.15, -0.45, 0.40), centre, 640, 480, 560.0);
  sim::FrameEffects effects;  // clean: no blur, no noise
  sim::WorldState sheet_only = truth;
  sheet_only.hands.clear();  // the hands would hide what is compared
  const cv::Mat truth_view = renderer.render(sheet_only, view, effects, 0);
  sim::WorldState model_world;
  model_world.sheet = mesh_of(state, layout);
  model_world.table_grey = truth.table_grey;
  const cv::Mat model_view = renderer.render(model_world, view, effects, 0);

  // Error map: node (c, r) of the model's grid, 0 (blue) .. max_mm (red).
  const std::vector<double> errors = evaluation::node_errors_mm(state, truth.sheet);
  const double worst = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
  const double max_mm = std::max(1.0, std::ceil(worst));
  cv::Mat levels(state.surface.rows, state.surface.cols, CV_8UC1);
  for (int r = 0; r < levels.rows; ++r)
    for (int c = 0; c < levels.cols; ++c)
      levels.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(
          255.0 * errors[static_cast<std::size_t>(r) * levels.cols + c] / max_mm);
  cv::Mat map;
  // The map in y 30..430, the scale's text below it.
  const double cell = std::min(400.0 / levels.rows, 600.0 / levels.cols);
  cv::resize(levels, map, {}, cell, cell, cv::INTER_NEAREST);
  cv::applyColorMap(map, map, cv::COLORMAP_JET);
  cv::Mat error_tile(480, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  map.copyTo(error_tile(cv::Rect((640 - map.cols) / 2, 30, map.cols, map.rows)));
  char scale_text[96];
  std::snprintf(scale_text, sizeof scale_text, "node error: blue 0 .. red %.0f mm (max %.1f mm)",
                max_mm, worst);
  text(error_tile, scale_text, {20, 462}, 0.5);

  cv::Mat truth_colour, model_colour;
  cv::cvtColor(truth_view, truth_colour, cv::COLOR_GRAY2BGR);
  cv::cvtColor(model_view, model_colour, cv::COLOR_GRAY2BGR);
  const std::vector<cv::Mat> tiles{truth_colour, model_colour, error_tile};
  const std::vector<std::string> labels{"ground truth", "tracked (" + model_name + " model)",
                                        "model - truth"};
  vision::MosaicOptions options;
  options.columns = 3;
  options.scale = 1.0;
  options.labels = labels;
  write_png(file, vision::tile_mosaic(tiles, options));
}

int write_pickup_filmstrip(const std::vector<StateEntry>& entries, const geometry::CameraRig& rig,
                           sim::MeshRenderer& renderer, const fs::path& file) {
  vision::MarkerDetector detector;
  std::vector<cv::Mat> tiles;
  std::vector<std::string> labels;
  const double start_s = entries.empty() ? 0.0 : entries.front().world_s;
  // One camera for the whole strip: the one that saw most markers at most of the entries.
  std::map<std::string, int> best_count;
  for (const StateEntry& e : entries)
    ++best_count[e.camera];
  const geometry::PinholeCamera* camera = &rig[0];
  int most = 0;
  for (std::size_t c = 0; c < rig.size(); ++c)
    if (best_count[rig[c].id()] > most) {
      most = best_count[rig[c].id()];
      camera = &rig[c];
    }
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const StateEntry& e = entries[k];
    if (!e.world) continue;
    const cv::Mat grey =
        renderer.render(*e.world, *camera, sim::typical_camera_effects(),
                        sim::synthetic_frame_seed(1, camera->id(), static_cast<std::uint32_t>(k)));
    const auto markers = detector.detect(vision::view_of(grey));
    cv::Mat tile = vision::draw_detections(grey, markers);
    if (e.model && e.model->initialised) draw_model_grid(tile, *e.model, *camera);
    // The state's name and time large enough to read once the strip is scaled down.
    const std::string path = robot::path_string(e.state);
    char when[96];
    std::snprintf(when, sizeof when, "t = %.1f s (world), %s, %zu markers", e.world_s - start_s,
                  camera->id().c_str(), markers.size());
    if (e.model_rms_mm) {
      char rms[32];
      std::snprintf(rms, sizeof rms, ", model %.1f mm RMS", *e.model_rms_mm);
      std::strncat(when, rms, sizeof when - std::strlen(when) - 1);
    }
    const int bar_px = 80;
    cv::rectangle(tile, {0, tile.rows - bar_px, tile.cols, bar_px}, state_colour(path), cv::FILLED);
    text(tile, path, {12, tile.rows - 46}, 1.1, {255, 255, 255});
    text(tile, when, {12, tile.rows - 12}, 0.9, {255, 255, 255});
    tiles.push_back(std::move(tile));
    labels.push_back(std::to_string(tiles.size()));
  }
  if (tiles.empty()) return 0;
  vision::MosaicOptions options;
  options.columns = 4;
  options.scale = 0.35;
  options.labels = labels;
  write_png(file, vision::tile_mosaic(tiles, options));
  return static_cast<int>(tiles.size());
}

void write_pickup_timeline(const PickupStats& pickup, double min_lowest_m, const fs::path& file) {
  const std::vector<StateEntry>& entries = pickup.entries;
  // Rows: the states in the order first entered.
  std::vector<std::string> rows;
  for (const StateEntry& e : entries) {
    const std::string path = robot::path_string(e.state);
    if (std::find(rows.begin(), rows.end(), path) == rows.end()) rows.push_back(path);
  }
  const double t0 = entries.empty() ? 0.0 : entries.front().world_s;
  double t1 = std::max(pickup.newest_world_s, t0 + 1.0);
  const int left_px = 250, width_px = 1000, row_px = 22, plot_px = 160, held_px = 18;
  const int top_px = 30,
            states_px = row_px * static_cast<int>(std::max<std::size_t>(rows.size(), 1));
  const int plot_top = top_px + states_px + 30, held_top = plot_top + plot_px + 12;
  cv::Mat picture(held_top + held_px + 60, left_px + width_px + 30, CV_8UC3,
                  cv::Scalar(255, 255, 255));
  auto x_of = [&](double t) {
    return left_px + static_cast<int>(std::lround((t - t0) / (t1 - t0) * width_px));
  };
  text(picture, "task states over world time (s)", {left_px, 20}, 0.5);
  for (std::size_t r = 0; r < rows.size(); ++r)
    text(picture, rows[r], {6, top_px + static_cast<int>(r) * row_px + 16}, 0.4);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const std::string path = robot::path_string(entries[k].state);
    const auto r = std::find(rows.begin(), rows.end(), path) - rows.begin();
    const double end = k + 1 < entries.size() ? entries[k + 1].world_s : t1;
    const int y = top_px + static_cast<int>(r) * row_px + 3;
    cv::rectangle(picture, {x_of(entries[k].world_s), y},
                  {std::max(x_of(end), x_of(entries[k].world_s) + 2), y + row_px - 6},
                  state_colour(path), cv::FILLED);
  }
  // The lowest point of the true sheet, 0 .. at least the criterion's height x 2.
  double top_m = 2.0 * min_lowest_m;
  for (const JudgedSample& s : pickup.judged)
    top_m = std::max(top_m, s.highest_m);
  auto y_of = [&](double z_m) {
    return plot_top + plot_px - static_cast<int>(std::lround(std::max(0.0, z_m) / top_m * plot_px));
  };
  cv::rectangle(picture, {left_px, plot_top}, {left_px + width_px, plot_top + plot_px},
                {200, 200, 200});
  cv::line(picture, {left_px, y_of(min_lowest_m)}, {left_px + width_px, y_of(min_lowest_m)},
           {0, 160, 0}, 1, cv::LINE_AA);
  char label[96];
  std::snprintf(label, sizeof label, "true sheet, 0 .. %.0f mm: lowest point (blue),", top_m * 1e3);
  text(picture, label, {6, plot_top + 14}, 0.4);
  std::snprintf(label, sizeof label, "highest (grey); line: %.0f mm", min_lowest_m * 1e3);
  text(picture, label, {6, plot_top + 30}, 0.4);
  for (std::size_t i = 1; i < pickup.judged.size(); ++i) {
    const JudgedSample &a = pickup.judged[i - 1], &b = pickup.judged[i];
    cv::line(picture, {x_of(a.world_s), y_of(a.highest_m)}, {x_of(b.world_s), y_of(b.highest_m)},
             {150, 150, 150}, 1, cv::LINE_AA);
    cv::line(picture, {x_of(a.world_s), y_of(a.lowest_m)}, {x_of(b.world_s), y_of(b.lowest_m)},
             {160, 60, 0}, 2, cv::LINE_AA);
  }
  // Held: green when every condition of the judge is met, blue when all but the model's are,
  // orange when the left hand holds only.
  text(picture, "judge: held (green), but for the model (blue),", {6, held_top + 13}, 0.4);
  text(picture, "left hand holds (orange)", {6, held_top + 29}, 0.4);
  for (std::size_t i = 1; i < pickup.judged.size(); ++i) {
    const JudgedSample& s = pickup.judged[i];
    if (!s.left_holding) continue;
    cv::rectangle(picture, {x_of(pickup.judged[i - 1].world_s), held_top},
                  {x_of(s.world_s), held_top + held_px},
                  s.held         ? cv::Scalar(0, 170, 0)
                  : s.truth_held ? cv::Scalar(200, 120, 40)
                                 : cv::Scalar(0, 140, 255),
                  cv::FILLED);
  }
  cv::rectangle(picture, {left_px, held_top}, {left_px + width_px, held_top + held_px},
                {200, 200, 200});
  for (int s = 0; s <= static_cast<int>(t1 - t0);
       s += std::max(1, static_cast<int>(t1 - t0) / 10)) {
    const int x = x_of(t0 + s);
    cv::line(picture, {x, held_top + held_px}, {x, held_top + held_px + 5}, {0, 0, 0});
    text(picture, std::to_string(s), {x - 6, held_top + held_px + 20}, 0.4);
  }
  write_png(file, picture);
}

}  // namespace papertrack::demo
