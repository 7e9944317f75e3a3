#include "demo_plan.hpp"

#include <string>

namespace papertrack::demo {

std::vector<process::ServiceSpec> demo_services(const DemoOptions& options,
                                                const geometry::CameraRig& rig) {
  auto with_dds = [&](std::vector<std::string> a, std::string_view role) {
    const std::vector<std::string> dds = options.dds_for(role).as_args();
    a.insert(a.end(), dds.begin(), dds.end());
    return a;
  };
  const bool pickup = options.task == DemoTask::kPickup;
  const std::string seed = std::to_string(options.seed);
  std::vector<process::ServiceSpec> services;
  std::vector<std::string> sim_args{"run"};
  if (pickup) {
    sim_args.insert(sim_args.end(), {"--robot", "--robot-id", kPickupRobotId, "--seed", seed});
  } else {
    sim_args.insert(sim_args.end(), {"--scenario", options.scenario, "--seed", seed, "--loop"});
    if (options.hands) sim_args.push_back("--hands");
    if (options.hide) sim_args.insert(sim_args.end(), {"--hide", *options.hide});
  }
  // The world films with the cameras the captures are calibrated as.
  std::vector<std::string> rig_args;
  if (options.rig_folder) rig_args = {"--rig", *options.rig_folder};
  sim_args.insert(sim_args.end(), rig_args.begin(), rig_args.end());
  services.push_back({"sim", "local", "papertrack-sim", with_dds(sim_args, "robot"),
                      process::RestartPolicy::kOnFailure});
  for (const auto& camera : rig.cameras()) {
    std::vector<std::string> capture_args{
        "--camera",      camera.id(), "--source", "synthetic", "--rate",
        options.rate_hz, "--seed",    seed,       "--preload", std::to_string(options.preload)};
    capture_args.insert(capture_args.end(), rig_args.begin(), rig_args.end());
    services.push_back({"capture-" + camera.id(), "local", "papertrack-capture",
                        with_dds(capture_args, "capture"), process::RestartPolicy::kOnFailure});
  }
  std::vector<std::string> modeller_args{"--model", options.model};
  if (options.max_age_s)
    modeller_args.insert(modeller_args.end(), {"--max-age", *options.max_age_s});
  services.push_back({"modeller", "local", "papertrack-modeller",
                      with_dds(modeller_args, "modeller"), process::RestartPolicy::kOnFailure});
  if (options.standby) {
    modeller_args.insert(modeller_args.end(), {"--ownership-strength", kStandbyStrength});
    services.push_back({"modeller-standby", "local", "papertrack-modeller",
                        with_dds(modeller_args, "modeller"), process::RestartPolicy::kOnFailure});
  }
  if (pickup)
    services.push_back({"task", "local", "papertrack-task",
                        with_dds({"--robot", kPickupRobotId, "--clock", "robot", "--exit-when-done",
                                  "--status-period", "5"},
                                 "task"),
                        process::RestartPolicy::kNever});
  return services;
}

}  // namespace papertrack::demo
