#include "live.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "pacer.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/process/stop_signal.hpp"
#include "papertrack/sim/hiding.hpp"
#include "papertrack/sim/scenario.hpp"
#include "robot_live.hpp"
#include "service_support.hpp"
#include "sim_flags.hpp"

namespace papertrack::sim_tool {
namespace {

std::size_t node_count(const sim::Scenario& scenario) {
  return scenario.at(0.0).sheet.nodes_m.size();
}

/// The scenario with a mesh that fits WorldState's bound (kMaxNodes): the default spacing (4 mm:
/// 54 x 76 = 4104 nodes for A4, just over it) is widened as little as needed.
std::unique_ptr<sim::Scenario> scenario_for_the_wire(const std::string& name, std::uint32_t seed,
                                                     sim::ScenarioOptions options) {
  auto scenario = sim::make_scenario(name, seed, options);
  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::size_t n = node_count(*scenario);
    if (n <= dds::kMaxNodes) return scenario;
    const sim::SheetMesh mesh = scenario->at(0.0).sheet;
    const double spacing_mm =
        std::max(mesh.width_mm / (mesh.cols - 1), mesh.height_mm / (mesh.rows - 1));
    options.node_spacing_mm =
        spacing_mm * std::sqrt(static_cast<double>(n) / static_cast<double>(dds::kMaxNodes)) * 1.03;
    scenario = sim::make_scenario(name, seed, options);
  }
  throw std::runtime_error("scenario " + name + ": its mesh does not fit the WorldState topic (" +
                           std::to_string(dds::kMaxNodes) + " nodes)");
}

}  // namespace

int run_live(const cli::Args& args) {
  if (args.has("--robot")) return run_robot(args);
  if (args.positional().size() > 1)
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  reject_flags(
      args, "run",
      {"--out", "--frames", "--fps", "--time", "--camera", "--scale", "--columns", "--detections",
       "--noise", "--sheet-x", "--sheet-y", "--sheet-yaw-deg", "--curl", "--robot-id"});
  const std::string name = scenario_flag(args);
  const auto seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  const double rate_hz = args.number("--rate", 30.0, 0.1, 1000.0);
  const double duration_s = args.number("--duration", 0.0, 0.0, 1e9);
  const double status_period_s = args.number("--status-period", 5.0, 0.0, 3600.0);
  const service::DdsFlags flags = service::dds_flags(args);
  const bool loop = args.has("--loop");
  const markers::SheetLayout layout = service::load_layout(args.value("--layout"));
  const geometry::CameraRig rig = service::load_rig(args.value("--rig"));

  sim::ScenarioOptions options;
  options.paper_width_mm = layout.spec().width_mm;
  options.paper_height_mm = layout.spec().height_mm;
  options.with_hands = args.has("--hands");
  if (rig.workspace()) options.workspace = *rig.workspace();
  std::unique_ptr<sim::Scenario> scenario = scenario_for_the_wire(name, seed, options);
  if (args.has("--hide")) {
    const double fraction = args.number("--hide", 0.0, 0.0, 1.0);
    const sim::HidingPlan plan =
        sim::plan_hands_to_hide(*scenario, layout, rig.cameras(), fraction, seed);
    std::printf("papertrack-sim run: %zu hands hide %.0f %% of the seen markers (asked %.0f %%)\n",
                plan.hands.size(), 100 * plan.hidden_fraction, 100 * fraction);
    scenario = sim::with_hands_on_sheet(std::move(scenario), plan.hands);
  }

  process::StopSignal stop;
  dds::Participant participant = dds::Participant::create(flags.domain_config(), "papertrack-sim");
  dds::Publisher publisher(participant, flags.partitions);
  dds::Topic<dds::WorldStateMsg> topic(participant);
  dds::Writer<dds::WorldStateMsg> writer(publisher, topic);
  const sim::WorldState first = scenario->at(0.0);
  std::printf(
      "papertrack-sim run: %s (seed %u, %s), %dx%d nodes, %zu hands, %g states/s -> DDS "
      "domain %d (%s)\n",
      name.c_str(), seed,
      scenario->duration_s() > 0 ? (std::to_string(scenario->duration_s()) + " s").c_str()
                                 : "static",
      first.sheet.cols, first.sheet.rows, first.hands.size(), rate_hz, flags.domain_id,
      flags.domain_config().description.c_str());
  std::fflush(stdout);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  Pacer pacer(start, rate_hz);
  auto last_status = start;
  std::uint64_t step = 0, period_steps = 0;
  while (!stop.requested()) {
    const auto now = Clock::now();
    const double t_s = std::chrono::duration<double>(now - start).count();
    if (duration_s > 0 && t_s >= duration_s) break;
    // --loop: a timed scenario runs forwards, then backwards, and again (no jump at its ends).
    double world_t_s = t_s;
    if (loop && scenario->duration_s() > 0) {
      const double d = scenario->duration_s();
      world_t_s = d - std::abs(std::fmod(t_s, 2 * d) - d);
    }
    sim::WorldState world = scenario->at(world_t_s);
    world.time_s = t_s;
    writer.write(*dds::to_world_state(world, step));
    ++step;
    ++period_steps;
    if (status_period_s > 0 &&
        now - last_status >= std::chrono::duration<double>(status_period_s)) {
      const double since_s = std::chrono::duration<double>(now - last_status).count();
      std::printf("papertrack-sim run: t = %.1f s, %.1f states/s, %u readers\n", t_s,
                  static_cast<double>(period_steps) / since_s, writer.matched_readers());
      std::fflush(stdout);
      period_steps = 0;
      last_status = now;
    }
    pacer.wait(stop);
  }
  std::printf("papertrack-sim run: stopped after %llu states%s\n",
              static_cast<unsigned long long>(step), stop.requested() ? " (signal)" : "");
  return 0;
}

}  // namespace papertrack::sim_tool
