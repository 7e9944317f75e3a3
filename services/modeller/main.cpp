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
#include "papertrack/tracking/tracker.hpp"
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

bool same_calibration(const dds::CameraInfoMsg& a, const dds::CameraInfoMsg& b) {
  if (a.width_px != b.width_px || a.height_px != b.height_px || a.frame_rate_hz != b.frame_rate_hz)
    return false;
  for (int i = 0; i < 9; ++i)
    if (a.camera_matrix[i] != b.camera_matrix[i] ||
        a.world_T_camera.rotation[i] != b.world_T_camera.rotation[i])
      return false;
  for (int i = 0; i < 5; ++i)
    if (a.distortion[i] != b.distortion[i]) return false;
  for (int i = 0; i < 3; ++i)
    if (a.world_T_camera.translation_m[i] != b.world_T_camera.translation_m[i]) return false;
  return true;
}

/// The tracker over the cameras known so far, rebuilt when the set changes.
class Modeller {
 public:
  Modeller(markers::SheetLayout layout, tracking::TrackerOptions options)
      : layout_(std::move(layout)), options_(options), validator_(layout_, {}) {}

  /// Fixed cameras (--rig): CameraInfo is then ignored.
  void use_rig(const geometry::CameraRig& rig) {
    fixed_ = true;
    cameras_.clear();
    for (const auto& c : rig.cameras())
      cameras_.emplace(c.id(), c);
    rebuild();
  }

  /// A calibration arrived; true when it changed the tracker's cameras.
  bool on_camera_info(const dds::CameraInfoMsg& info) {
    if (fixed_) return false;
    const std::string id(dds::text(info.camera_id));
    auto known = infos_.find(id);
    if (known != infos_.end() && same_calibration(known->second, info)) return false;
    try {
      cameras_.insert_or_assign(id, dds::to_camera(info));
    } catch (const std::exception& e) {
      ++bad_camera_infos_;
      std::fprintf(stderr, "papertrack-modeller: CameraInfo of '%s' dropped: %s\n", id.c_str(),
                   e.what());
      return false;
    }
    infos_.insert_or_assign(id, info);
    // Rebuilt before the next delivery: the calibrations a (re)started modeller receives arrive
    // together, and one tracker for all of them is built once.
    dirty_ = true;
    return true;
  }

  /// One camera's frame: checked and stored for the next update(); true when stored.
  bool on_paper2d(const dds::Paper2DMsg& message) {
    if (dirty_) rebuild();
    if (!validator_.accept(message, drops_)) return false;
    if (!tracker_) {
      drops_.add(dds::DropReason::kUnknownCamera);
      return false;
    }
    const auto index = index_.find(std::string(dds::text(message.camera_id)));
    if (index == index_.end()) {
      drops_.add(dds::DropReason::kUnknownCamera);
      return false;
    }
    const auto observations = dds::to_observations(message, layout_, index->second);
    ++stores_;
    if (tracker_->store(index->second, dds::to_seconds(message.capture_time_ns), observations)) {
      dds::FrameRef frame{std::string(dds::text(message.camera_id)), message.frame_number,
                          message.capture_time_ns};
      // A camera's newer frame replaces its older one before the model saw it.
      const auto [it, added] = pending_.try_emplace(index->second, frame);
      if (!added) {
        it->second = std::move(frame);
        ++superseded_;
      }
    }
    return true;
  }

  /// One model update of everything stored since the last; the state to publish, or nullptr when
  /// nothing was stored. frames() are the frames it took in.
  const models::PaperState* update() {
    if (!tracker_ || stores_ == 0) return nullptr;
    const models::PaperState& state = tracker_->update();
    frames_.clear();
    for (auto& [index, frame] : pending_)
      frames_.push_back(std::move(frame));
    pending_.clear();
    // More cameras than a Paper3D lists (kMaxCameras): the newest frames.
    if (frames_.size() > dds::kMaxCameras) {
      std::sort(frames_.begin(), frames_.end(),
                [](const auto& a, const auto& b) { return a.capture_time_ns > b.capture_time_ns; });
      frames_.resize(dds::kMaxCameras);
    }
    deliveries_ += stores_;
    stores_ = 0;
    ++updates_;
    update_s_ += tracker_->last_timing().total_s;
    estimation_s_ += tracker_->last_timing().estimation_s;
    return &state;
  }
  const std::vector<dds::FrameRef>& frames() const { return frames_; }

