#include "demo_observers.hpp"

#include <algorithm>

#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/evaluation/model_error.hpp"

namespace papertrack::demo {

// ---- PipelineStats

const sim::WorldState* PipelineStats::world_for(std::int64_t data_time_ns) const {
  const sim::WorldState* best = nullptr;
  for (const auto& [t, w] : worlds)
    if (t <= data_time_ns || best == nullptr) best = &w;
  return best;
}

int PipelineStats::markers_seen() const {
  int total = 0;
  for (const auto& [id, t] : cameras)
    total += t.markers;
  return total;
}

std::string PipelineStats::best_camera() const {
  std::string best;
  int most = -1;
  for (const auto& [id, t] : cameras)
    if (t.markers > most) {
      most = t.markers;
      best = id;
    }
  return best;
}

// ---- PipelineObserver

PipelineObserver::PipelineObserver(const dds::Participant& participant,
                                   const dds::Subscriber& subscriber,
                                   const geometry::CameraRig& rig, const DemoClock& clock)
    : clock_(clock),
      paper2d_topic_(participant),
      paper3d_topic_(participant),
      world_topic_(participant),
      paper2d_reader_(subscriber, paper2d_topic_),
      paper3d_reader_(subscriber, paper3d_topic_),
      world_reader_(subscriber, world_topic_) {
  for (const auto& c : rig.cameras())
    stats_.cameras[c.id()];
}

void PipelineObserver::attach(dds::WaitsetLoop& loop) {
  loop.on_data(paper2d_reader_, [this](const dds::Paper2DMsg& m, const dds::SampleInfo& info) {
    auto it = stats_.cameras.find(std::string(dds::text(m.camera_id)));
    if (it == stats_.cameras.end()) return;
    CameraTrack& t = it->second;
    ++t.samples;
    const double now_s = clock_.seconds();
    if (!t.first_frame) {
      t.first_frame = m.frame_number;
      t.first_arrival_s = now_s;
    }
    t.last_arrival_s = now_s;
    if (!t.period_started) {
      t.period_start_frame = m.frame_number;
      t.period_started = true;
    }
    t.last_frame = m.frame_number;
    t.markers = static_cast<int>(m.markers._length);
    // For the latency by leg; a second of frames is more than any update waits for.
    t.arrival_ns[m.frame_number] = info.arrival_ns;
    while (t.arrival_ns.size() > 64)
      t.arrival_ns.erase(t.arrival_ns.begin());
  });
  loop.on_data(world_reader_, [this](const dds::WorldStateMsg& m, const dds::SampleInfo& info) {
    stats_.worlds.emplace_back(info.source_time_ns, dds::to_sim_world(m));
    while (stats_.worlds.size() > 90)
      stats_.worlds.pop_front();
    if (world_listener_) world_listener_(stats_.worlds.back().second);
  });
  loop.on_data(paper3d_reader_, [this](const dds::Paper3DMsg& m, const dds::SampleInfo& info) {
    PipelineStats& s = stats_;
    ++s.paper3d_samples;
    if (!m.initialised) return;
    if (!s.first_paper3d_s) s.first_paper3d_s = clock_.seconds();
    // Every frame this update took in, from its capture; a modeller that lists none: the newest.
    auto add_latency = [&](std::int64_t capture_ns) {
      const double latency_ms = static_cast<double>(info.arrival_ns - capture_ns) * 1e-6;
      s.latencies_ms.push_back(latency_ms);
      s.period_latencies_ms.push_back(latency_ms);
    };
    for (const auto& frame : dds::elements(m.frames)) {
      add_latency(frame.capture_time_ns);
      // Split at the frame's Paper2D arriving here: capture -> Paper2D, Paper2D -> Paper3D.
      const auto track = s.cameras.find(std::string(dds::text(frame.camera_id)));
      if (track == s.cameras.end()) continue;
      const auto arrival = track->second.arrival_ns.find(frame.frame_number);
      if (arrival == track->second.arrival_ns.end()) continue;
      s.detection_leg_ms.push_back(static_cast<double>(arrival->second - frame.capture_time_ns) *
                                   1e-6);
      s.model_leg_ms.push_back(static_cast<double>(info.arrival_ns - arrival->second) * 1e-6);
    }
    if (m.frames._length == 0) add_latency(m.data_time_ns);
    ++s.initialised_samples;
    if (!s.period_has_update) {
      s.period_first_update = m.update_number;
      s.period_has_update = true;
    }
    s.last_update = m.update_number;
    // The newest, converted (the loaned sample goes when the handler returns).
    s.model = TrackedModel{dds::to_paper_state(m), m.data_time_ns, info.arrival_ns};
  });
}

// ---- PickupStats

std::optional<double> PickupStats::task_start_world_s() const {
  if (entries.empty()) return std::nullopt;
  return entries.front().world_s;
}

// ---- PickupObserver

PickupObserver::PickupObserver(const dds::Participant& participant,
                               const dds::Subscriber& subscriber,
                               const markers::SheetLayout& layout, std::string robot_id,
                               PipelineObserver& pipeline, const DemoClock& clock)
    : layout_(layout),
      robot_id_(std::move(robot_id)),
      pipeline_(pipeline),
      clock_(clock),
      task_topic_(participant),
      robot_topic_(participant),
      task_reader_(subscriber, task_topic_),
      robot_reader_(subscriber, robot_topic_) {
  pipeline.on_world([this](const sim::WorldState& world) { on_world(world); });
}

void PickupObserver::attach(dds::WaitsetLoop& loop) {
  loop.on_data(task_reader_, [this](const dds::TaskStateMsg& m, const dds::SampleInfo&) {
    if (dds::why_malformed(m)) return;  // the controller checks what it writes
    on_task(dds::to_task_state(m));
  });
  loop.on_data(robot_reader_, [this](const dds::RobotStateMsg& m, const dds::SampleInfo&) {
    if (dds::text(m.robot_id) != robot_id_ || dds::why_malformed(m)) return;
    stats_.robot = dds::to_robot_state(m);
  });
}

void PickupObserver::on_task(const robot::TaskState& state) {
  // A new controller (its count from 1) or a later transition: a state entered. The periodic
  // re-sends of the same state only update the newest.
  const bool entered = !stats_.task || state.transitions != stats_.task->transitions;
  stats_.task = state;
  if (!entered) return;
  StateEntry entry;
  entry.state = state;
  entry.world_s = stats_.newest_world_s;
  entry.demo_s = clock_.seconds();
  const PipelineStats& pipeline = pipeline_.stats();
  entry.camera = pipeline.best_camera();
  if (!pipeline.worlds.empty()) entry.world = pipeline.worlds.back().second;
  if (pipeline.model) {
    entry.model = pipeline.model->state;
    const sim::WorldState* truth = pipeline.world_for(pipeline.model->data_time_ns);
    if (truth && !entry.model->surface.nodes_m.empty()) {
      try {
        entry.model_rms_mm =
            evaluation::model_error(*entry.model, truth->sheet, layout_).surface_rms_mm;
      } catch (const std::exception&) {  // a model that does not fit the layout: not judged
      }
    }
  }
  stats_.entries.push_back(std::move(entry));
}

void PickupObserver::on_world(const sim::WorldState& world) {
  ++stats_.world_samples;
  stats_.newest_world_s = world.time_s;
  if (!stats_.robot) return;  // the judge needs the hands
  const PipelineStats& pipeline = pipeline_.stats();
  evaluation::PickupSample sample;
  sample.time_s = world.time_s;
  sample.truth = &world.sheet;
  sample.robot = &*stats_.robot;
  // Without a model yet the sheet cannot count as tracked: an empty, uninitialised one.
  static const models::PaperState kNoModel;
  sample.model = pipeline.model ? &pipeline.model->state : &kNoModel;
  const bool was_success = judge_.verdict().success;
  const evaluation::PickupVerdict& verdict = judge_.add(sample, layout_);
  evaluation::PickupSample truth_only = sample;
  truth_only.model = nullptr;
  const bool truth_held = truth_judge_.add(truth_only, layout_).not_held_because.empty();
  if (verdict.success && !was_success) stats_.judge_success_demo_s = clock_.seconds();
  bool left_holding = false;
  for (const robot::HandState& h : stats_.robot->hands)
    if (h.hand == robot::HandSide::kLeft) left_holding = h.holding;
  double highest_m = 0.0;
  for (const Eigen::Vector3d& node : world.sheet.nodes_m)
    highest_m = std::max(highest_m, node.z());
  stats_.judged.push_back({world.time_s, evaluation::lowest_point_m(world.sheet), highest_m,
                           left_holding, verdict.not_held_because.empty(), truth_held});
}

}  // namespace papertrack::demo
