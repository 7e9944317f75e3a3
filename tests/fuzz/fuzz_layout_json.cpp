// layout.json (docs/services/sheet.md): a layout whose every marker lies on the paper, or
// std::runtime_error with one line.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "papertrack/markers/sheet_layout.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const markers::SheetLayout layout = markers::SheetLayout::from_json(fuzz::text_of(data, size));
    for (const markers::PlacedMarker& m : layout.markers())
      if (layout.find(m.id) != &m) fuzz::broken("a marker the layout cannot find");
    (void)markers::SheetLayout::from_json(layout.to_json());
  } catch (const std::runtime_error& e) {
    fuzz::expect_one_line(e.what());
  }
  return 0;
}
