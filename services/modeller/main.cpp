// papertrack-modeller: the "Paper 3D" memory of the system (docs/services/modeller.md).
// Subscribes every camera's detections (Paper2D) and calibration (CameraInfo), runs the tracker
// (estimation + paper model), and publishes the model as Paper3D (reliable, transient-local,
// keep-last 1: a reader that joins later gets the latest at once; exclusive ownership: of several
// modellers, readers take the strongest live one's, so a second modeller with a lower
// --ownership-strength is a hot standby that tracks all along and takes over within Paper3D's
// lease when the first dies, stops or is cut off; docs/dds.md "Hot standby").
//
// One model update per wake-up of the loop, for every frame that arrived since the last: one per
// delivery when the modeller keeps up (the paper's loop), and when frames of several cameras
// waited while it worked (five cameras, a costly model, a busy machine), one update for all of
// them instead of a queue of updates each working on data older than what has already arrived.
//
// Samples that cannot be trusted (a camera without calibration, ids the sheet lacks, too many
// dots, NaN, ...) are dropped and counted by reason; the counts are in the status line.
//
// Exit codes: 0 stopped (signal or --duration), 1 runtime failure (a bad rig, layout or DDS
// configuration), 2 usage error.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/dds/convert_camera_info.hpp"
#include "papertrack/dds/convert_observations.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/incarnation.hpp"
#include "papertrack/dds/liveliness.hpp"
#include "papertrack/dds/paper2d.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/models/make_model.hpp"
#include "papertrack/tracking/modeller.hpp"
#include "service_support.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: papertrack-modeller [--model softmax|physics|isometric] [--rig DIR] [--layout FILE]\n"
    "                           [--domain N] [--config FILE] [--partition P] [--max-age S]\n"
    "                           [--duration S] [--status-period S] [--ownership-strength N]\n"
    "Fuses every camera's Paper2D into the paper model and publishes it as Paper3D.\n"
    "  --model KIND       the paper model (default physics)\n"
    "  --rig DIR          use this rig's cameras (default: the cameras of the CameraInfo topic)\n"
    "  --layout FILE      the sheet's layout.json (default the A4 5 x 6 sheet)\n"
    "  --domain N         DDS domain id, 0..232 (default 0)\n"
    "  --config FILE      Cyclone DDS configuration (default $CYCLONEDDS_URI, else the built-in\n"
    "                     loopback configuration: nothing leaves the machine)\n"
    "  --partition P      subscribe and publish in DDS partition P\n"
    "  --max-age S        a camera's latest detections take part while at most S seconds older\n"
    "                     than the newest (default 0.1)\n"
    "  --duration S       stop after S seconds (default: run until stopped)\n"
    "  --status-period S  a status line on stdout every S seconds (default 5; 0: none)\n"
    "  --ownership-strength N\n"
    "                     Paper3D's ownership strength (default 100): of several modellers\n"
    "                     readers take the strongest live one's; a lower one is a hot standby\n";

/// The DDS side of tracking::Modeller: calibrations converted (a bad one dropped and counted),
/// Paper2D checked against the layout and the known cameras, then converted once to marker
/// pixels (the tracker looks up their paper positions).
class Paper2DIntake {
 public:
  explicit Paper2DIntake(tracking::Modeller& modeller, const markers::SheetLayout& layout)
      : modeller_(modeller), validator_(layout, {}) {}

  /// A calibration arrived; true when it changed the modeller's cameras.
  bool on_camera_info(const dds::CameraInfoMsg& info) {
    try {
      return modeller_.on_camera(dds::to_camera(info));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "papertrack-modeller: CameraInfo of '%s' dropped: %s\n",
                   std::string(dds::text(info.camera_id)).c_str(), e.what());
      return false;
    }
  }

  /// One camera's frame: checked and stored for the next update; true when stored.
  bool on_paper2d(const dds::Paper2DMsg& message) {
    const auto& ids = modeller_.camera_ids();  // rebuilt first if calibrations changed
    if (modeller_.rebuilds() != validator_rebuilds_) {
      validator_ =
          dds::Paper2DValidator(validator_.layout(), std::set<std::string>(ids.begin(), ids.end()));
      validator_rebuilds_ = modeller_.rebuilds();
    }
    if (!validator_.accept(message, drops_)) return false;
    const std::string_view camera_id = dds::text(message.camera_id);
    const std::optional<std::size_t> index = modeller_.camera_index(camera_id);
    if (!index) {
      drops_.add(dds::DropReason::kUnknownCamera);
      return false;
    }
    modeller_.on_frame({std::string(camera_id), message.frame_number, message.capture_time_ns},
                       *index, dds::to_marker_pixels(message, *index));
    return true;
  }

  const dds::DropCounter& drops() const { return drops_; }

 private:
  tracking::Modeller& modeller_;
  dds::Paper2DValidator validator_;
  std::uint64_t validator_rebuilds_ = 0;
  dds::DropCounter drops_;
};

