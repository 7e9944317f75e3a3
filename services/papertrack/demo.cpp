#include "demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/models/make_model.hpp"
#include "papertrack/process/supervisor.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/stats/percentile.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/overlay.hpp"
#include "service_support.hpp"

namespace papertrack::demo {
namespace {

namespace fs = std::filesystem;

// What one camera's Paper2D stream did.
struct CameraTrack {
  std::uint64_t samples = 0;
  std::optional<std::uint64_t> first_frame;
  std::uint64_t last_frame = 0;
  std::uint64_t period_start_frame = 0;
  bool period_started = false;
  double first_arrival_s = 0.0;  // since the demo started
  double last_arrival_s = 0.0;
  int markers = 0;  // in its latest frame
  double detect_ms = 0.0;
  std::map<std::uint64_t, std::int64_t> arrival_ns;  // of its latest Paper2D, by frame number
};

/// A camera at `eye` looking at `target`, image top towards world +z (OpenCV axes).
geometry::PinholeCamera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                int width_px, int height_px, double focal_px) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  geometry::Pose3 world_T_camera = geometry::Pose3::Identity();
  world_T_camera.linear() << x, y, z;
  world_T_camera.translation() = eye;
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

/// The five views of the last world with the detector's findings drawn.
int write_camera_mosaic(const sim::WorldState& world, const geometry::CameraRig& rig,
                        const markers::SheetLayout& layout, sim::MeshRenderer& renderer,
                        const fs::path& file) {
  vision::MarkerDetector detector;
  std::vector<cv::Mat> views;
  std::vector<std::vector<vision::DetectedMarker>> found;
  std::vector<std::string> labels;
  int total = 0;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    views.push_back(renderer.render(world, rig[c], sim::typical_camera_effects(),
                                    sim::synthetic_frame_seed(1, rig[c].id(), 0)));
    const cv::Mat& v = views.back();
    const auto markers =
        detector.detect({v.data, v.cols, v.rows, static_cast<std::ptrdiff_t>(v.step)});
    found.emplace_back(markers.begin(), markers.end());
    total += static_cast<int>(markers.size());
    labels.push_back(rig[c].id() + ": " + std::to_string(markers.size()) + " markers");
  }
  (void)layout;
  std::vector<std::span<const vision::DetectedMarker>> spans(found.begin(), found.end());
  vision::MosaicOptions options;
  options.columns = 3;
  options.scale = 0.4;
  options.labels = labels;
  write_png(file, vision::detection_mosaic(views, spans, options));
  return total;
}

/// Ground truth and the tracked model rendered from one virtual camera, and the model's error per
/// node as a colour map.
void write_model_picture(const sim::WorldState& truth, const models::PaperState& state,
                         const markers::SheetLayout& layout, sim::MeshRenderer& renderer,
                         const std::string& model_name, const fs::path& file) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& n : truth.sheet.nodes_m)
    centre += n;
  centre /= static_cast<double>(std::max<std::size_t>(truth.sheet.nodes_m.size(), 1));
  const geometry::PinholeCamera view =
      look_at(centre + Eigen::Vector3d(0.15, -0.45, 0.40), centre, 640, 480, 560.0);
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
  cv::putText(error_tile, scale_text, {20, 462}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
              cv::LINE_AA);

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

