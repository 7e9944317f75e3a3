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

/// Everything the command line says, parsed once (every usage error before any file is read).
struct CaptureOptions {
  std::string camera_id;
  std::string source;  // as given: for make_frame_source and for messages
  camera::SourceSpec source_spec;
  service::DdsFlags dds;
  std::optional<std::string> rig_folder;   // none: the built-in default rig
  std::optional<std::string> layout_file;  // none: the A4 5 x 6 sheet
  std::optional<std::string> scenario;     // synthetic only: render it here
  std::uint32_t seed = 1;
  bool hands = false;
  std::optional<double> rate_hz;  // none: the camera's calibrated rate, else 15
  double duration_s = 0.0;        // 0: until stopped
  double status_period_s = 5.0;   // 0: no status lines
  int preload_frames = 0;         // 0: grab every frame
  int grab_nice = 0;

  bool synthetic() const { return source_spec.kind == camera::SourceKind::kSynthetic; }
};

CaptureOptions parse_options(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
  CaptureOptions o;
  o.camera_id = args.required("--camera");
  o.source = args.required("--source");
  o.source_spec = camera::parse_source_spec(o.source);
  o.dds = service::dds_flags(args);
  o.duration_s = args.number("--duration", o.duration_s, 0.0, 1e9);
  o.status_period_s = args.number("--status-period", o.status_period_s, 0.0, 3600.0);
  o.seed = static_cast<std::uint32_t>(
      args.integer("--seed", static_cast<int>(o.seed), 0, std::numeric_limits<int>::max()));
  o.grab_nice = args.integer("--grab-nice", o.synthetic() ? 10 : 0, 0, 19);
  o.preload_frames = args.integer("--preload", o.preload_frames, 0, 10000);
  o.scenario = args.value("--scenario");
  if (o.scenario && !o.synthetic()) throw cli::UsageError("--scenario needs --source synthetic");
  o.hands = args.has("--hands");
  if (args.has("--rate")) o.rate_hz = args.number("--rate", 15.0, 0.1, 1000.0);
  o.rig_folder = args.value("--rig");
  o.layout_file = args.value("--layout");
  return o;
}

/// What the camera is and films: its calibration (an unknown camera is an error before anything
/// is opened), the frame rate and the sheet.
struct CameraSetup {
  geometry::CameraRig rig;
  geometry::PinholeCamera camera;
  double rate_hz = 15.0;
  markers::SheetLayout layout;
};

CameraSetup load_setup(const CaptureOptions& o) {
  geometry::CameraRig rig = service::load_rig(o.rig_folder);
  const geometry::PinholeCamera* found = rig.find(o.camera_id);
  if (found == nullptr) {
    std::string ids;
    for (const auto& c : rig.cameras())
      ids += (ids.empty() ? "" : ", ") + c.id();
    throw std::runtime_error("camera '" + o.camera_id + "' has no calibration in " +
                             o.rig_folder.value_or("the default rig") + " (" + ids + ")");
  }
  const geometry::PinholeCamera camera = *found;
  const double rate_hz =
      o.rate_hz.value_or(camera.frame_rate_hz() > 0 ? camera.frame_rate_hz() : 15.0);
  return {std::move(rig), camera, rate_hz, service::load_layout(o.layout_file)};
}

/// The capture's DDS side: Paper2D per frame, and the calibration as CameraInfo (written once,
/// here).
struct Publishing {
  Publishing(const CaptureOptions& o, const geometry::PinholeCamera& camera)
      : participant(
            dds::Participant::create(o.dds.domain_config(), "papertrack-capture " + o.camera_id)),
        publisher(participant, o.dds.partitions),
        paper2d_topic(participant),
        info_topic(participant),
        paper2d(publisher, paper2d_topic),
        info(publisher, info_topic) {
    info.write(*dds::to_camera_info(camera));
  }

  dds::Participant participant;
  dds::Publisher publisher;
  dds::Topic<dds::Paper2DMsg> paper2d_topic;
  dds::Topic<dds::CameraInfoMsg> info_topic;
  dds::Writer<dds::Paper2DMsg> paper2d;
  dds::Writer<dds::CameraInfoMsg> info;
};

