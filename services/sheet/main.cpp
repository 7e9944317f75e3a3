// papertrack-sheet: writes a printable marker sheet (docs/services/sheet.md).
//
// Exit codes: 0 success, 1 runtime failure (cannot write), 2 usage error (bad arguments).

#include <charconv>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "papertrack/markers/sheet_files.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace {

namespace pm = papertrack::markers;

constexpr std::string_view kUsage =
    "Usage: papertrack-sheet --out DIR [--dpi N] [--paper a4|letter|a3|WxH_mm] [--grid CxR]\n"
    "Writes DIR/front.png, DIR/back.png, DIR/sheet.pdf and DIR/layout.json (creates DIR).\n"
    "  --out DIR      output folder\n"
    "  --dpi N        raster resolution of the PNGs, 0 < N <= 2400 (default 300)\n"
    "  --paper P      a4, letter, a3, or width x height in mm such as 200x250_mm (default a4)\n"
    "  --grid CxR     columns x rows of markers, at most 60 cells (default 5x6)\n"
    "  --help         this text\n"
    "Print sheet.pdf at actual size, duplex, flipping on the long edge.\n";

constexpr double kMaxDpi = 2400.0;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::filesystem::path out;
  double dpi = pm::kDefaultDpi;
  pm::SheetSpec spec;
  bool help = false;
};

double parse_dpi(std::string_view text) {
  double dpi = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), dpi);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(dpi))
    throw UsageError("--dpi expects a number, got '" + std::string(text) + "'");
  if (!(dpi > 0 && dpi <= kMaxDpi))
    throw UsageError("--dpi must be in (0, 2400], got " + std::string(text));
  return dpi;
}

Options parse(int argc, char** argv) {
  Options opt;
  std::optional<std::string> paper, grid;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      opt.help = true;
      return opt;
    }
    if (arg != "--out" && arg != "--dpi" && arg != "--paper" && arg != "--grid")
      throw UsageError("unknown argument '" + std::string(arg) + "' (see --help)");
    if (i + 1 >= argc) throw UsageError(std::string(arg) + " needs a value");
    const std::string_view value = argv[++i];
    if (arg == "--out") opt.out = value;
    if (arg == "--dpi") opt.dpi = parse_dpi(value);
    if (arg == "--paper") paper = value;
    if (arg == "--grid") grid = value;
  }
  if (opt.out.empty()) throw UsageError("--out DIR is required (see --help)");
  if (paper) {
    const auto spec = pm::paper_from_name(*paper, opt.spec);
    if (!spec) throw UsageError("--paper expects a4, letter, a3 or WxH_mm, got '" + *paper + "'");
    opt.spec = *spec;
  }
  if (grid) {
    const auto spec = pm::grid_from_name(*grid, opt.spec);
    if (!spec) throw UsageError("--grid expects CxR such as 5x6, got '" + *grid + "'");
    opt.spec = *spec;
  }
  return opt;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  pm::SheetLayout layout;
  try {
    opt = parse(argc, argv);
    if (opt.help) {
      std::cout << kUsage;
      return 0;
    }
    layout = pm::SheetLayout::make(opt.spec);
    pm::face_image_size(opt.spec, opt.dpi);  // size limits are a usage error too
  } catch (const std::exception& e) {        // UsageError or std::invalid_argument from the library
    std::cerr << "papertrack-sheet: error: " << e.what() << '\n';
    return 2;
  }
  try {
    pm::write_sheet_files(layout, opt.out, opt.dpi);
  } catch (const std::exception& e) {
    std::cerr << "papertrack-sheet: error: " << e.what() << '\n';
    return 1;
  }
  std::cout << "papertrack-sheet: wrote " << layout.markers().size() << " markers ("
            << layout.unit_mm() << " mm units) to " << opt.out.string() << '\n';
  return 0;
}
