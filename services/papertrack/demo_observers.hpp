#pragma once
// The demo's own view of the system: DDS readers that follow the topics and accumulate what the
// status line, the summary and the pictures report. Handlers run on the demo's WaitsetLoop.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/evaluation/pickup_judge.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/robot/robot_types.hpp"
#include "papertrack/robot/task_state.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::demo {

/// Seconds since the demo started (steady clock): the time of the status line and summary.
class DemoClock {
 public:
  void restart() { started_ = std::chrono::steady_clock::now(); }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }

 private:
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

/// What one camera's Paper2D stream did.
struct CameraTrack {
  std::uint64_t samples = 0;
  std::optional<std::uint64_t> first_frame;
  std::uint64_t last_frame = 0;
  std::uint64_t period_start_frame = 0;
  bool period_started = false;
  double first_arrival_s = 0.0;  // since the demo started
  double last_arrival_s = 0.0;
  int markers = 0;                                   // in its latest frame
  std::map<std::uint64_t, std::int64_t> arrival_ns;  // of its latest Paper2D, by frame number
};

/// The newest initialised Paper3D, converted.
struct TrackedModel {
  models::PaperState state;
  std::int64_t data_time_ns = 0;
  std::int64_t arrival_ns = 0;
};

/// Cameras, model and world: what the tracking demo reports.
struct PipelineStats {
  std::map<std::string, CameraTrack> cameras;
  std::uint64_t paper3d_samples = 0, initialised_samples = 0;
  std::uint64_t period_first_update = 0, last_update = 0;
  bool period_has_update = false;
  std::optional<TrackedModel> model;
  std::optional<double> first_paper3d_s;
  std::vector<double> latencies_ms, period_latencies_ms;        // capture -> Paper3D, per frame
  std::vector<double> detection_leg_ms, model_leg_ms;           // the latency's two legs
  std::deque<std::pair<std::int64_t, sim::WorldState>> worlds;  // by source time, newest last

  /// The world the model's data shows: the newest state published before that capture.
  const sim::WorldState* world_for(std::int64_t data_time_ns) const;
  /// The markers every camera saw in its latest frame, added up.
  int markers_seen() const;
  /// The camera that saw most markers in its latest frame ("" before any).
  std::string best_camera() const;
};

/// Paper2D, Paper3D and WorldState followed into PipelineStats.
class PipelineObserver {
 public:
  PipelineObserver(const dds::Participant& participant, const dds::Subscriber& subscriber,
                   const geometry::CameraRig& rig, const DemoClock& clock);
  void attach(dds::WaitsetLoop& loop);
  /// Called with every WorldState after it was stored (one listener).
  void on_world(std::function<void(const sim::WorldState&)> listener) {
    world_listener_ = std::move(listener);
  }
  const PipelineStats& stats() const { return stats_; }
  PipelineStats& stats() { return stats_; }  // the status line ends each period

 private:
  const DemoClock& clock_;
  std::function<void(const sim::WorldState&)> world_listener_;
  dds::Topic<dds::Paper2DMsg> paper2d_topic_;
  dds::Topic<dds::Paper3DMsg> paper3d_topic_;
  dds::Topic<dds::WorldStateMsg> world_topic_;
  dds::Reader<dds::Paper2DMsg> paper2d_reader_;
  dds::Reader<dds::Paper3DMsg> paper3d_reader_;
  dds::Reader<dds::WorldStateMsg> world_reader_;
  PipelineStats stats_;
};

/// One state the controller entered, with what the world and the model were then.
struct StateEntry {
  robot::TaskState state;
  double world_s = 0.0;  // the newest world's time when the TaskState arrived
  double demo_s = 0.0;
  std::string camera;  // the camera that saw most markers then
  std::optional<sim::WorldState> world;
  std::optional<models::PaperState> model;
  std::optional<double> model_rms_mm;  // the model against the world its data shows
};

/// One judged world sample, for the timeline.
struct JudgedSample {
  double world_s = 0.0;
  double lowest_m = 0.0;
  double highest_m = 0.0;  // the bulge's or the lifted sheet's top
  bool left_holding = false;
  bool held = false;        // counted towards the hold (every condition met)
  bool truth_held = false;  // every condition but the model's met
};

/// The pick-up as the controller reports it (TaskState) and as the judge sees it (WorldState's
/// true sheet, the newest RobotState and Paper3D).
struct PickupStats {
  std::vector<StateEntry> entries;         // one per transition seen, in order
  std::optional<robot::TaskState> task;    // the newest TaskState
  std::optional<robot::RobotState> robot;  // the newest RobotState of the demo's robot
  std::vector<JudgedSample> judged;
  std::optional<double> judge_success_demo_s;
  std::uint64_t world_samples = 0;
  double newest_world_s = 0.0;

  /// World time when the controller started (its first TaskState), once known.
  std::optional<double> task_start_world_s() const;
};

/// TaskState and RobotState followed, and every WorldState the pipeline observer takes judged by
/// evaluation::PickupJudge (with the pipeline's newest model).
class PickupObserver {
 public:
  PickupObserver(const dds::Participant& participant, const dds::Subscriber& subscriber,
                 const markers::SheetLayout& layout, std::string robot_id,
                 PipelineObserver& pipeline, const DemoClock& clock);
  void attach(dds::WaitsetLoop& loop);
  const PickupStats& stats() const { return stats_; }
  const evaluation::PickupJudge& judge() const { return judge_; }
  /// The same judge without the model's condition: did the hands pick the true sheet up,
  /// whatever the tracking showed (tells control failures from tracking failures).
  const evaluation::PickupJudge& truth_judge() const { return truth_judge_; }

 private:
  void on_world(const sim::WorldState& world);
  void on_task(const robot::TaskState& state);

  const markers::SheetLayout& layout_;
  std::string robot_id_;
  const PipelineObserver& pipeline_;
  const DemoClock& clock_;
  dds::Topic<dds::TaskStateMsg> task_topic_;
  dds::Topic<dds::RobotStateMsg> robot_topic_;
  dds::Reader<dds::TaskStateMsg> task_reader_;
  dds::Reader<dds::RobotStateMsg> robot_reader_;
  evaluation::PickupJudge judge_, truth_judge_;
  PickupStats stats_;
};

}  // namespace papertrack::demo
