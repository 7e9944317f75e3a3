#include "demo_options.hpp"

#include <algorithm>
#include <limits>

#include "papertrack/models/make_model.hpp"
#include "papertrack/sim/scenario.hpp"

namespace papertrack::demo {

DemoOptions parse_demo_options(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument " + args.positional()[0]);
  DemoOptions o;
  if (const auto task = args.value("--task")) {
    if (*task != "pickup") throw cli::UsageError("unknown task '" + *task + "' (pickup)");
    o.task = DemoTask::kPickup;
  }
  const bool pickup = o.task == DemoTask::kPickup;
  if (!pickup)
    for (const char* flag : {"--result", "--stop-after-state"})
      if (args.has(flag)) throw cli::UsageError(std::string(flag) + " needs --task pickup");
  if (pickup)
    for (const char* flag : {"--scenario", "--hands", "--hide", "--preload"})
      if (args.has(flag))
        throw cli::UsageError(std::string(flag) + " is for the scripted worlds, not --task pickup");
  o.out = args.value("--out").value_or(o.out.string());
  o.duration_s = args.number("--duration", pickup ? kPickupDuration_s : 15.0, 1.0, 86400.0);
  o.scenario = args.value("--scenario").value_or(o.scenario);
  const auto names = sim::scenario_names();
  if (std::find(names.begin(), names.end(), o.scenario) == names.end())
    throw cli::UsageError("unknown scenario '" + o.scenario + "' (papertrack-sim list)");
  o.model = args.value("--model").value_or(o.model);
  if (!models::model_kind_from_name(o.model))
    throw cli::UsageError("unknown model '" + o.model + "' (softmax, physics or isometric)");
  o.seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  args.number("--rate", 15.0, 0.5, 60.0);
  o.rate_hz = args.value("--rate").value_or(o.rate_hz);
  if (const auto rig = args.value("--rig")) {
    if (rig->empty()) throw cli::UsageError("--rig needs a folder");
    o.rig_folder = *rig;
  }
  o.hands = args.has("--hands");
  if (args.has("--hide")) {
    args.number("--hide", 0.0, 0.0, 1.0);
    o.hide = args.value("--hide");
  }
  if (args.has("--max-age")) {
    args.number("--max-age", 0.1, 0.001, 10.0);
    o.max_age_s = args.value("--max-age");
  }
  o.preload = args.integer("--preload", 0, 0, 1000);
  o.quiet = args.has("--quiet");
  o.standby = args.has("--standby");
  o.dds = service::dds_flags(args);
  o.secure = args.has("--secure");
  if (const auto dir = args.value("--secure-dir")) {
    if (!o.secure) throw cli::UsageError("--secure-dir needs --secure");
    if (dir->empty()) throw cli::UsageError("--secure-dir needs a folder");
    o.secure_dir = *dir;
  }
  if (o.secure && o.dds.config_file)
    throw cli::UsageError("--secure gives every process its role's configuration: no --config");
  if (o.secure && o.dds.domain_id > kMaxSecureDomainId)
    throw cli::UsageError("--secure needs a domain id up to " + std::to_string(kMaxSecureDomainId) +
                          " (DDS Security's governance)");
  if (const auto result = args.value("--result")) {
    if (result->empty()) throw cli::UsageError("--result needs a file name");
    o.result_file = *result;
  }
  if (const auto state = args.value("--stop-after-state")) {
    if (state->empty()) throw cli::UsageError("--stop-after-state needs a state path");
    o.stop_after_state = *state;
  }
  return o;
}

service::DdsFlags DemoOptions::dds_for(std::string_view role) const {
  service::DdsFlags flags = dds;
  if (secure && secure_dir)
    flags.config_file = (*secure_dir / (std::string(role) + ".xml")).string();
  return flags;
}

}  // namespace papertrack::demo