/// Paper3D's frame list from the modeller's.
std::vector<dds::FrameRef> frame_refs(const std::vector<tracking::FrameId>& frames) {
  std::vector<dds::FrameRef> refs;
  refs.reserve(frames.size());
  for (const auto& f : frames)
    refs.push_back({f.camera_id, f.frame_number, f.capture_time_ns});
  return refs;
}

/// Paper3D's ownership strength of a modeller started without --ownership-strength; the demo's and
/// the launch plan's standby run with a lower one.
constexpr int kPrimaryStrength = 100;

/// Everything the command line says, parsed once.
struct ModellerOptions {
  std::string model_name = "physics";
  tracking::TrackerOptions tracker;  // the model and --max-age
  service::DdsFlags dds;
  std::optional<std::string> rig_folder;   // none: the cameras of the CameraInfo topic
  std::optional<std::string> layout_file;  // none: the A4 5 x 6 sheet
  double duration_s = 0.0;                 // 0: until stopped
  double status_period_s = 5.0;            // 0: no status lines
  int ownership_strength = kPrimaryStrength;
};

ModellerOptions parse_options(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
  ModellerOptions o;
  o.model_name = args.value("--model").value_or(o.model_name);
  const std::optional<models::ModelKind> kind = models::model_kind_from_name(o.model_name);
  if (!kind)
    throw cli::UsageError("unknown model '" + o.model_name + "' (softmax, physics or isometric)");
  o.dds = service::dds_flags(args);
  o.duration_s = args.number("--duration", o.duration_s, 0.0, 1e9);
  o.status_period_s = args.number("--status-period", o.status_period_s, 0.0, 3600.0);
  o.tracker.model = *kind;
  o.tracker.max_data_age_s = args.number("--max-age", o.tracker.max_data_age_s, 0.001, 10.0);
  o.rig_folder = args.value("--rig");
  o.layout_file = args.value("--layout");
  o.ownership_strength = args.integer("--ownership-strength", o.ownership_strength, 0, 1000000);
  return o;
}

/// The modeller's DDS side: Paper2D and CameraInfo in, Paper3D out.
struct Endpoints {
  Endpoints(const service::DdsFlags& flags, int ownership_strength)
      : participant(dds::Participant::create(flags.domain_config(), "papertrack-modeller")),
        publisher(participant, flags.partitions),
        subscriber(participant, flags.partitions),
        paper2d_topic(participant),
        info_topic(participant),
        paper3d_topic(participant),
        paper2d(subscriber, paper2d_topic),
        info(subscriber, info_topic),
        paper3d(publisher, paper3d_topic,
                dds::TopicTraits<dds::Paper3DMsg>::qos()
                    .ownership_strength(ownership_strength)
                    .manual_liveliness(dds::qos::kPaper3DLease)),
        liveliness(participant, dds::qos::kPaper3DAssertPeriod) {}

  dds::Participant participant;
  dds::Publisher publisher;
  dds::Subscriber subscriber;
  dds::Topic<dds::Paper2DMsg> paper2d_topic;
  dds::Topic<dds::CameraInfoMsg> info_topic;
  dds::Topic<dds::Paper3DMsg> paper3d_topic;
  dds::Reader<dds::Paper2DMsg> paper2d;
  dds::Reader<dds::CameraInfoMsg> info;
  dds::Writer<dds::Paper3DMsg> paper3d;
  // Paper3D's writer is alive while this thread runs (readers switch to the standby when it stops
  // for a lease: the process killed, stopped or cut off), however long an update takes.
  dds::LivelinessAsserter liveliness;
};

/// Updates published, in all and since the last status line.
struct UpdateCounts {
  std::uint64_t published = 0;
  std::uint64_t period_published = 0;
  std::uint64_t period_deliveries = 0;  // the modeller's deliveries when the period began
  std::chrono::steady_clock::time_point period_start = std::chrono::steady_clock::now();
};

