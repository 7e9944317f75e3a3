// papertrack: the umbrella command (docs/services/papertrack.md). `papertrack demo` is the
// README's main job: the whole system on the synthetic world; `papertrack launch` starts the
// services of a launch plan.

#include <iostream>

#include "demo.hpp"
#include "demo_options.hpp"
#include "launch.hpp"
#include "papertrack/cli/args.hpp"

namespace {

using namespace papertrack;

constexpr std::string_view kUsage =
    R"(Usage: papertrack demo [--duration S] [--scenario NAME] [--seed N] [--model KIND] [--rate HZ]
                       [--hands] [--hide F] [--max-age S] [--preload N] [--rig DIR] [--out DIR]
                       [--domain N] [--config FILE] [--partition P] [--quiet] [--standby]
                       [--secure [--secure-dir DIR]]
       papertrack demo --task pickup [--seed N] [--model KIND] [--duration S] [--rate HZ]
                       [--max-age S] [--result FILE] [--stop-after-state PATH] [--rig DIR]
                       [--out DIR]
                       [--domain N] [--config FILE] [--partition P] [--quiet] [--standby]
                       [--secure [--secure-dir DIR]]
       papertrack launch FILE [--host NAME] [--duration S] [--log-dir DIR]
demo runs the whole system on the synthetic world over loopback DDS: papertrack-sim run (the
world), one papertrack-capture per camera of the default rig (synthetic, rendering the live
world) and papertrack-modeller, prints a status line every second (per-camera frame rate and
markers seen, model rate, end-to-end latency from capture to Paper3D, surface error against the
world's truth), stops after S seconds (default 15) or on Ctrl-C, and writes DIR/cameras.png (the
camera views with the detections drawn) and DIR/model_vs_truth.png (the tracked model beside the
ground truth, and its error per node). DIR defaults to ./out/demo; the services' logs go to
DIR/logs. Defaults: scenario bend_grow, model physics, 15 Hz, domain 0, the built-in loopback
configuration (nothing leaves the machine). --preload N: the cameras render their first N frames
and replay them back and forth (frames that cost this host nothing, to measure the pipeline
alone; the model is then not judged against the truth). --standby: a second modeller, the hot
standby (Paper3D ownership strength 50 against the first's 100), tracks all along and takes over
when the first dies. --rig DIR: the cameras of this calibration folder instead of the default
rig, for the world and the captures (deploy/rig/pickup sees the sheet held up; docs/rig.md).
--secure: DDS Security, every process with its role's identity and
permissions (deploy/security/make_identities.sh into DIR/security, or --secure-dir DIR;
docs/security.md). Exit status 0 when the model tracked.
demo --task pickup closes the loop: papertrack-sim run --robot --seed N (two hands and a sheet
drawn from the seed), the captures, the modeller (default physics) and papertrack-task, which
picks the sheet up through RobotCommand. The status line shows the controller's state; success
is judged from the ground truth (evaluation::PickupJudge: lowest point 10 cm up, held by the left
hand alone for 2 s, model within 5 mm RMS). It ends on the judge's success, the controller's end,
on entering the state PATH (--stop-after-state, a prefix of the state path) or after S seconds
(default 150), prints one line, 'pickup: success in X s (seed N, model M)' or 'pickup: failed:
CAUSE (seed N, model M)', writes --result FILE (JSON: seed, model, success, time_to_success_s, cause,
final_state, retries, attempts, wall_s, best_hold_s, worst_model_rms_mm, ...) and
DIR/pickup_filmstrip.png, DIR/pickup_timeline.png; exit 0 only on success.
launch starts the services of a launch plan (deploy/launch/*.json) meant for host NAME (default
"local"), restarts them by their policy, and stops them all on Ctrl-C, SIGTERM or after S seconds.
)";

int run(int argc, char** argv) {
  if (argc < 2 || std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string_view verb = argv[1];
  if (verb == "launch") {
    const cli::Args args(argc - 1, argv + 1, launcher::kLaunchFlags);
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return launcher::launch(args);
  }
  if (verb == "demo") {
    const cli::Args args(argc - 1, argv + 1, demo::kDemoFlags, demo::kDemoSwitches);
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return demo::run_demo(args);
  }
  throw cli::UsageError("unknown command '" + std::string(verb) + "' (demo or launch)");
}

}  // namespace

int main(int argc, char** argv) {
  return papertrack::cli::run_main("papertrack", [&] { return run(argc, argv); });
}
