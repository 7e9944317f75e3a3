// papertrack-capture: one camera of the system (docs/services/capture.md). Grabs frames from a
// source, detects the markers, and publishes each frame's detections as Paper2D (source
// timestamp = capture time) and the camera's calibration as CameraInfo (memory semantics).
//
// The synthetic source films the live world (the WorldState topic papertrack-sim run
// publishes), or with --scenario a scenario rendered locally. The loop is driven by the frames;
// SIGINT and SIGTERM end it after the frame in hand.
//
// Exit codes: 0 stopped (signal, --duration, end of the source), 1 runtime failure (unknown
// camera, missing calibration, a source that fails, a DDS configuration Cyclone rejects), 2 usage.

#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/camera/make_frame_source.hpp"
#include "papertrack/camera/preloaded_source.hpp"
#include "papertrack/camera/read_ahead_source.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/dds/convert_camera_info.hpp"
#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/process/stop_signal.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "service_support.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: papertrack-capture --camera ID --source SOURCE [--rig DIR] [--layout FILE]\n"
    "                          [--domain N] [--config FILE] [--partition P]\n"
    "                          [--scenario NAME [--seed S] [--hands]] [--rate HZ] [--duration S]\n"
    "                          [--preload N] [--grab-nice N] [--status-period S]\n"
    "Grabs frames of camera ID, detects the markers and publishes Paper2D and CameraInfo.\n"
    "  --camera ID        the camera's id in the rig (its calibration)\n"
    "  --source SOURCE    synthetic | dir:PATH | video:FILE | v4l2:DEV\n"
    "                     synthetic films the WorldState topic (papertrack-sim run), or the\n"
    "                     scenario of --scenario when given\n"
    "  --rig DIR          calibration folder (default: the built-in default rig, as\n"
    "                     deploy/rig/default)\n"
    "  --layout FILE      the sheet's layout.json (default the A4 5 x 6 sheet)\n"
    "  --domain N         DDS domain id, 0..232 (default 0)\n"
    "  --config FILE      Cyclone DDS configuration (default $CYCLONEDDS_URI, else the built-in\n"
    "                     loopback configuration: nothing leaves the machine)\n"
    "  --partition P      publish in DDS partition P (default: the default partition)\n"
    "  --scenario NAME    synthetic only: render this scenario here (papertrack-sim list)\n"
    "  --seed S           scenario and sensor noise seed (default 1)\n"
    "  --hands            the scenario's own hands\n"
    "  --rate HZ          frames per second (default: the camera's calibrated rate, else 15)\n"
    "  --duration S       stop after S seconds (default: run until stopped)\n"
    "  --preload N        read the source's first N frames into memory, then play them back and\n"
    "                     forth at the rate: a camera whose frames cost this host nothing, to\n"
    "                     measure the pipeline alone (default 0: grab every frame)\n"
    "  --grab-nice N      niceness added to the thread that grabs the next frame while the last\n"
    "                     is detected, 0..19 (default 10 for synthetic, whose render stands in\n"
    "                     for a camera's own hardware and must not delay detection; else 0)\n"
    "  --status-period S  a status line on stdout every S seconds (default 5; 0: none)\n";

struct Counters {
  std::uint64_t frames = 0;
  std::uint64_t markers = 0;
  double detect_ms = 0.0;
  double grab_ms = 0.0;
};