std::vector<process::ServiceSpec> services_for(const cli::Args& args,
                                               const geometry::CameraRig& rig,
                                               const service::DdsFlags& flags,
                                               const std::string& scenario,
                                               const std::string& model, std::uint32_t seed) {
  const std::vector<std::string> dds = flags.as_args();
  auto with_dds = [&](std::vector<std::string> a) {
    a.insert(a.end(), dds.begin(), dds.end());
    return a;
  };
  std::vector<process::ServiceSpec> services;
  std::vector<std::string> sim_args{"run",    "--scenario",         scenario,
                                    "--seed", std::to_string(seed), "--loop"};
  if (args.has("--hands")) sim_args.push_back("--hands");
  if (const auto hide = args.value("--hide")) sim_args.insert(sim_args.end(), {"--hide", *hide});
  services.push_back(
      {"sim", "local", "papertrack-sim", with_dds(sim_args), process::RestartPolicy::kOnFailure});
  const std::string rate = args.value("--rate").value_or("15");
  for (const auto& camera : rig.cameras())
    services.push_back(
        {"capture-" + camera.id(), "local", "papertrack-capture",
         with_dds({"--camera", camera.id(), "--source", "synthetic", "--rate", rate, "--seed",
                   std::to_string(seed), "--preload", args.value("--preload").value_or("0")}),
         process::RestartPolicy::kOnFailure});
  std::vector<std::string> modeller_args{"--model", model};
  if (const auto age = args.value("--max-age"))
    modeller_args.insert(modeller_args.end(), {"--max-age", *age});
  services.push_back({"modeller", "local", "papertrack-modeller", with_dds(modeller_args),
                      process::RestartPolicy::kOnFailure});
  return services;
}

}  // namespace

