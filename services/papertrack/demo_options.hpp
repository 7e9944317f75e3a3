#pragma once
// `papertrack demo`'s command line, parsed once into a typed struct (docs/services/papertrack.md,
// "demo"). Every flag is checked here; the rest of the demo reads only DemoOptions.

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "papertrack/cli/args.hpp"
#include "service_support.hpp"

namespace papertrack::demo {

inline const std::set<std::string, std::less<>> kDemoFlags = {
    "--out",  "--duration", "--scenario",         "--seed",       "--model",   "--rate",
    "--hide", "--domain",   "--config",           "--partition",  "--max-age", "--preload",
    "--task", "--result",   "--stop-after-state", "--secure-dir", "--rig"};
inline const std::set<std::string, std::less<>> kDemoSwitches = {"--hands", "--quiet", "--standby",
                                                                 "--secure"};

/// What the demo runs: the tracking demo on a scripted world, or the closed pick-up loop.
enum class DemoTask { kTracking, kPickup };

struct DemoOptions {
  DemoTask task = DemoTask::kTracking;
  std::filesystem::path out = "out/demo";
  double duration_s = 15.0;            // tracking default; the pick-up's is kPickupDuration_s
  std::string scenario = "bend_grow";  // tracking only
  std::string model = "physics";
  std::uint32_t seed = 1;
  std::string rate_hz = "15";  // checked, passed on to the captures as given
  /// The world's and the captures' calibration folder (--rig); none: the built-in default rig.
  std::optional<std::string> rig_folder;
  bool hands = false;  // tracking: the scenario's hands
  std::optional<std::string> hide;
  std::optional<std::string> max_age_s;
  /// Cameras that replay their first N frames (tracking only): the model is then not judged.
  int preload = 0;
  bool quiet = false;
  /// A second modeller, the hot standby (ownership strength kStandbyStrength): it tracks all
  /// along and its Paper3D takes over when the first one dies (docs/dds.md, "Hot standby").
  bool standby = false;
  service::DdsFlags dds;
  /// --secure: DDS Security (docs/security.md). Every process gets its role's configuration from
  /// this folder (deploy/security/make_identities.sh's output): --secure-dir DIR as given, else
  /// made afresh in OUT/security by prepare_security (demo_security.hpp).
  bool secure = false;
  std::optional<std::filesystem::path> secure_dir;
  /// The DDS flags of a process of this role (capture, modeller, task, robot, demo): with
  /// --secure, --config names the role's configuration in secure_dir; else the demo's own flags.
  service::DdsFlags dds_for(std::string_view role) const;
  // The pick-up only:
  std::optional<std::filesystem::path> result_file;  // the run's result as JSON
  /// Ends the run once the task's active path enters this state or one inside it (a prefix of
  /// the path, e.g. "pickup/attempt/pinch/close"): a bounded closed-loop run for CI. Such a run
  /// succeeds when the state was reached.
  std::optional<std::string> stop_after_state;
};

/// Paper3D's ownership strength of the demo's standby modeller (the primary runs with the
/// modeller's default, 100).
inline constexpr const char* kStandbyStrength = "50";

/// The pick-up's default wall-clock limit: the world runs at 0.3-0.5x real time on a loaded
/// 2-core machine, and a pick-up takes about 40 s of world time.
inline constexpr double kPickupDuration_s = 150.0;

/// DDS Security's governance documents cover domain ids 0..230 (the OMG schema's bound; Cyclone
/// refuses a larger one), two fewer than plain DDS.
inline constexpr int kMaxSecureDomainId = 230;

/// Throws cli::UsageError naming the first bad flag.
DemoOptions parse_demo_options(const cli::Args& args);

}  // namespace papertrack::demo
