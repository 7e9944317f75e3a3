// papertrack-sim: the synthetic world offline (docs/services/sim.md). `list` names the scenarios;
// `render` films one with every camera of a rig and writes the frames, the rig, the layout and the
// ground truth; `mosaic` writes one moment as every camera sees it, side by side, in one PNG.
//
// Exit codes: 0 success, 1 runtime failure (bad rig or layout file, cannot write), 2 usage error.

#include <cstdio>
#include <iostream>
#include <limits>
#include <string>

#include "live.hpp"
#include "mosaic.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/sim/scenario.hpp"
#include "render_calibration.hpp"
#include "render_sequence.hpp"
#include "robot_live.hpp"
#include "sim_flags.hpp"

namespace {

namespace cli = papertrack::cli;
namespace sim = papertrack::sim;
namespace tool = papertrack::sim_tool;

constexpr const char* kUsage =
    "Usage: papertrack-sim list\n"
    "       papertrack-sim render --scenario NAME --out DIR [--frames N] [--seed S] [--rig DIR]\n"
    "                             [--layout FILE] [--hands] [--hide FRACTION] [--fps HZ]\n"
    "       papertrack-sim calibration --out DIR [--frames N] [--seed S] [--rig DIR|random:SEED]\n"
    "                             [--layout FILE]\n"
    "       papertrack-sim mosaic --scenario NAME --out FILE.png [--seed S] [--time T]\n"
    "                             [--camera ID] [--scale F] [--columns N] [--detections]\n"
    "                             [--noise] [--hands] [--rig DIR] [--layout FILE]\n"
    "list    the scenarios, one a line: name and what it shows\n"
    "render  films the scenario with every camera of the rig at the rig's frame rate (frame k\n"
    "        at t = k / rate) and writes DIR/<camera>/<frame:06d>.png, DIR/rig/ (the rig's\n"
    "        calibration files), DIR/layout.json and DIR/gt.json (ground truth, docs/sim.md).\n"
    "        The same arguments give the same files.\n"
    "  --scenario NAME  one of `papertrack-sim list`\n"
    "  --out DIR        output folder (created; earlier frames in its camera folders go)\n"
    "  --frames N       frames per camera, 1..1000 (default 1)\n"
    "  --seed S         seed of the scenario's random draws and of the sensor noise (default 1)\n"
    "  --rig DIR        calibration folder (default deploy/rig/default, or the built-in default\n"
    "                   rig, which is the same, when that folder is not here)\n"
    "  --layout FILE    the sheet's layout.json (papertrack-sheet; default the A4 5 x 6 sheet)\n"
    "  --hands          add the scenario's own hands (docs/sim.md, \"Hands\")\n"
    "  --hide FRACTION  add hands that hide this share (0..1) of the markers some camera sees\n"
    "  --fps HZ         frame rate instead of the rig's\n"
    "calibration  the sheet on a flat board in N random poses (--frames, default 25) in front\n"
    "        of the rig, with the cameras' blur and noise, for papertrack-calibrate: writes\n"
    "        DIR/<camera>/<frame:06d>.png (frame 000000: the sheet flat on the table, centred,\n"
    "        long edge along x), DIR/rig/ (the true rig), DIR/layout.json, DIR/poses.json\n"
    "        (the sheet's true poses). --rig random:SEED: a random five-camera rig with other\n"
    "        lenses and stronger distortion (docs/calibration.md)\n"
    "mosaic  renders the scenario at one time with every camera of the rig (or one, --camera) and\n"
    "        writes the views side by side, scaled, as one PNG (docs/sim.md, \"Pictures\")\n"
    "  --time T         seconds into the scenario (default: the middle of a timed one, else 0)\n"
    "  --camera ID      only this camera's view\n"
    "  --scale F        each view's scale, 0.05..1 (default 0.25)\n"
    "  --columns N      views per row, 1..10 (default 3)\n"
    "  --detections     run the detector and draw what it finds (a colour picture)\n"
    "  --noise          keep the cameras' sensor noise (off by default: smaller files)\n"
    "  --help           this text\n";

// Each command takes its own flags only (sim_flags.hpp); the parser knows the union of them.
int list(const cli::Args& args) {
  if (args.positional().size() > 1) {
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  }
  for (const std::string& name : sim::scenario_names()) {
    std::printf("%-12s %s\n", name.c_str(), sim::scenario_description(name).c_str());
  }
  return 0;
}

int render(const cli::Args& args) {
  if (args.positional().size() > 1) {
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  }
  tool::reject_flags(
      args, "render",
      {"--time", "--camera", "--scale", "--columns", "--detections", "--noise", "--robot",
       "--sheet-x", "--sheet-y", "--sheet-yaw-deg", "--curl", "--robot-id"});
  tool::RenderJob job;
  job.scenario = tool::scenario_flag(args);
  job.out = args.required("--out");
  if (job.out.empty()) throw cli::UsageError("--out needs a folder name");
  job.frames = args.integer("--frames", 1, 1, 1000);  // gt.json holds them all, in memory too
  job.seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  job.rig = tool::path_flag(args, "--rig", "a folder name");
  job.layout = tool::path_flag(args, "--layout", "a file name");
  job.hands = args.has("--hands");
  if (args.has("--hide")) job.hide_fraction = args.number("--hide", 0.0, 0.0, 1.0);
  if (args.has("--fps")) job.fps = args.number("--fps", 15.0, 0.1, 1000.0);

  const tool::RenderSummary s = tool::render_sequence(job);
  std::printf("papertrack-sim: %s (seed %u): %d frames x %d cameras at %g Hz from %s -> %s\n",
              job.scenario.c_str(), job.seed, s.frames, s.cameras, s.rate_hz, s.rig_source.c_str(),
              job.out.string().c_str());
  if (s.hidden_fraction) {
    std::printf("papertrack-sim: %d extra hands hide %.0f %% of the seen markers (asked %.0f %%)\n",
                s.extra_hands, 100 * *s.hidden_fraction, 100 * *job.hide_fraction);
  }
  std::printf("papertrack-sim: gt.json %.1f MB, %.1f s\n", static_cast<double>(s.gt_bytes) / 1e6,
              s.seconds);
  return 0;
}

int calibration(const cli::Args& args) {
  if (args.positional().size() > 1) {
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  }
  tool::reject_flags(args, "calibration",
                     {"--scenario", "--hands", "--hide", "--fps", "--time", "--camera", "--scale",
                      "--columns", "--detections", "--noise"});
  tool::CalibrationRenderJob job;
  job.out = args.required("--out");
  if (job.out.empty()) throw cli::UsageError("--out needs a folder name");
  job.poses = args.integer("--frames", 25, 1, 1000);
  job.seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  if (const auto rig = args.value("--rig")) {
    if (rig->empty()) throw cli::UsageError("--rig needs a folder name or random:SEED");
    job.rig = *rig;
  }
  job.layout = tool::path_flag(args, "--layout", "a file name");
  const tool::CalibrationRenderSummary s = tool::render_calibration(job);
  std::printf(
      "papertrack-sim: calibration (seed %u): %d frames x %d cameras from %s -> %s, %.1f s\n",
      job.seed, s.frames, s.cameras, s.rig_source.c_str(), job.out.string().c_str(), s.seconds);
  return 0;
}

int mosaic(const cli::Args& args) {
  if (args.positional().size() > 1) {
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  }
  tool::reject_flags(args, "mosaic",
                     {"--frames", "--hide", "--fps", "--robot", "--sheet-x", "--sheet-y",
                      "--sheet-yaw-deg", "--curl", "--robot-id"});
  tool::MosaicJob job;
  job.scenario = tool::scenario_flag(args);
  job.out = args.required("--out");
  if (job.out.empty() || job.out.extension() != ".png")
    throw cli::UsageError("--out needs a file name ending in .png");
  job.seed =
      static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
  if (args.has("--time")) job.time_s = args.number("--time", 0.0, 0.0, 1e6);
  if (const auto camera = args.value("--camera")) {
    if (camera->empty()) throw cli::UsageError("--camera needs a camera id");
    job.camera = *camera;
  }
  job.scale = args.number("--scale", 0.25, 0.05, 1.0);
  job.columns = args.integer("--columns", 3, 1, 10);
  job.rig = tool::path_flag(args, "--rig", "a folder name");
  job.layout = tool::path_flag(args, "--layout", "a file name");
  job.hands = args.has("--hands");
  job.detections = args.has("--detections");
  job.noise = args.has("--noise");
  const tool::MosaicSummary s = tool::render_mosaic(job);
  std::printf("papertrack-sim: %s (seed %u) at t = %g s: %d views -> %s (%dx%d, %.0f KB)",
              job.scenario.c_str(), job.seed, s.time_s, s.views, job.out.string().c_str(),
              s.width_px, s.height_px, static_cast<double>(s.bytes) / 1e3);
  if (job.detections) std::printf(", %d markers found", s.markers_found);
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-sim", [&] {
    const cli::Args args(
        argc, argv, {"--scenario",      "--frames",    "--seed",          "--out",      "--rig",
                     "--layout",        "--hide",      "--fps",           "--time",     "--camera",
                     "--scale",         "--columns",   "--rate",          "--duration", "--domain",
                     "--config",        "--partition", "--status-period", "--sheet-x",  "--sheet-y",
                     "--sheet-yaw-deg", "--curl",      "--robot-id"},
        {"--hands", "--detections", "--noise", "--loop", "--robot"});
    if (args.help()) {
      std::cout << kUsage << tool::kLiveUsage << tool::kRobotUsage << tool::kLiveHelp
                << tool::kRobotHelp;
      return 0;
    }
    if (args.positional().empty())
      throw cli::UsageError("expected a command: list, render, calibration, mosaic or run");
    const std::string& command = args.positional().front();
    if (command == "list") return list(args);
    if (command == "render") return render(args);
    if (command == "mosaic") return mosaic(args);
    if (command == "calibration") return calibration(args);
    if (command == "run") return tool::run_live(args);
    throw cli::UsageError("unknown command '" + command +
                          "' (list, render, calibration, mosaic or run)");
  });
}