  std::size_t camera_count() const { return cameras_.size(); }
  const dds::DropCounter& drops() const { return drops_; }
  std::uint64_t deliveries() const { return deliveries_; }
  std::uint64_t updates() const { return updates_; }
  /// Frames replaced by their camera's next before an update took them in.
  std::uint64_t superseded() const { return superseded_; }
  std::uint64_t rebuilds() const { return rebuilds_; }
  double last_build_s() const { return last_build_s_; }
  /// Mean tracker time per update since the last call, ms: in all, and of it the estimation.
  std::pair<double, double> take_mean_update_ms() {
    const double n = static_cast<double>(updates_ - reported_);
    const std::pair<double, double> mean =
        n > 0 ? std::pair(update_s_ * 1e3 / n, estimation_s_ * 1e3 / n) : std::pair(0.0, 0.0);
    update_s_ = estimation_s_ = 0;
    reported_ = updates_;
    return mean;
  }

 private:
  void rebuild() {
    std::vector<geometry::PinholeCamera> cameras;
    std::vector<std::string> ids;
    for (const auto& [id, camera] : cameras_)
      ids.push_back(id);
    std::sort(ids.begin(), ids.end(), geometry::natural_less);
    index_.clear();
    for (const auto& id : ids) {
      index_[id] = cameras.size();
      cameras.push_back(cameras_.at(id));
    }
    const auto start = std::chrono::steady_clock::now();
    tracker_.emplace(std::move(cameras), layout_, options_);
    last_build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    validator_ = dds::Paper2DValidator(layout_, std::set<std::string>(ids.begin(), ids.end()));
    ++rebuilds_;
    dirty_ = false;
    // Frames stored in the old tracker (a calibration arrived mid-batch) went with it, and their
    // camera indices may have changed: none of them will be modelled.
    pending_.clear();
    stores_ = 0;
  }

  markers::SheetLayout layout_;
  tracking::TrackerOptions options_;
  dds::Paper2DValidator validator_;
  bool fixed_ = false;
  bool dirty_ = false;  // calibrations changed since the tracker was built
  std::map<std::string, geometry::PinholeCamera> cameras_;
  std::map<std::string, dds::CameraInfoMsg> infos_;
  std::map<std::string, std::size_t> index_;
  std::optional<tracking::PaperTracker> tracker_;
  std::map<std::size_t, dds::FrameRef> pending_;  // by camera index: stored, not yet modelled
  std::vector<dds::FrameRef> frames_;             // the last update's
  dds::DropCounter drops_;
  std::uint64_t stores_ = 0;  // since the last update
  std::uint64_t deliveries_ = 0, updates_ = 0, superseded_ = 0, reported_ = 0, rebuilds_ = 0,
                bad_camera_infos_ = 0;
  double update_s_ = 0, estimation_s_ = 0;
  double last_build_s_ = 0;
};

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

  Modeller modeller(service::load_layout(args.value("--layout")), options);
  if (const auto rig = args.value("--rig")) modeller.use_rig(service::load_rig(rig));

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
    if (modeller.on_camera_info(info))
      std::printf("papertrack-modeller: camera %s, %zu cameras\n",
                  std::string(dds::text(info.camera_id)).c_str(), modeller.camera_count());
  });
  loop.on_data(
      paper2d_reader,
      [&](const dds::Paper2DMsg& message, const dds::SampleInfo&) { modeller.on_paper2d(message); },
      [&] {
        const models::PaperState* state = modeller.update();
        if (state == nullptr) return;
        paper3d_writer.write(*dds::to_paper3d(*state, modeller.frames()));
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
                     static_cast<unsigned long long>(modeller.drops().total()),
                     modeller.drops().summary().c_str());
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
              static_cast<unsigned long long>(modeller.drops().total()),
              modeller.drops().summary().c_str());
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