/// The WorldState topic papertrack-sim run publishes, for a synthetic source that films it.
struct LiveWorld {
  LiveWorld(dds::Participant& participant, const std::vector<std::string>& partitions)
      : subscriber(participant, partitions), topic(participant), reader(subscriber, topic) {}

  /// The newest world there is; waits for the first one (papertrack-sim may start later).
  /// Called on the grab thread (ReadAheadSource) only.
  std::optional<sim::WorldState> newest(const process::StopSignal& stop) {
    for (;;) {
      reader.take_all([&](const dds::WorldStateMsg& m, const dds::SampleInfo&) {
        latest = dds::to_sim_world(m);
      });
      if (latest) return latest;
      if (stop.requested()) return std::nullopt;
      reader.wait_for_data(std::chrono::milliseconds(100));
    }
  }

  dds::Subscriber subscriber;
  dds::Topic<dds::WorldStateMsg> topic;
  dds::Reader<dds::WorldStateMsg> reader;
  std::optional<sim::WorldState> latest;
};

/// The frame source the options name, read ahead on a thread of its own (and preloaded with
/// --preload). A live synthetic source reads `live`, which must outlive it.
std::unique_ptr<camera::FrameSource> open_source(const CaptureOptions& o, const CameraSetup& setup,
                                                 LiveWorld* live, const process::StopSignal& stop) {
  std::unique_ptr<camera::FrameSource> source;
  sim::SyntheticCameraOptions synthetic;
  synthetic.seed = o.seed;
  synthetic.rate_hz = setup.rate_hz;
  synthetic.paced = o.preload_frames == 0;  // preloaded: as fast as it renders, then paced
  synthetic.with_truth = false;
  if (o.synthetic() && o.scenario) {
    sim::ScenarioOptions scenario_options;
    scenario_options.paper_width_mm = setup.layout.spec().width_mm;
    scenario_options.paper_height_mm = setup.layout.spec().height_mm;
    scenario_options.with_hands = o.hands;
    if (setup.rig.workspace()) scenario_options.workspace = *setup.rig.workspace();
    std::shared_ptr<const sim::Scenario> scenario =
        sim::make_scenario(*o.scenario, o.seed, scenario_options);
    source = std::make_unique<sim::SyntheticCameraSource>(scenario, setup.layout, setup.camera,
                                                          synthetic);
  } else if (o.synthetic()) {
    sim::WorldFeed feed = [live, &stop](double) { return live->newest(stop); };
    source = std::make_unique<sim::SyntheticCameraSource>(std::move(feed), "live world",
                                                          setup.layout, setup.camera, synthetic);
  } else {
    camera::SourceOptions source_options;
    source_options.camera_id = o.camera_id;
    source_options.rate_hz = setup.rate_hz;
    source_options.paced =
        o.preload_frames == 0 && (o.source_spec.kind == camera::SourceKind::kFolder ||
                                  o.source_spec.kind == camera::SourceKind::kVideo);
    source = camera::make_frame_source(o.source, source_options);
  }
  if (o.preload_frames > 0)
    source = std::make_unique<camera::PreloadedSource>(std::move(source), o.preload_frames,
                                                       setup.rate_hz);
  return std::make_unique<camera::ReadAheadSource>(
      std::move(source), camera::ReadAheadOptions{.nice_increment = o.grab_nice});
}

struct Counters {
  std::uint64_t frames = 0;
  std::uint64_t markers = 0;
  double detect_ms = 0.0;
  double grab_ms = 0.0;

  void add(std::size_t frame_markers, double frame_detect_ms, double frame_grab_ms) {
    ++frames;
    markers += frame_markers;
    detect_ms += frame_detect_ms;
    grab_ms += frame_grab_ms;
  }
};

