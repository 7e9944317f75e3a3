// papertrack-rig: writes the default camera rig, and measures how well a rig sees a sheet
// (docs/rig.md).
//
// Exit codes: 0 success, 1 runtime failure (bad rig files, cannot write), 2 usage error.

#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>

#include "papertrack/cli/args.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/geometry/rig_coverage.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace {

namespace cli = papertrack::cli;
namespace pg = papertrack::geometry;
namespace pm = papertrack::markers;

constexpr const char* kUsage =
    "Usage: papertrack-rig make --out DIR [--design default|pickup] [--fps 15|30]\n"
    "       papertrack-rig check DIR\n"
    "make   writes a designed rig (five cameras, docs/rig.md) to DIR: cam0.yaml .. cam4.yaml\n"
    "       and rig.yaml; the files are the same on every run.\n"
    "  --out DIR    output folder (created; must not hold other cameras' files)\n"
    "  --design D   default: the ceiling rig over the table (deploy/rig/default); pickup: cam0\n"
    "               over the table and four cameras on the space a held sheet hangs in\n"
    "               (deploy/rig/pickup)\n"
    "  --fps N      frame rate the cameras run at, 15 or 30 (default 15)\n"
    "check  loads the rig in DIR and reports, for an A4 sheet with the standard 5 x 6 markers\n"
    "       lying anywhere in the rig's workspace (rig.yaml), how many cameras see it whole and\n"
    "       how tall its markers appear (min / median / max, px).\n"
    "  --help       this text\n";

pg::FlatSheet standard_sheet() {
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  pg::FlatSheet sheet;
  sheet.width_m = layout.spec().width_mm / 1000;
  sheet.height_m = layout.spec().height_mm / 1000;
  for (const pm::PlacedMarker& m : layout.markers()) {
    sheet.marks.push_back({m.origin_mm.x / 1000, m.origin_mm.y / 1000,
                           (m.origin_mm.x + m.width_mm) / 1000,
                           (m.origin_mm.y + m.height_mm) / 1000});
  }
  return sheet;
}

std::string spread(const pg::Spread& s) {
  char text[96];
  std::snprintf(text, sizeof text, "%.1f / %.1f / %.1f", s.min, s.median, s.max);
  return text;
}

int make(const cli::Args& args) {
  if (args.positional().size() > 1) {
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  }
  const std::string out = args.required("--out");
  if (out.empty()) throw cli::UsageError("--out needs a folder name");
  const int fps = args.integer("--fps", 15, 1, 1000);
  if (fps != 15 && fps != 30) {
    throw cli::UsageError("--fps must be 15 or 30, got " + *args.value("--fps"));
  }
  const std::string design = args.value("--design").value_or("default");
  if (design != "default" && design != "pickup")
    throw cli::UsageError("--design must be default or pickup, got '" + design + "'");
  const pg::CameraRig rig =
      design == "pickup" ? pg::make_pickup_rig(fps) : pg::make_default_rig(fps);
  pg::save_rig(rig, out);
  std::cout << "papertrack-rig: wrote the " << design << " rig, " << rig.size() << " cameras at "
            << fps << " Hz, to " << out << '\n';
  return 0;
}

double percent(std::size_t part, std::size_t whole) {
  return 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

int check(const cli::Args& args) {
  if (args.positional().size() != 2) throw cli::UsageError("check needs one rig folder");
  const std::string folder = args.positional()[1];
  const pg::CameraRig rig = pg::load_rig(folder);
  if (!rig.workspace()) {
    throw std::runtime_error(folder + "/rig.yaml: workspace_x_m, workspace_y_m: needed by check");
  }
  const pg::FlatSheet sheet = standard_sheet();
  const pg::CoverageOptions options;
  const auto placements = pg::sample_placements(*rig.workspace(), sheet, 13, 36, 5000, 1);
  const pg::CoverageReport r = pg::measure_coverage(rig, sheet, placements, options);
  std::cout << "A4 placements: " << r.placements << " (13 x 13 grid x 36 yaws + 5000 random)\n"
            << "fewest cameras seeing a sheet whole: " << r.min_full_views << '\n'
            << "good views (whole sheet, every marker " << options.band_min_px << ".."
            << options.band_max_px << " px): fewest " << r.min_good_views << '\n';
  for (std::size_t n = 0; n < r.placements_by_good_views.size(); ++n) {
    std::printf("  %zu good views: %zu placements (%.2f %%)\n", n, r.placements_by_good_views[n],
                percent(r.placements_by_good_views[n], r.placements));
  }
  std::printf("worst placement: centre (%.3f, %.3f) m, yaw %.0f deg\n", r.worst.x_m, r.worst.y_m,
              r.worst.yaw_rad * 180 / std::numbers::pi);
  std::cout << "marker height, px (min / median / max)\n"
            << "  all whole views:       " << spread(r.mark_heights_full_px) << '\n'
            << "  good views:            " << spread(r.mark_heights_good_px) << '\n'
            << "  second-best view's smallest marker, per placement: "
            << spread(r.per_placement_second_best_min_px) << '\n';
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const pg::CameraCoverage& cc = r.cameras[c];
    std::printf("  %-6s sees %5.1f %% whole, %5.1f %% good; markers %s px\n", rig[c].id().c_str(),
                percent(cc.full_views, r.placements), percent(cc.good_views, r.placements),
                spread(cc.mark_heights_px).c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-rig", [&] {
    const cli::Args args(argc, argv, {"--out", "--fps", "--design"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    if (args.positional().empty()) throw cli::UsageError("expected a command: make or check");
    const std::string& command = args.positional().front();
    if (command == "make") return make(args);
    if (command == "check") return check(args);
    throw cli::UsageError("unknown command '" + command + "' (make or check)");
  });
}