int run(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
  const std::string camera_id = args.required("--camera");
  const std::string source_spec = args.required("--source");
  const camera::SourceSpec spec = camera::parse_source_spec(source_spec);
  const service::DdsFlags flags = service::dds_flags(args);
  const double duration_s = args.number("--duration", 0.0, 0.0, 1e9);
  const double status_period_s = args.number("--status-period", 5.0, 0.0, 3600.0);
  const auto seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  const bool synthetic_source = spec.kind == camera::SourceKind::kSynthetic;
  const int grab_nice = args.integer("--grab-nice", synthetic_source ? 10 : 0, 0, 19);
  const int preload = args.integer("--preload", 0, 0, 10000);
  const std::optional<std::string> scenario_name = args.value("--scenario");
  if (scenario_name && spec.kind != camera::SourceKind::kSynthetic)
    throw cli::UsageError("--scenario needs --source synthetic");

  // The calibration first: an unknown camera is an error before anything is opened.
  const geometry::CameraRig rig = service::load_rig(args.value("--rig"));
  const geometry::PinholeCamera* found = rig.find(camera_id);
  if (found == nullptr) {
    std::string ids;
    for (const auto& c : rig.cameras())
      ids += (ids.empty() ? "" : ", ") + c.id();
    throw std::runtime_error("camera '" + camera_id + "' has no calibration in " +
                             args.value("--rig").value_or("the default rig") + " (" + ids + ")");
  }
  const geometry::PinholeCamera camera = *found;
  const double rate_hz = args.number(
      "--rate", camera.frame_rate_hz() > 0 ? camera.frame_rate_hz() : 15.0, 0.1, 1000.0);
  const markers::SheetLayout layout = service::load_layout(args.value("--layout"));

  process::StopSignal stop;  // before DDS and the source: Ctrl-C always ends cleanly
  dds::Participant participant =
      dds::Participant::create(flags.domain_config(), "papertrack-capture " + camera_id);
  dds::Publisher publisher(participant, flags.partitions);
  dds::Topic<dds::Paper2DMsg> paper2d_topic(participant);
  dds::Topic<dds::CameraInfoMsg> info_topic(participant);
  dds::Writer<dds::Paper2DMsg> paper2d_writer(publisher, paper2d_topic);
  dds::Writer<dds::CameraInfoMsg> info_writer(publisher, info_topic);
  info_writer.write(*dds::to_camera_info(camera));

  // The source.
  std::optional<dds::Subscriber> subscriber;
  std::optional<dds::Topic<dds::WorldStateMsg>> world_topic;
  std::optional<dds::Reader<dds::WorldStateMsg>> world_reader;
  std::optional<sim::WorldState> latest_world;  // the grab thread's (ReadAheadSource)
  // After what its feed uses: the grab thread ends before they go.
  std::unique_ptr<camera::FrameSource> source;
  sim::SyntheticCameraOptions synthetic;
  synthetic.seed = seed;
  synthetic.rate_hz = rate_hz;
  synthetic.paced = preload == 0;  // preloaded: as fast as it renders, then paced from memory
  synthetic.with_truth = false;
  if (spec.kind == camera::SourceKind::kSynthetic && scenario_name) {
    sim::ScenarioOptions options;
    options.paper_width_mm = layout.spec().width_mm;
    options.paper_height_mm = layout.spec().height_mm;
    options.with_hands = args.has("--hands");
    if (rig.workspace()) options.workspace = *rig.workspace();
    std::shared_ptr<const sim::Scenario> scenario =
        sim::make_scenario(*scenario_name, seed, options);
    source = std::make_unique<sim::SyntheticCameraSource>(scenario, layout, camera, synthetic);
  } else if (spec.kind == camera::SourceKind::kSynthetic) {
    subscriber.emplace(participant, flags.partitions);
    world_topic.emplace(participant);
    world_reader.emplace(*subscriber, *world_topic);
    // The newest world there is; waits for the first one (papertrack-sim may start later).
    sim::WorldFeed feed = [&](double) -> std::optional<sim::WorldState> {
      for (;;) {
        world_reader->take_all([&](const dds::WorldStateMsg& m, const dds::SampleInfo&) {
          latest_world = dds::to_sim_world(m);
        });
        if (latest_world) return latest_world;
        if (stop.requested()) return std::nullopt;
        world_reader->wait_for_data(std::chrono::milliseconds(100));
      }
    };
    source = std::make_unique<sim::SyntheticCameraSource>(std::move(feed), "live world", layout,
                                                          camera, synthetic);
  } else {
    camera::SourceOptions options;
    options.camera_id = camera_id;
    options.rate_hz = rate_hz;
    options.paced = preload == 0 && (spec.kind == camera::SourceKind::kFolder ||
                                     spec.kind == camera::SourceKind::kVideo);
    source = camera::make_frame_source(source_spec, options);
  }
  if (preload > 0)
    source = std::make_unique<camera::PreloadedSource>(std::move(source), preload, rate_hz);
  source = std::make_unique<camera::ReadAheadSource>(
      std::move(source), camera::ReadAheadOptions{.nice_increment = grab_nice});
  std::printf("papertrack-capture %s: %s -> DDS domain %d (%s)\n", camera_id.c_str(),
              source->describe().c_str(), flags.domain_id,
              flags.domain_config().description.c_str());
  std::fflush(stdout);

  vision::MarkerDetector detector;
  Counters counters, period;
  const auto started = std::chrono::steady_clock::now();
  auto last_status = started;
  while (!stop.requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (duration_s > 0 && now - started >= std::chrono::duration<double>(duration_s)) {
      stop.request();  // also ends a grab that waits for the world
      break;
    }
    const double grab_start_s = camera::steady_clock_s();
    std::optional<camera::Frame> frame = source->next();
    if (!frame) break;
    const std::int64_t capture_ns = service::wire_time_ns(frame->capture_time_s);
    const double grab_ms = (camera::steady_clock_s() - grab_start_s) * 1e3;
    const cv::Mat& grey = frame->grey;
    if (grey.cols != camera.width_px() || grey.rows != camera.height_px())
      throw std::runtime_error(source_spec + ": frame of " + std::to_string(grey.cols) + "x" +
                               std::to_string(grey.rows) + " px, but camera " + camera_id +
                               " is calibrated for " + std::to_string(camera.width_px()) + "x" +
                               std::to_string(camera.height_px()));
    const auto markers = detector.detect(vision::view_of(grey));
    dds::Paper2DHeader header;
    header.camera_id = camera_id;
    header.frame_number = static_cast<std::uint64_t>(frame->frame_number);
    header.capture_time_ns = capture_ns;
    header.width_px = grey.cols;
    header.height_px = grey.rows;
    header.detect_duration_ms = detector.last_times().total_ms;
    paper2d_writer.write(*dds::to_paper2d(header, markers), capture_ns);

    for (Counters* c : {&counters, &period}) {
      ++c->frames;
      c->markers += markers.size();
      c->detect_ms += detector.last_times().total_ms;
      c->grab_ms += grab_ms;
    }
    const auto after = std::chrono::steady_clock::now();
    const double since_s = std::chrono::duration<double>(after - last_status).count();
    if (status_period_s > 0 && since_s >= status_period_s) {
      const double n = static_cast<double>(std::max<std::uint64_t>(period.frames, 1));
      std::printf(
          "papertrack-capture %s: %.1f frames/s, %.1f markers, detect %.2f ms, wait and grab "
          "%.2f ms per frame\n",
          camera_id.c_str(), static_cast<double>(period.frames) / since_s,
          static_cast<double>(period.markers) / n, period.detect_ms / n, period.grab_ms / n);
      std::fflush(stdout);
      period = {};
      last_status = after;
    }
  }
  std::printf("papertrack-capture %s: stopped after %llu frames%s\n", camera_id.c_str(),
              static_cast<unsigned long long>(counters.frames),
              stop.signal_number() != 0 ? " (signal)" : "");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-capture", [&] {
    const cli::Args args(argc, argv,
                         {"--camera", "--source", "--rig", "--layout", "--domain", "--config",
                          "--partition", "--scenario", "--seed", "--rate", "--duration",
                          "--preload", "--grab-nice", "--status-period"},
                         {"--hands"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return run(args);
  });
}
