#include "render_sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/hiding.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"

namespace papertrack::sim_tool {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCommittedRig = "deploy/rig/default";

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  file << text;
  file.close();
  if (!file) throw std::runtime_error(path.string() + ": cannot write");
}

double frame_rate(const geometry::CameraRig& rig, const std::optional<double>& fps) {
  if (fps) return *fps;
  const double rate = rig[0].frame_rate_hz();
  for (const auto& camera : rig.cameras()) {
    if (camera.frame_rate_hz() != rate) {
      throw std::runtime_error("the rig's cameras run at different rates (" + rig[0].id() +
                               " and " + camera.id() + "); give --fps");
    }
  }
  if (!(rate > 0)) throw std::runtime_error("the rig's cameras state no frame rate; give --fps");
  return rate;
}

// A camera folder holds exactly this run's frames: earlier runs' frames (six-digit names) go.
void clear_old_frames(const fs::path& folder) {
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    const bool frame_name =
        name.size() == 10 && name.ends_with(".png") &&
        std::all_of(name.begin(), name.begin() + 6, [](char c) { return c >= '0' && c <= '9'; });
    if (frame_name && entry.is_regular_file()) fs::remove(entry.path());
  }
}

// The times the hiding plan scores: the rendered span's start, end and three between (a static
// scene: t = 0 only).
std::vector<double> hiding_times(const sim::Scenario& scenario, int frames, double rate_hz) {
  const double end_s = std::min(scenario.duration_s(), (frames - 1) / rate_hz);
  if (end_s <= 0) return {0.0};
  std::vector<double> times;
  for (int i = 0; i < 5; ++i)
    times.push_back(end_s * i / 4.0);
  return times;
}

std::string frame_file_name(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  return name;
}

}  // namespace

markers::SheetLayout load_layout(const std::optional<fs::path>& layout) {
  return layout ? markers::SheetLayout::read_file(*layout) : markers::SheetLayout::make({});
}

geometry::CameraRig load_rig(const std::optional<fs::path>& rig, std::string& source) {
  if (rig) {
    source = rig->string();
    return geometry::load_rig(*rig);
  }
  if (fs::is_directory(kCommittedRig)) {
    source = kCommittedRig;
    return geometry::load_rig(kCommittedRig);
  }
  source = "the built-in default rig";
  return geometry::make_default_rig();
}

RenderSummary render_sequence(const RenderJob& job) {
  const auto started = std::chrono::steady_clock::now();
  RenderSummary summary;
  const markers::SheetLayout layout = load_layout(job.layout);
  const geometry::CameraRig rig = load_rig(job.rig, summary.rig_source);
  summary.rate_hz = frame_rate(rig, job.fps);
  summary.cameras = static_cast<int>(rig.size());

  sim::ScenarioOptions scenario_options;
  scenario_options.paper_width_mm = layout.spec().width_mm;
  scenario_options.paper_height_mm = layout.spec().height_mm;
  scenario_options.with_hands = job.hands;
  if (rig.workspace()) scenario_options.workspace = *rig.workspace();
  std::unique_ptr<sim::Scenario> scenario =
      sim::make_scenario(job.scenario, job.seed, scenario_options);
  if (job.hide_fraction) {
    sim::HidingOptions hiding;
    hiding.times_s = hiding_times(*scenario, job.frames, summary.rate_hz);
    const sim::HidingPlan plan = sim::plan_hands_to_hide(*scenario, layout, rig.cameras(),
                                                         *job.hide_fraction, job.seed, hiding);
    summary.hidden_fraction = plan.hidden_fraction;
    summary.extra_hands = static_cast<int>(plan.hands.size());
    scenario = sim::with_hands_on_sheet(std::move(scenario), plan.hands);
  }
  const std::shared_ptr<const sim::Scenario> world = std::move(scenario);

  fs::create_directories(job.out);
  geometry::save_rig(rig, job.out / "rig");
  write_text(job.out / "layout.json", layout.to_json());

  // One source per camera, as the capture service would film them; they share the textures.
  sim::SyntheticCameraOptions options;
  options.seed = job.seed;
  options.rate_hz = summary.rate_hz;
  options.frame_count = job.frames;
  options.with_truth = false;  // all cameras' truth at once, below
  std::vector<sim::SyntheticCameraSource> sources;
  sources.reserve(rig.size());  // no reallocation: later sources copy the first's renderer
  for (const geometry::PinholeCamera& camera : rig.cameras()) {
    if (sources.empty()) {
      sources.emplace_back(world, layout, camera, options);
    } else {
      sources.emplace_back(world, layout, camera, options, sources.front().renderer());
    }
    fs::create_directories(job.out / camera.id());
    clear_old_frames(job.out / camera.id());
  }

  std::vector<sim::TruthFrame> truth;
  for (int k = 0; k < job.frames; ++k) {
    for (sim::SyntheticCameraSource& source : sources) {
      const std::optional<camera::Frame> frame = source.next();
      if (!frame) throw std::logic_error("synthetic camera ended early");
      const fs::path file = job.out / frame->camera_id / frame_file_name(k);
      if (!cv::imwrite(file.string(), frame->grey)) {
        throw std::runtime_error(file.string() + ": cannot write");
      }
    }
    const sim::WorldState& state = *sources.front().last_world();
    truth.push_back({state, sim::compute_ground_truth(state, layout, rig.cameras())});
  }

  sim::GroundTruthHeader header;
  header.scenario = job.scenario;
  header.seed = job.seed;
  header.rig = "rig";
  header.layout = "layout.json";
  header.paper_width_mm = layout.spec().width_mm;
  header.paper_height_mm = layout.spec().height_mm;
  write_text(job.out / "gt.json", sim::ground_truth_to_json(header, truth));

  summary.frames = job.frames;
  summary.gt_bytes = fs::file_size(job.out / "gt.json");
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace papertrack::sim_tool
