// papertrack-sheet: writes a printable marker sheet (docs/services/sheet.md).
//
// Exit codes: 0 success, 1 runtime failure (cannot write), 2 usage error (bad arguments).

#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>

#include "papertrack/cli/args.hpp"
#include "papertrack/markers/sheet_files.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace {

namespace cli = papertrack::cli;
namespace pm = papertrack::markers;

constexpr const char* kUsage =
    "Usage: papertrack-sheet --out DIR [--dpi N] [--paper a4|letter|a3|WxH_mm] [--grid CxR]\n"
    "Writes DIR/front.png, DIR/back.png, DIR/sheet.pdf and DIR/layout.json (creates DIR).\n"
    "  --out DIR      output folder\n"
    "  --dpi N        raster resolution of the PNGs, 0 < N <= 2400 (default 300)\n"
    "  --paper P      a4, letter, a3, or width x height in mm such as 200x250_mm (default a4)\n"
    "  --grid CxR     columns x rows of markers, at most 60 cells (default 5x6)\n"
    "  --help         this text\n"
    "Print sheet.pdf at actual size, duplex, flipping on the long edge.\n";

constexpr double kMaxDpi = 2400.0;

struct Options {
  std::string out;
  double dpi = pm::kDefaultDpi;
  pm::SheetSpec spec;
};

Options parse(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
  Options opt;
  opt.out = args.required("--out");
  if (opt.out.empty()) throw cli::UsageError("--out needs a folder name");
  constexpr double kAny = std::numeric_limits<double>::max();
  opt.dpi = args.number("--dpi", pm::kDefaultDpi, -kAny, kAny);
  if (!(opt.dpi > 0 && opt.dpi <= kMaxDpi))
    throw cli::UsageError("--dpi must be in (0, 2400], got " + *args.value("--dpi"));
  if (const auto paper = args.value("--paper")) {
    const auto spec = pm::paper_from_name(*paper, opt.spec);
    if (!spec)
      throw cli::UsageError("--paper expects a4, letter, a3 or WxH_mm, got '" + *paper + "'");
    opt.spec = *spec;
  }
  if (const auto grid = args.value("--grid")) {
    const auto spec = pm::grid_from_name(*grid, opt.spec);
    if (!spec) throw cli::UsageError("--grid expects CxR such as 5x6, got '" + *grid + "'");
    opt.spec = *spec;
  }
  return opt;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-sheet", [&] {
    const cli::Args args(argc, argv, {"--out", "--dpi", "--paper", "--grid"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    const Options opt = parse(args);
    pm::SheetLayout layout;
    try {  // a grid or paper the layout cannot hold, or images too large, are usage errors
      layout = pm::SheetLayout::make(opt.spec);
      pm::face_image_size(opt.spec, opt.dpi);
    } catch (const std::invalid_argument& e) {
      throw cli::UsageError(e.what());
    }
    pm::write_sheet_files(layout, opt.out, opt.dpi);
    std::cout << "papertrack-sheet: wrote " << layout.markers().size() << " markers ("
              << layout.unit_mm() << " mm units) to " << opt.out << '\n';
    return 0;
  });
}
