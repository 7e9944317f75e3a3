// papertrack-modeller: the "Paper 3D" memory of the system (docs/services/modeller.md).
// Subscribes every camera's detections (Paper2D) and calibration (CameraInfo), runs the tracker
// (estimation + paper model), and publishes the model as Paper3D (reliable, transient-local,
// keep-last 1: a reader that joins later gets the latest at once).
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
    "                           [--duration S] [--status-period S]\n"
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
    "  --status-period S  a status line on stdout every S seconds (default 5; 0: none)\n";

/// The DDS side of tracking::Modeller: calibrations converted (a bad one dropped and counted),
/// Paper2D checked against the layout and the known cameras, then converted once to
/// observations.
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
                       *index, dds::to_observations(message, validator_.layout(), *index));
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

int run(const cli::Args& args) {
  const auto started = std::chrono::steady_clock::now();
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
  const std::string model_name = args.value("--model").value_or("physics");
  const std::optional<models::ModelKind> kind = models::model_kind_from_name(model_name);
  if (!kind)
    throw cli::UsageError("unknown model '" + model_name + "' (softmax, physics or isometric)");
  const service::DdsFlags flags = service::dds_flags(args);
  const double duration_s = args.number("--duration", 0.0, 0.0, 1e9);
  const double status_period_s = args.number("--status-period", 5.0, 0.0, 3600.0);
  tracking::TrackerOptions options;
  options.model = *kind;
  options.max_data_age_s = args.number("--max-age", options.max_data_age_s, 0.001, 10.0);

  const markers::SheetLayout layout = service::load_layout(args.value("--layout"));
  tracking::Modeller modeller(layout, options, dds::kMaxCameras);
  if (const auto rig = args.value("--rig")) modeller.use_rig(service::load_rig(rig));
  Paper2DIntake intake(modeller, layout);

  dds::Participant participant =
      dds::Participant::create(flags.domain_config(), "papertrack-modeller");
  dds::Publisher publisher(participant, flags.partitions);
  dds::Subscriber subscriber(participant, flags.partitions);
  dds::Topic<dds::Paper2DMsg> paper2d_topic(participant);
  dds::Topic<dds::CameraInfoMsg> info_topic(participant);
  dds::Topic<dds::Paper3DMsg> paper3d_topic(participant);
  dds::Reader<dds::Paper2DMsg> paper2d_reader(subscriber, paper2d_topic);
  dds::Reader<dds::CameraInfoMsg> info_reader(subscriber, info_topic);
  dds::Writer<dds::Paper3DMsg> paper3d_writer(publisher, paper3d_topic);
  std::printf(
      "papertrack-modeller: %s model, %s, DDS domain %d (%s)\n", model_name.c_str(),
      args.has("--rig") ? ("rig " + *args.value("--rig")).c_str() : "cameras from CameraInfo",
      flags.domain_id, flags.domain_config().description.c_str());
  std::fflush(stdout);

  dds::WaitsetLoop loop(participant);
  std::uint64_t published = 0, period_published = 0, period_deliveries = 0;
  loop.on_data(info_reader, [&](const dds::CameraInfoMsg& info, const dds::SampleInfo&) {
    if (intake.on_camera_info(info))
      std::printf("papertrack-modeller: camera %s, %zu cameras\n",
                  std::string(dds::text(info.camera_id)).c_str(), modeller.camera_count());
  });
  loop.on_data(
      paper2d_reader,
      [&](const dds::Paper2DMsg& message, const dds::SampleInfo&) { intake.on_paper2d(message); },
      [&] {
        const models::PaperState* state = modeller.update();
        if (state == nullptr) return;
        paper3d_writer.write(*dds::to_paper3d(*state, frame_refs(modeller.frames())));
        if (published == 0)
          std::printf(
              "papertrack-modeller: first Paper3D %.3f s after start (tracker built in %.3f s)\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(),
              modeller.last_build_s());
        ++published;
        ++period_published;
      });
  auto last_status = std::chrono::steady_clock::now();
  if (status_period_s > 0)
    loop.every(std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::duration<double>(status_period_s)),
               [&] {
                 const auto now = std::chrono::steady_clock::now();
                 const double since_s = std::chrono::duration<double>(now - last_status).count();
                 last_status = now;
                 const double frames_per_update =
                     period_published > 0
                         ? static_cast<double>(modeller.deliveries() - period_deliveries) /
                               static_cast<double>(period_published)
                         : 0.0;
                 const auto [update_ms, estimation_ms] = modeller.take_mean_update_ms();
                 std::printf(
                     "papertrack-modeller: %.1f updates/s, %zu cameras, %.2f frames per update, "
                     "update %.2f ms (estimation %.2f), published %llu, superseded %llu, dropped "
                     "%llu: %s\n",
                     static_cast<double>(period_published) / since_s, modeller.camera_count(),
                     frames_per_update, update_ms, estimation_ms,
                     static_cast<unsigned long long>(published),
                     static_cast<unsigned long long>(modeller.superseded()),
                     static_cast<unsigned long long>(intake.drops().total()),
                     intake.drops().summary().c_str());
                 std::fflush(stdout);
                 period_published = 0;
                 period_deliveries = modeller.deliveries();
               });
  dds::SignalShutdown shutdown(loop);
  if (duration_s > 0)
    loop.run_for(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(duration_s)));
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
                          "--max-age", "--duration", "--status-period"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return run(args);
  });
}