int run_demo(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument " + args.positional()[0]);
  const fs::path out = args.value("--out").value_or("out/demo");
  const double duration_s = args.number("--duration", 15.0, 1.0, 86400.0);
  const std::string scenario = args.value("--scenario").value_or("bend_grow");
  const auto names = sim::scenario_names();
  if (std::find(names.begin(), names.end(), scenario) == names.end())
    throw cli::UsageError("unknown scenario '" + scenario + "' (papertrack-sim list)");
  const std::string model = args.value("--model").value_or("physics");
  if (!models::model_kind_from_name(model))
    throw cli::UsageError("unknown model '" + model + "' (softmax, physics or isometric)");
  const auto seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  args.number("--rate", 15.0, 0.5, 60.0);  // checked here, passed on as given
  if (args.has("--hide")) args.number("--hide", 0.0, 0.0, 1.0);
  if (args.has("--max-age")) args.number("--max-age", 0.1, 0.001, 10.0);
  // Cameras that replay preloaded frames film the first moments of the world only: the model is
  // then not judged against the world's truth.
  const int preload = args.integer("--preload", 0, 0, 1000);
  const bool quiet = args.has("--quiet");
  const service::DdsFlags flags = service::dds_flags(args);
  const geometry::CameraRig rig = service::load_rig(std::nullopt);
  const markers::SheetLayout layout = service::load_layout(std::nullopt);
  fs::create_directories(out);

  // The demo's own view of the system: every camera's detections, the model, the world.
  dds::Participant participant = dds::Participant::create(flags.domain_config(), "papertrack demo");
  dds::Subscriber subscriber(participant, flags.partitions);
  dds::Topic<dds::Paper2DMsg> paper2d_topic(participant);
  dds::Topic<dds::Paper3DMsg> paper3d_topic(participant);
  dds::Topic<dds::WorldStateMsg> world_topic(participant);
  dds::Reader<dds::Paper2DMsg> paper2d_reader(subscriber, paper2d_topic);
  dds::Reader<dds::Paper3DMsg> paper3d_reader(subscriber, paper3d_topic);
  dds::Reader<dds::WorldStateMsg> world_reader(subscriber, world_topic);
  dds::WaitsetLoop loop(participant);
  dds::SignalShutdown shutdown(loop);  // before any child: Ctrl-C always stops them

  process::SupervisorOptions supervisor_options;
  supervisor_options.log_dir = out / "logs";
  fs::create_directories(supervisor_options.log_dir);
  process::Supervisor supervisor(services_for(args, rig, flags, scenario, model, seed),
                                 supervisor_options);
  std::printf(
      "papertrack demo: %s world (seed %u), %zu cameras at %s Hz, %s model, DDS domain %d "
      "(%s), %g s; logs in %s\n",
      scenario.c_str(), seed, rig.size(), args.value("--rate").value_or("15").c_str(),
      model.c_str(), flags.domain_id, flags.domain_config().description.c_str(), duration_s,
      supervisor_options.log_dir.string().c_str());
  std::fflush(stdout);
  supervisor.start();
  const auto started = std::chrono::steady_clock::now();
  auto seconds_since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };

  std::map<std::string, CameraTrack> cameras;
  for (const auto& c : rig.cameras())
    cameras[c.id()];
  std::uint64_t paper3d_samples = 0, initialised_samples = 0, period_first_update = 0,
                last_update = 0;
  bool period_has_update = false;
  struct Tracked {
    models::PaperState state;
    std::int64_t data_time_ns = 0;
  };
  std::optional<Tracked> last_paper3d;  // the newest initialised Paper3D
  std::int64_t last_paper3d_arrival_ns = 0;
  std::optional<double> first_paper3d_s;
  std::vector<double> latencies_ms, period_latencies_ms;
  std::vector<double> detection_leg_ms, model_leg_ms;           // the latency's two legs, per frame
  std::deque<std::pair<std::int64_t, sim::WorldState>> worlds;  // by source time, newest last
  evaluation::ErrorAccumulator accuracy;

  loop.on_data(paper2d_reader, [&](const dds::Paper2DMsg& m, const dds::SampleInfo& info) {
    auto it = cameras.find(std::string(dds::text(m.camera_id)));
    if (it == cameras.end()) return;
    CameraTrack& t = it->second;
    ++t.samples;
    if (!t.first_frame) {
      t.first_frame = m.frame_number;
      t.first_arrival_s = seconds_since_start();
    }
    t.last_arrival_s = seconds_since_start();
    if (!t.period_started) {
      t.period_start_frame = m.frame_number;
      t.period_started = true;
    }
    t.last_frame = m.frame_number;
    t.markers = static_cast<int>(m.markers._length);
    t.detect_ms = m.detect_duration_ms;
    // For the latency by leg; a second of frames is more than any update waits for.
    t.arrival_ns[m.frame_number] = info.arrival_ns;
    while (t.arrival_ns.size() > 64)
      t.arrival_ns.erase(t.arrival_ns.begin());
  });
  loop.on_data(world_reader, [&](const dds::WorldStateMsg& m, const dds::SampleInfo& info) {
    worlds.emplace_back(info.source_time_ns, dds::to_sim_world(m));
    while (worlds.size() > 90)
      worlds.pop_front();
  });
  loop.on_data(paper3d_reader, [&](const dds::Paper3DMsg& m, const dds::SampleInfo& info) {
    ++paper3d_samples;
    if (!m.initialised) return;
    if (!first_paper3d_s) first_paper3d_s = seconds_since_start();
    // Every frame this update took in, from its capture; a modeller that lists none: the newest.
    auto add_latency = [&](std::int64_t capture_ns) {
      const double latency_ms = static_cast<double>(info.arrival_ns - capture_ns) * 1e-6;
      latencies_ms.push_back(latency_ms);
      period_latencies_ms.push_back(latency_ms);
    };
    for (const auto& frame : dds::elements(m.frames)) {
      add_latency(frame.capture_time_ns);
      // Split at the frame's Paper2D arriving here: capture -> Paper2D, Paper2D -> Paper3D.
      const auto track = cameras.find(std::string(dds::text(frame.camera_id)));
      if (track == cameras.end()) continue;
      const auto arrival = track->second.arrival_ns.find(frame.frame_number);
      if (arrival == track->second.arrival_ns.end()) continue;
      detection_leg_ms.push_back(static_cast<double>(arrival->second - frame.capture_time_ns) *
                                 1e-6);
      model_leg_ms.push_back(static_cast<double>(info.arrival_ns - arrival->second) * 1e-6);
    }
    if (m.frames._length == 0) add_latency(m.data_time_ns);
    ++initialised_samples;
    if (!period_has_update) {
      period_first_update = m.update_number;
      period_has_update = true;
    }
    last_update = m.update_number;
    // The newest, converted (the loaned sample goes when the handler returns).
    last_paper3d = Tracked{dds::to_paper_state(m), m.data_time_ns};
    last_paper3d_arrival_ns = info.arrival_ns;
  });

  // The world the model's newest data shows: the newest state published before that capture.
  auto world_for = [&](std::int64_t data_time_ns) -> const sim::WorldState* {
    const sim::WorldState* best = nullptr;
    for (const auto& [t, w] : worlds)
      if (t <= data_time_ns || best == nullptr) best = &w;
    return best;
  };
  auto current_error = [&]() -> std::optional<evaluation::ModelError> {
    if (!last_paper3d || preload > 0) return std::nullopt;
    const sim::WorldState* truth = world_for(last_paper3d->data_time_ns);
    if (truth == nullptr) return std::nullopt;
    const models::PaperState& state = last_paper3d->state;
    if (state.surface.nodes_m.empty()) return std::nullopt;
    try {
      return evaluation::model_error(state, truth->sheet, layout);
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };

  auto last_status = std::chrono::steady_clock::now();
  loop.every(std::chrono::seconds(1), [&] {
    for (const auto& event : supervisor.poll())
      std::printf("papertrack demo: %s\n", event.c_str());
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last_status).count();
    last_status = now;
    std::string line;
    char buffer[160];
    std::snprintf(buffer, sizeof buffer, "[%4.1f s]", seconds_since_start());
    line += buffer;
    for (auto& [id, t] : cameras) {
      const double fps =
          t.period_started ? static_cast<double>(t.last_frame - t.period_start_frame) / dt : 0.0;
      std::snprintf(buffer, sizeof buffer, " %s %4.1f fps %2d mk |", id.c_str(), fps, t.markers);
      line += buffer;
      t.period_start_frame = t.last_frame;
    }
    const double model_hz =
        period_has_update ? static_cast<double>(last_update - period_first_update) / dt : 0.0;
    std::snprintf(buffer, sizeof buffer, " model %5.1f Hz", model_hz);
    line += buffer;
    if (!period_latencies_ms.empty()) {
      std::snprintf(buffer, sizeof buffer, ", latency %5.1f ms (p50) %5.1f ms (max)",
                    stats::percentile(period_latencies_ms, 0.5),
                    *std::max_element(period_latencies_ms.begin(), period_latencies_ms.end()));
      line += buffer;
    }
    if (const auto e = current_error()) {
      accuracy.add(*e);
      std::snprintf(buffer, sizeof buffer, ", surface error %.1f mm RMS", e->surface_rms_mm);
      line += buffer;
    }
    period_latencies_ms.clear();
    period_first_update = last_update;
    if (!quiet) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
  });

  loop.run_for(std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(duration_s)));
  const bool interrupted = shutdown.received();
  const double ran_s = seconds_since_start();
  const double stale_s =
      last_paper3d ? static_cast<double>(dds::now_ns() - last_paper3d_arrival_ns) * 1e-9 : 1e9;
  supervisor.poll();
  const auto statuses = supervisor.status();
  std::string cpu_line;  // CPU per service over its life (about the run), percent of one core
  for (const auto& s : statuses) {
    if (!s.running) continue;
    if (const auto cpu = process::cpu_time_s(s.pid)) {
      char item[96];
      std::snprintf(item, sizeof item, "%s%s %.0f %%", cpu_line.empty() ? "" : ", ", s.name.c_str(),
                    100.0 * *cpu / ran_s);
      cpu_line += item;
    }
  }
  supervisor.stop();
  loop.stop();

  // The summary.
  std::printf("papertrack demo: ran %.1f s%s\n", ran_s, interrupted ? " (interrupted)" : "");
  bool every_camera = true;
  for (const auto& [id, t] : cameras) {
    const double frames = t.first_frame ? static_cast<double>(t.last_frame - *t.first_frame) : 0.0;
    const double span_s = t.last_arrival_s - t.first_arrival_s;
    std::printf(
        "  %s: %llu frames received, %.1f frames/s from its first frame at %.1f s, %d "
        "markers in the last\n",
        id.c_str(), static_cast<unsigned long long>(t.samples), span_s > 0 ? frames / span_s : 0.0,
        t.first_arrival_s, t.markers);
    every_camera = every_camera && t.samples > 0;
  }
  for (const auto& s : statuses)
    if (s.restarts > 0 || !s.running)
      std::printf("  service %s: %s, %d restarts\n", s.name.c_str(), s.running ? "running" : "down",
                  s.restarts);
  if (first_paper3d_s)
    std::printf(
        "  model: %llu updates, first after %.1f s; end-to-end latency capture -> "
        "Paper3D p50 %.1f ms, p90 %.1f ms, p99 %.1f ms, max %.1f ms over %zu frames (%.2f per "
        "update)\n",
        static_cast<unsigned long long>(last_update), *first_paper3d_s,
        stats::percentile(latencies_ms, 0.5), stats::percentile(latencies_ms, 0.9),
        stats::percentile(latencies_ms, 0.99),
        latencies_ms.empty() ? 0.0 : *std::max_element(latencies_ms.begin(), latencies_ms.end()),
        latencies_ms.size(),
        initialised_samples > 0
            ? static_cast<double>(latencies_ms.size()) / static_cast<double>(initialised_samples)
            : 0.0);
  if (!detection_leg_ms.empty())
    std::printf(
        "  latency by leg: capture -> Paper2D (detection, transport) p50 %.1f ms, p99 %.1f ms; "
        "Paper2D -> Paper3D (fusion, model, transport) p50 %.1f ms, p99 %.1f ms\n",
        stats::percentile(detection_leg_ms, 0.5), stats::percentile(detection_leg_ms, 0.99),
        stats::percentile(model_leg_ms, 0.5), stats::percentile(model_leg_ms, 0.99));
  if (!cpu_line.empty()) std::printf("  CPU per service (%% of one core): %s\n", cpu_line.c_str());
  const std::optional<evaluation::ModelError> final_error = current_error();
  if (final_error) {
    const auto& e = *final_error;
    std::printf(
        "  accuracy vs ground truth (last update): surface %.2f mm RMS (max %.2f), marker "
        "centres %.2f mm RMS (%d seen, %d hidden), normals %.2f deg RMS, edges %.2f %% "
        "RMS\n",
        e.surface_rms_mm, e.surface_max_mm, e.center_rms_mm, e.seen_markers, e.hidden_markers,
        e.marker_normal_rms_deg, e.edge_rms_percent);
  }
  if (preload > 0)
    std::printf("  accuracy: not judged (the cameras replay their first %d frames)\n", preload);
  if (accuracy.frames > 0) {
    const auto s = accuracy.summary();
    std::printf(
        "  accuracy over the run (%d samples, 1 per second): surface %.2f mm RMS (max "
        "%.2f)\n",
        accuracy.frames, s.surface_rms_mm, s.surface_max_mm);
  }

  // The pictures.
  if (!worlds.empty()) {
    sim::MeshRenderer renderer(layout);
    const sim::WorldState& world = worlds.back().second;
    const int found = write_camera_mosaic(world, rig, layout, renderer, out / "cameras.png");
    std::printf("  pictures: %s (the %zu views, %d markers detected)",
                (out / "cameras.png").c_str(), rig.size(), found);
    if (last_paper3d) {
      const models::PaperState& state = last_paper3d->state;
      const sim::WorldState* truth = world_for(last_paper3d->data_time_ns);
      if (!state.surface.nodes_m.empty() && truth != nullptr && preload == 0) {
        write_model_picture(*truth, state, layout, renderer, model, out / "model_vs_truth.png");
        std::printf(", %s", (out / "model_vs_truth.png").c_str());
      }
    }
    std::printf("\n");
  }

  const bool tracked = last_paper3d && stale_s < 1.0;
  if (!every_camera || !tracked) {
    std::fprintf(stderr, "papertrack demo: the pipeline did not track: %s (see %s)\n",
                 !every_camera   ? "a camera delivered nothing"
                 : !last_paper3d ? "no Paper3D arrived"
                                 : "no Paper3D in the last second",
                 supervisor_options.log_dir.c_str());
    return 1;
  }
  return 0;
}

}  // namespace papertrack::demo