/// One model update for every frame stored since the last, published as Paper3D.
void publish_update(tracking::Modeller& modeller, dds::Writer<dds::Paper3DMsg>& paper3d,
                    UpdateCounts& counts, std::chrono::steady_clock::time_point started) {
  const models::PaperState* state = modeller.update();
  if (state == nullptr) return;
  paper3d.write(*dds::to_paper3d(*state, frame_refs(modeller.frames()), modeller.confidence()));
  if (counts.published == 0)
    std::printf("papertrack-modeller: first Paper3D %.3f s after start (tracker built in %.3f s)\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(),
                modeller.last_build_s());
  ++counts.published;
  ++counts.period_published;
}

/// The status line of the period that ends now; starts the next period.
void print_status(UpdateCounts& counts, tracking::Modeller& modeller,
                  const dds::DropCounter& drops) {
  const auto now = std::chrono::steady_clock::now();
  const double since_s = std::chrono::duration<double>(now - counts.period_start).count();
  const double frames_per_update =
      counts.period_published > 0
          ? static_cast<double>(modeller.deliveries() - counts.period_deliveries) /
                static_cast<double>(counts.period_published)
          : 0.0;
  const auto [update_ms, estimation_ms] = modeller.take_mean_update_ms();
  std::printf(
      "papertrack-modeller: %.1f updates/s, %zu cameras, %.2f frames per update, update %.2f ms "
      "(estimation %.2f), published %llu, superseded %llu, dropped %llu: %s\n",
      static_cast<double>(counts.period_published) / since_s, modeller.camera_count(),
      frames_per_update, update_ms, estimation_ms,
      static_cast<unsigned long long>(counts.published),
      static_cast<unsigned long long>(modeller.superseded()),
      static_cast<unsigned long long>(drops.total()), drops.summary().c_str());
  std::fflush(stdout);
  counts.period_start = now;
  counts.period_published = 0;
  counts.period_deliveries = modeller.deliveries();
}

int run(const ModellerOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  const markers::SheetLayout layout = service::load_layout(o.layout_file);
  tracking::Modeller modeller(layout, o.tracker, dds::kMaxCameras);
  if (o.rig_folder) modeller.use_rig(service::load_rig(o.rig_folder));
  Paper2DIntake intake(modeller, layout);
  Endpoints endpoints(o.dds, o.ownership_strength);
  const dds::Incarnation& incarnation = dds::process_incarnation();
  std::printf(
      "papertrack-modeller: %s model, %s, DDS domain %d (%s), ownership strength %d, incarnation "
      "%016llx on %s\n",
      o.model_name.c_str(),
      o.rig_folder ? ("rig " + *o.rig_folder).c_str() : "cameras from CameraInfo", o.dds.domain_id,
      o.dds.domain_config().description.c_str(), o.ownership_strength,
      static_cast<unsigned long long>(incarnation.random_id), incarnation.host.c_str());
  std::fflush(stdout);

  dds::WaitsetLoop loop(endpoints.participant);
  loop.on_data(endpoints.info, [&](const dds::CameraInfoMsg& info, const dds::SampleInfo&) {
    if (intake.on_camera_info(info))
      std::printf("papertrack-modeller: camera %s, %zu cameras\n",
                  std::string(dds::text(info.camera_id)).c_str(), modeller.camera_count());
  });
  UpdateCounts counts;
  loop.on_data(
      endpoints.paper2d,
      [&](const dds::Paper2DMsg& message, const dds::SampleInfo&) { intake.on_paper2d(message); },
      [&] { publish_update(modeller, endpoints.paper3d, counts, started); });
  if (o.status_period_s > 0)
    loop.every(service::period_of(o.status_period_s),
               [&] { print_status(counts, modeller, intake.drops()); });
  dds::SignalShutdown shutdown(loop);
  if (o.duration_s > 0)
    loop.run_for(service::period_of(o.duration_s));
  else
    loop.run();
  std::printf("papertrack-modeller: stopped after %llu updates of %llu frames; dropped %llu: %s\n",
              static_cast<unsigned long long>(modeller.updates()),
              static_cast<unsigned long long>(modeller.deliveries()),
              static_cast<unsigned long long>(intake.drops().total()),
              intake.drops().summary().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-modeller", [&] {
    const cli::Args args(argc, argv,
                         {"--model", "--rig", "--layout", "--domain", "--config", "--partition",
                          "--max-age", "--duration", "--status-period", "--ownership-strength"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return run(parse_options(args));
  });
}
