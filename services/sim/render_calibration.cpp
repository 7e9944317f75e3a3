#include "render_calibration.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "papertrack/cli/args.hpp"
#include "papertrack/sim/calibration_sequence.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "render_sequence.hpp"

namespace papertrack::sim_tool {

namespace fs = std::filesystem;

namespace {

geometry::CameraRig rig_of(const std::optional<std::string>& rig, std::string& source) {
  const std::string prefix = "random:";
  if (rig && rig->starts_with(prefix)) {
    const std::string seed = rig->substr(prefix.size());
    if (seed.empty() || seed.size() > 9 ||
        seed.find_first_not_of("0123456789") != std::string::npos)
      throw cli::UsageError("--rig random:SEED needs a seed of up to 9 digits, got '" + *rig + "'");
    source = "random rig " + seed;
    return sim::random_rig(static_cast<std::uint32_t>(std::stoul(seed)));
  }
  return load_rig(rig ? std::optional<fs::path>(*rig) : std::nullopt, source);
}

std::string frame_name(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d", frame);
  return name;
}

}  // namespace

CalibrationRenderSummary render_calibration(const CalibrationRenderJob& job) {
  const auto started = std::chrono::steady_clock::now();
  CalibrationRenderSummary summary;
  const markers::SheetLayout layout = load_layout(job.layout);
  const geometry::CameraRig rig = rig_of(job.rig, summary.rig_source);
  const double w = layout.spec().width_mm, h = layout.spec().height_mm;
  sim::CalibrationPosesOptions pose_options;
  pose_options.poses = job.poses;
  const std::vector<sim::SheetPlacement> placements =
      sim::calibration_placements(rig.cameras(), w, h, job.seed, pose_options);

  fs::create_directories(job.out);
  geometry::save_rig(rig, job.out / "rig");
  {
    std::ofstream file(job.out / "layout.json", std::ios::binary);
    file << layout.to_json();
    if (!file) throw std::runtime_error((job.out / "layout.json").string() + ": cannot write");
  }

  // Frame k shows placement k at t = k s (a 1 Hz "camera": the poses are stills).
  const auto feed = [&](double t_s) -> std::optional<sim::WorldState> {
    const auto k = static_cast<std::size_t>(std::lround(t_s));
    if (k >= placements.size()) return std::nullopt;
    return sim::flat_sheet_world(placements[k], w, h, t_s);
  };
  sim::SyntheticCameraOptions options;
  options.seed = job.seed;
  options.rate_hz = 1.0;
  options.frame_count = static_cast<std::int64_t>(placements.size());
  options.with_truth = false;
  options.live_motion = false;  // stills: no motion from one placement to the next
  std::optional<sim::MeshRenderer> renderer;
  for (const geometry::PinholeCamera& camera : rig.cameras()) {
    sim::SyntheticCameraSource source(feed, "calibration board", layout, camera, options, renderer);
    if (!renderer) renderer = source.renderer();
    fs::create_directories(job.out / camera.id());
    for (std::size_t k = 0; k < placements.size(); ++k) {
      const std::optional<camera::Frame> frame = source.next();
      if (!frame) throw std::logic_error("synthetic camera ended early");
      const fs::path file = job.out / camera.id() / (frame_name(static_cast<int>(k)) + ".png");
      if (!cv::imwrite(file.string(), frame->grey))
        throw std::runtime_error(file.string() + ": cannot write");
    }
  }

  nlohmann::json poses;
  poses["table_frame"] = frame_name(0);
  poses["frames"] = nlohmann::json::array();
  for (std::size_t k = 0; k < placements.size(); ++k) {
    const Eigen::Matrix4d m = sim::world_T_sheet(placements[k]).matrix();
    nlohmann::json values = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        values.push_back(m(r, c));
    poses["frames"].push_back(
        {{"name", frame_name(static_cast<int>(k))}, {"world_T_sheet", values}});
  }
  std::ofstream file(job.out / "poses.json", std::ios::binary);
  file << poses.dump(1) << "\n";
  if (!file) throw std::runtime_error((job.out / "poses.json").string() + ": cannot write");

  summary.frames = static_cast<int>(placements.size());
  summary.cameras = static_cast<int>(rig.size());
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace papertrack::sim_tool