void print_status(const std::string& camera_id, const Counters& period, double period_s) {
  const double n = static_cast<double>(std::max<std::uint64_t>(period.frames, 1));
  std::printf(
      "papertrack-capture %s: %.1f frames/s, %.1f markers, detect %.2f ms, wait and grab "
      "%.2f ms per frame\n",
      camera_id.c_str(), static_cast<double>(period.frames) / period_s,
      static_cast<double>(period.markers) / n, period.detect_ms / n, period.grab_ms / n);
  std::fflush(stdout);
}

void require_calibrated_size(const CaptureOptions& o, const geometry::PinholeCamera& camera,
                             const cv::Mat& grey) {
  if (grey.cols != camera.width_px() || grey.rows != camera.height_px())
    throw std::runtime_error(o.source + ": frame of " + std::to_string(grey.cols) + "x" +
                             std::to_string(grey.rows) + " px, but camera " + o.camera_id +
                             " is calibrated for " + std::to_string(camera.width_px()) + "x" +
                             std::to_string(camera.height_px()));
}

/// Grabs, detects and publishes until a signal, --duration or the end of the source; returns
/// the frames published.
std::uint64_t capture_loop(const CaptureOptions& o, const geometry::PinholeCamera& camera,
                           camera::FrameSource& source, dds::Writer<dds::Paper2DMsg>& paper2d,
                           process::StopSignal& stop) {
  vision::MarkerDetector detector;
  Counters counters, period;
  const auto started = std::chrono::steady_clock::now();
  auto last_status = started;
  while (!stop.requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (o.duration_s > 0 && now - started >= std::chrono::duration<double>(o.duration_s)) {
      stop.request();  // also ends a grab that waits for the world
      break;
    }
    const double grab_start_s = camera::steady_clock_s();
    std::optional<camera::Frame> frame = source.next();
    if (!frame) break;
    const std::int64_t capture_ns = service::wire_time_ns(frame->capture_time_s);
    const double grab_ms = (camera::steady_clock_s() - grab_start_s) * 1e3;
    const cv::Mat& grey = frame->grey;
    require_calibrated_size(o, camera, grey);
    const auto markers = detector.detect(vision::view_of(grey));
    dds::Paper2DHeader header;
    header.camera_id = o.camera_id;
    header.frame_number = static_cast<std::uint64_t>(frame->frame_number);
    header.capture_time_ns = capture_ns;
    header.width_px = grey.cols;
    header.height_px = grey.rows;
    header.detect_duration_ms = detector.last_times().total_ms;
    paper2d.write(*dds::to_paper2d(header, markers), capture_ns);

    counters.add(markers.size(), detector.last_times().total_ms, grab_ms);
    period.add(markers.size(), detector.last_times().total_ms, grab_ms);
    const auto after = std::chrono::steady_clock::now();
    const double since_s = std::chrono::duration<double>(after - last_status).count();
    if (o.status_period_s > 0 && since_s >= o.status_period_s) {
      print_status(o.camera_id, period, since_s);
      period = {};
      last_status = after;
    }
  }
  return counters.frames;
}

int run(const CaptureOptions& o) {
  const CameraSetup setup = load_setup(o);
  process::StopSignal stop;  // before DDS and the source: Ctrl-C always ends cleanly
  Publishing publishing(o, setup.camera);
  std::optional<LiveWorld> live;  // before the source: its grab thread ends before this goes
  if (o.synthetic() && !o.scenario) live.emplace(publishing.participant, o.dds.partitions);
  const std::unique_ptr<camera::FrameSource> source =
      open_source(o, setup, live ? &*live : nullptr, stop);
  std::printf("papertrack-capture %s: %s, calibration of %s -> DDS domain %d (%s)\n",
              o.camera_id.c_str(), source->describe().c_str(),
              o.rig_folder ? o.rig_folder->c_str() : "the built-in default rig", o.dds.domain_id,
              o.dds.domain_config().description.c_str());
  std::fflush(stdout);

  const std::uint64_t frames = capture_loop(o, setup.camera, *source, publishing.paper2d, stop);
  std::printf("papertrack-capture %s: stopped after %llu frames%s\n", o.camera_id.c_str(),
              static_cast<unsigned long long>(frames),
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
    return run(parse_options(args));
  });
}
